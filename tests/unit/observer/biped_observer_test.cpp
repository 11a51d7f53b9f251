// Both directions (lola/observer/biped_observer.hpp): the estimate's frame and sign
// convention, a heading change carried into the new frame, the tick handling (redelivery,
// gap, device restart), non-finite sensors, the config file and the robot's mass properties.
#include "lola/observer/biped_observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

#include "lola/config/config.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/node_config.hpp"
#include "lola/observer/node_config.hpp"
#include "lola/observer/robot_parameters.hpp"

namespace lola::observer {
namespace {

namespace mpc = lola::mpc_stabilizer;

/// Standing at `yaw`, feet 0.18 m apart, the CoM 0.935 m over their midpoint `centre`.
pattern::PatternSample standing(double yaw, Eigen::Vector2d centre = Eigen::Vector2d::Zero()) {
  pattern::PatternSample s;
  const Eigen::Vector2d left(-std::sin(yaw), std::cos(yaw));
  s.com_position << centre, 0.935;
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector2d p = centre + (f == 0 ? 0.09 : -0.09) * left;
    s.feet[static_cast<std::size_t>(f)].position << p, 0.0;
    s.feet[static_cast<std::size_t>(f)].yaw = yaw;
  }
  return s;
}

const std::array<Eigen::Vector3d, 2> kNoOffsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

SensorInput leaning(uint64_t tick, const Eigen::Vector2d& inclination) {
  SensorInput s;
  s.tick = tick;
  s.inclination = inclination;
  s.sole_force = {0.5 * 56.8 * 9.81, 0.5 * 56.8 * 9.81};
  return s;
}

ObserverConfig config() {
  ObserverConfig c;
  c.filter.settle_s = 0.0;
  return c;
}

TEST(BipedObserver, FrameAndSignsOfTheEstimate) {
  BipedObserver o(config());
  // Leaning forward (about world y) at yaw 0: sagittal phi > 0.
  Estimate e = o.step(leaning(1, {0.0, 0.01}), standing(0.0), kNoOffsets);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.state[0][kPhi], 0.01, 1e-12);
  EXPECT_NEAR(e.state[1][kPhi], 0.0, 1e-12);
  EXPECT_EQ(e.frame.yaw, 0.0);
  // Rolling about +x tilts the top to the right (-y): lateral phi < 0.
  o.reset();
  e = o.step(leaning(1, {0.01, 0.0}), standing(0.0, {0.3, 0.1}), kNoOffsets);
  EXPECT_NEAR(e.state[0][kPhi], 0.0, 1e-12);
  EXPECT_NEAR(e.state[1][kPhi], -0.01, 1e-12);
  EXPECT_NEAR(e.frame.origin.x(), 0.3, 1e-12);
  EXPECT_NEAR(e.frame.origin.y(), 0.1, 1e-12);
  // Facing +y (yaw pi/2), a lean towards world +x is a lean to the right.
  o.reset();
  e = o.step(leaning(1, {0.0, 0.01}), standing(M_PI / 2), kNoOffsets);
  EXPECT_NEAR(e.state[0][kPhi], 0.0, 1e-12);
  EXPECT_NEAR(e.state[1][kPhi], -0.01, 1e-12);
  EXPECT_NEAR(e.frame.yaw, M_PI / 2, 1e-12);
  // The heading is the feet's mean yaw.
  pattern::PatternSample turned = standing(0.0);
  turned.feet[0].yaw = 0.2;
  EXPECT_NEAR(BipedObserver::frame_of(turned).yaw, 0.1, 1e-12);
}

// A heading change between two ticks: the same world lean is seen in the new axes at once
// (without the rotation of the state, phi_m would pull it over only slowly).
TEST(BipedObserver, AHeadingChangeRotatesTheStateIntoTheNewFrame) {
  BipedObserver o(config());
  const Eigen::Vector2d lean(0.002, 0.004);  // world [about x, about y]: both feet stay loaded
  for (uint64_t k = 1; k <= 200; ++k)
    o.step(leaning(k, lean), standing(0.0), kNoOffsets);
  const double yaw = 0.5;
  const Estimate& e = o.step(leaning(201, lean), standing(yaw), kNoOffsets);
  mpc::TFrame frame;
  frame.yaw = yaw;
  for (mpc::Direction d : {mpc::Direction::kSagittal, mpc::Direction::kLateral}) {
    const double expected = mpc::direction_inclination(lean, frame, d);
    EXPECT_NEAR(e.state[static_cast<std::size_t>(mpc::direction_index(d))][kPhi], expected, 2e-5);
  }
  EXPECT_TRUE(e.valid);
  EXPECT_TRUE(o.direction(mpc::Direction::kSagittal).covariance().allFinite());
}

