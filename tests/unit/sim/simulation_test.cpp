// The RobotSimulation contract: construction and input checks, pushes, reset, determinism,
// the fall and non-foot-contact flags.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

TEST(Simulation, StartsAtTickZeroStandingInTheNominalPosture) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  EXPECT_EQ(sim.tick(), 0u);
  EXPECT_EQ(sim.readings().tick, 0u);
  EXPECT_LT((sim.readings().joint_position - sim.robot().description.nominal_posture()).norm(),
            1e-12);
  EXPECT_NEAR((sim.truth().contact_force[0] + sim.truth().contact_force[1]).z(), weight(sim),
              1e-6 * weight(sim));  // placed at its static sinkage
  EXPECT_FALSE(sim.truth().fallen);
  sim.step();
  EXPECT_EQ(sim.tick(), 1u);
  EXPECT_EQ(sim.truth().tick, 1u);
}

TEST(Simulation, ConfigSimYamlHoldsTheDefaults) {
  SimulationConfig loaded;
  loaded.seed = 99;  // every key must come from the file
  loaded.physics_substeps = 1;
  const YAML::Node file = config::read_yaml_file(LOLA_SIM_CONFIG);
  config::load_node(file["physics"], LOLA_SIM_CONFIG, loaded);
  EXPECT_EQ(config::to_yaml(loaded), config::to_yaml(SimulationConfig{}));
}