TEST(BipedObserver, TicksRedeliveredMissingOrGoingBack) {
  ObserverConfig c = config();
  c.max_gap_ticks = 10;
  BipedObserver o(c);
  for (uint64_t k = 1; k <= 100; ++k)
    o.step(leaning(k, {0.0, 0.01}), standing(0.0), kNoOffsets);
  const State before = o.estimate().state[0];
  // The same tick again: nothing changes.
  o.step(leaning(100, {0.0, 0.05}), standing(0.0), kNoOffsets);
  EXPECT_EQ(o.estimate().state[0], before);
  EXPECT_EQ(o.estimate().tick, 100u);
  // A gap within the limit is predicted across.
  o.step(leaning(108, {0.0, 0.01}), standing(0.0), kNoOffsets);
  EXPECT_EQ(o.restarts(), 0);
  EXPECT_TRUE(o.estimate().valid);
  // Beyond it, or backwards: both filters start again from that sample.
  o.step(leaning(130, {0.0, 0.02}), standing(0.0), kNoOffsets);
  EXPECT_EQ(o.restarts(), 1);
  EXPECT_NEAR(o.estimate().state[0][kPhi], 0.02, 1e-12);
  o.step(leaning(5, {0.0, 0.03}), standing(0.0), kNoOffsets);
  EXPECT_EQ(o.restarts(), 2);
  EXPECT_NEAR(o.estimate().state[0][kPhi], 0.03, 1e-12);
  EXPECT_EQ(o.estimate().tick, 5u);
}

TEST(BipedObserver, NonFiniteSensorsOrPlanInvalidateTheEstimate) {
  ObserverConfig c;
  c.filter.settle_s = 0.002;
  BipedObserver o(c);
  uint64_t k = 1;
  for (; k <= 50; ++k)
    o.step(leaning(k, {0.0, 0.01}), standing(0.0), kNoOffsets);
  ASSERT_TRUE(o.estimate().valid);
  SensorInput bad = leaning(k++, {std::nan(""), 0.01});
  const Estimate& e = o.step(bad, standing(0.0), kNoOffsets);
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.validity[0], Validity::kNonFiniteInput);
  EXPECT_EQ(e.validity[1], Validity::kNonFiniteInput);
  EXPECT_TRUE(e.state[0].allFinite() && e.state[1].allFinite());
  // Starts again, settles, valid.
  o.step(leaning(k++, {0.0, 0.01}), standing(0.0), kNoOffsets);
  EXPECT_EQ(o.estimate().validity[0], Validity::kSettling);
  for (int i = 0; i < 3; ++i)
    o.step(leaning(k++, {0.0, 0.01}), standing(0.0), kNoOffsets);
  EXPECT_TRUE(o.estimate().valid);
  // A non-finite plan or offset.
  pattern::PatternSample broken = standing(0.0);
  broken.com_position.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.step(leaning(k++, {0.0, 0.01}), broken, kNoOffsets).valid);
  EXPECT_EQ(o.estimate().validity[0], Validity::kNonFiniteInput);
  std::array<Eigen::Vector3d, 2> offsets = kNoOffsets;
  for (int i = 0; i < 3; ++i)
    o.step(leaning(k++, {0.0, 0.01}), standing(0.0), kNoOffsets);
  offsets[1].z() = std::nan("");
  EXPECT_FALSE(o.step(leaning(k++, {0.0, 0.01}), standing(0.0), offsets).valid);
  // An invalid IMU: predicted, not valid, with its own reason.
  for (int i = 0; i < 3; ++i)
    o.step(leaning(k++, {0.0, 0.01}), standing(0.0), kNoOffsets);
  SensorInput no_imu = leaning(k++, {0.0, 0.01});
  no_imu.imu_valid = false;
  EXPECT_FALSE(o.step(no_imu, standing(0.0), kNoOffsets).valid);
  EXPECT_EQ(o.estimate().reason(), Validity::kNoInclination);
}

TEST(BipedObserver, ConfigFileAndTheRobotsMassProperties) {
  NodeConfig file;
  ASSERT_NO_THROW(config::load_file(LOLA_CONFIG_DIR "/observer.yaml", file));
  EXPECT_TRUE(file.algorithm.mass_properties_from_robot);
  // The file lists the defaults of the code, but for the model: the MPC's identified one
  // (ItsModelIsTheMpcStabilizers).
  NodeConfig defaults;
  defaults.algorithm.model = file.algorithm.model;
  EXPECT_EQ(config::to_yaml(file), config::to_yaml(defaults));
  const model::Robot robot =
      model::load_robot(LOLA_ROBOT_DIR "/lola.urdf", LOLA_ROBOT_DIR "/lola.yaml");
  const RobotMassProperties p = robot_mass_properties(robot);
  std::printf("robot: M %.3f kg, m_f %.3f kg, Theta sagittal %.3f, lateral %.3f kg m^2\n",
              p.total_mass, p.foot_mass, p.inertia_sagittal, p.inertia_lateral);
  EXPECT_NEAR(p.total_mass, robot.model.total_mass(), 1e-12);
  EXPECT_NEAR(p.foot_mass, 1.6, 1e-9);  // l_foot 1.4 + l_toe_segment 0.2
  EXPECT_GT(p.inertia_sagittal, 1.0);
  EXPECT_GT(p.inertia_lateral, 1.0);
  // The MPC's model has the same: its foot (foot_mass_link, l_foot) is the FTS frame's body.
  const mpc_stabilizer::MassSplit mpc = mpc_stabilizer::mass_split(robot, "l_foot");
  EXPECT_EQ(mpc.foot, p.foot_mass);
  EXPECT_EQ(mpc.inertia[0], p.inertia_sagittal);
  EXPECT_EQ(mpc.inertia[1], p.inertia_lateral);
  apply(p, file.algorithm.model);
  EXPECT_NEAR(file.algorithm.model.sagittal.body_mass + 2 * file.algorithm.model.sagittal.foot_mass,
              p.total_mass, 1e-12);
  EXPECT_EQ(file.algorithm.model.lateral.body_inertia, p.inertia_lateral);
}

// The estimate is the initial state of the MPC's model (mpc_stabilizer's estimate_states: all),
// so both run the same one: the identified contact and stabilization figures of
// config/mpc_stabilizer.yaml. With the physical ones the observer's z sat 33 mm above the MPC
// model's rest and its lateral z went to +31 mm after a push (components/observer/README.md).
TEST(BipedObserver, ItsModelIsTheMpcStabilizers) {
  NodeConfig observer;
  ASSERT_NO_THROW(config::load_file(LOLA_CONFIG_DIR "/observer.yaml", observer));
  mpc_stabilizer::NodeConfig mpc;
  ASSERT_NO_THROW(config::load_file(LOLA_CONFIG_DIR "/mpc_stabilizer.yaml", mpc));
  const std::pair<const mpc_stabilizer::ModelParameters*, const mpc_stabilizer::ModelParameters*>
      pairs[] = {{&observer.algorithm.model.sagittal, &mpc.algorithm.sagittal},
                 {&observer.algorithm.model.lateral, &mpc.algorithm.lateral}};
  for (const auto& [o, m] : pairs) {
    SCOPED_TRACE(o == pairs[0].first ? "sagittal" : "lateral");
    EXPECT_EQ(o->contact_stiffness, m->contact_stiffness);
    EXPECT_EQ(o->contact_damping, m->contact_damping);
    EXPECT_EQ(o->contact_rest_length, m->contact_rest_length);
    EXPECT_EQ(o->contact_half_span, m->contact_half_span);
    EXPECT_EQ(o->stabilization_kp, m->stabilization_kp);
    EXPECT_EQ(o->stabilization_kd, m->stabilization_kd);
    EXPECT_EQ(o->stabilization_lever, m->stabilization_lever);
    EXPECT_EQ(o->gravity, m->gravity);
  }
}

TEST(BipedObserver, BadConfigNamesFileLineAndKey) {
  ObserverConfig c;
  try {
    config::load_node(
        config::parse_yaml("model:\n  lateral:\n    contact_stifness: 1\n", "obs.yaml"), "obs.yaml",
        c);
    FAIL() << "an unknown key was accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("contact_stifness"), std::string::npos);
  }
  EXPECT_THROW(config::load_node(
                   config::parse_yaml("filter:\n  measurement_noise: {rate: -1}\n", "obs.yaml"),
                   "obs.yaml", c),
               config::ConfigError);
}

}  // namespace
}  // namespace lola::observer