TEST(Simulation, RefusesWhatDoesNotFit) {
  SimulationConfig config;
  config.terrain.type = "soft";
  config.terrain.soft_begin = 1.0;
  config.terrain.soft_end = 0.5;
  EXPECT_THROW(RobotSimulation(lola_robot(), config), std::invalid_argument);
  config = SimulationConfig{};
  config.physics_substeps = 0;
  EXPECT_THROW(RobotSimulation(lola_robot(), config), std::invalid_argument);

  RobotSimulation sim(lola_robot(), ideal_sensors());
  const Eigen::VectorXd q = sim.robot().description.nominal_posture();
  EXPECT_THROW(sim.reset(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  Eigen::VectorXd bad = q;
  bad[4] = std::nan("");
  EXPECT_THROW(sim.set_targets(DriveMode::kPosition, bad, Eigen::VectorXd::Zero(q.size())),
               std::invalid_argument);
  EXPECT_THROW(sim.set_targets(DriveMode::kPosition, q, Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
}

TEST(Simulation, APushOnAnUnknownLinkOrWithNonFiniteValuesIsRefused) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  Push push;
  push.link = "no_such_link";
  push.force = Eigen::Vector3d(10.0, 0.0, 0.0);
  push.duration_ticks = 10;
  EXPECT_THROW(sim.add_push(push), std::invalid_argument);
  push.link = "torso";
  push.force.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(sim.add_push(push), std::invalid_argument);
  push.force.x() = 10.0;
  push.point.z() = std::nan("");
  EXPECT_THROW(sim.add_push(push), std::invalid_argument);
}

TEST(Simulation, APushActsFromItsStartTickForItsDuration) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  Push push;
  push.link = "camera";  // any frame: a fixed link acts on the body it is fixed to
  push.force = Eigen::Vector3d(5.0, 0.0, 0.0);
  push.start_tick = 3;
  push.duration_ticks = 2;
  sim.add_push(push);
  push.force = Eigen::Vector3d(0.0, 7.0, 0.0);
  push.start_tick = 4;
  sim.add_push(push);  // overlapping: they add up
  const double expected[] = {0.0, 0.0, 0.0, 5.0, 5.0, 0.0, 0.0};
  const double expected_y[] = {0.0, 0.0, 0.0, 0.0, 7.0, 7.0, 0.0};
  for (int k = 0; k < 7; ++k) {
    sim.step();  // tick k -> k + 1: the pushes acting on tick k
    EXPECT_EQ(sim.truth().push_force.x(), expected[k]) << k;
    EXPECT_EQ(sim.truth().push_force.y(), expected_y[k]) << k;
  }
  sim.reset(sim.robot().description.nominal_posture());
  push.start_tick = 0;
  sim.add_push(push);
  sim.reset(sim.robot().description.nominal_posture());  // clears the queue
  sim.step();
  EXPECT_EQ(sim.truth().push_force.norm(), 0.0);
}

bool same_readings(const SensorReadings& a, const SensorReadings& b) {
  bool same = a.tick == b.tick && a.joint_position == b.joint_position &&
              a.joint_velocity == b.joint_velocity && a.joint_torque == b.joint_torque &&
              (a.joint_at_limit == b.joint_at_limit).all() &&
              a.imu_orientation.coeffs() == b.imu_orientation.coeffs() &&
              a.imu_angular_velocity == b.imu_angular_velocity &&
              a.imu_linear_acceleration == b.imu_linear_acceleration;
  for (int side = 0; side < 2; ++side)
    same = same && a.foot_wrench[side].force == b.foot_wrench[side].force &&
           a.foot_wrench[side].torque == b.foot_wrench[side].torque;
  return same;
}

TEST(Simulation, TheSameConfigAndInputsGiveBitIdenticalReadings) {
  SimulationConfig config;  // with noise
  RobotSimulation a(lola_robot(), config);
  RobotSimulation b(lola_robot(), config);
  Push push;
  push.link = "torso";
  push.force = Eigen::Vector3d(90.0, 30.0, 0.0);
  push.start_tick = 200;
  push.duration_ticks = 100;
  Eigen::VectorXd q = lola_robot().description.nominal_posture();
  for (RobotSimulation* sim : {&a, &b})
    sim->add_push(push);
  for (int k = 0; k < 1000; ++k) {
    q[22] = 0.3 * std::sin(0.01 * k);  // head pan
    for (RobotSimulation* sim : {&a, &b}) {
      sim->set_targets(DriveMode::kPosition, q, Eigen::VectorXd::Zero(q.size()));
      sim->step();
    }
    ASSERT_TRUE(same_readings(a.readings(), b.readings())) << "tick " << k;
    ASSERT_EQ(a.truth().base_pose.matrix(), b.truth().base_pose.matrix());
  }
  // reset() replays the same run.
  a.reset(q);
  b.reset(q);
  a.step();
  b.step();
  EXPECT_TRUE(same_readings(a.readings(), b.readings()));
}

TEST(Simulation, ABodyOtherThanTheFeetOnTheGroundIsANonFootContactAndAFall) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  // Dropped flat on its back from just above the ground (base turned -90 deg about y).
  Eigen::Isometry3d lying = Eigen::Isometry3d::Identity();
  lying.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  lying.translation() = Eigen::Vector3d(0.0, 0.0, 0.3);
  sim.reset(sim.robot().description.nominal_posture(), lying);
  EXPECT_FALSE(sim.truth().non_foot_contact);
  int touched_at = -1;
  for (int k = 0; k < 500 && touched_at < 0; ++k) {
    sim.step();
    if (sim.truth().non_foot_contact) touched_at = k;
  }
  ASSERT_GE(touched_at, 0);
  EXPECT_TRUE(sim.truth().fallen);
  run_for(sim, 2.0);
  // It lies on the ground, at rest, and does not sink through it.
  EXPECT_TRUE(sim.truth().non_foot_contact);
  EXPECT_GT(sim.truth().base_pose.translation().z(), 0.05);
  EXPECT_LT(sim.truth().kinetic_energy, 0.1);
}

TEST(Simulation, ATiltedUpperBodyIsAFall) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  EXPECT_FALSE(sim.truth().fallen);
  Eigen::Isometry3d tilted = lifted_stance(sim, 1.0);
  tilted.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  sim.reset(sim.robot().description.nominal_posture(), tilted);
  EXPECT_NEAR(sim.truth().inclination.x(), 0.7, 1e-12);
  EXPECT_NEAR(sim.truth().inclination.y(), 0.0, 1e-12);
  EXPECT_TRUE(sim.truth().fallen);
  EXPECT_FALSE(sim.truth().non_foot_contact);
}

TEST(Simulation, TheInclinationRateIsTheDerivativeOfTheInclination) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  Push push;
  push.link = "torso";
  push.point = Eigen::Vector3d(0.0, 0.0, 0.3);
  push.force = Eigen::Vector3d(60.0, -40.0, 0.0);
  push.duration_ticks = 50;
  sim.add_push(push);
  run_for(sim, 0.1);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d before = sim.truth().inclination;
    const Eigen::Vector2d rate_before = sim.truth().inclination_rate;
    sim.step();
    const Eigen::Vector2d derivative = (sim.truth().inclination - before) / sim.config().tick_s;
    const Eigen::Vector2d mean_rate = 0.5 * (rate_before + sim.truth().inclination_rate);
    EXPECT_LT((derivative - mean_rate).norm(), 1e-3 * mean_rate.norm() + 1e-9) << k;
  }
}

}  // namespace
}  // namespace lola::sim::test
