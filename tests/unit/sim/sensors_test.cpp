// The sensors are physics, not truth plus noise: the accelerometer measures the specific
// force, the gyro the rate of the orientation, the force/torque sensors the wrench that
// passes through them; noise and bias are seeded.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

TEST(Accelerometer, ReadsGUpwardStandingStill) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  run_for(sim, 1.0);
  const SensorReadings& r = sim.readings();
  const Eigen::Vector3d up_in_imu =
      r.imu_orientation.conjugate() * Eigen::Vector3d(0.0, 0.0, sim.config().gravity);
  EXPECT_LT((r.imu_linear_acceleration - up_in_imu).norm(), 0.01);  // [m/s^2]
  EXPECT_NEAR(r.imu_linear_acceleration.z(), sim.config().gravity, 0.01);
}

TEST(Accelerometer, ReadsZeroInFreeFall) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  put_in_air(sim, 2.0);  // gravity on, 2 m of free fall before the soles touch
  for (int k = 0; k < 100; ++k) {
    sim.step();
    ASSERT_FALSE(sim.truth().contact_force[0].norm() + sim.truth().contact_force[1].norm() > 0.0);
    EXPECT_LT(sim.readings().imu_linear_acceleration.norm(), 1e-3) << "tick " << k;
  }
  EXPECT_LT(sim.truth().com_velocity.z(), -0.9);  // it is falling
}

/// Body-frame angular velocity that turns orientation a into b in t: log(a^-1 b) / t.
Eigen::Vector3d rate_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double t) {
  const Eigen::AngleAxisd turn(a.conjugate() * b);
  return turn.angle() * turn.axis() / t;
}

TEST(Gyro, MatchesTheDerivativeOfTheOrientation) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  Push spin;  // an off-centre push sets the robot tumbling
  spin.link = "torso";
  spin.point = Eigen::Vector3d(0.1, 0.15, 0.3);
  spin.force = Eigen::Vector3d(100.0, 0.0, 60.0);
  spin.start_tick = 0;
  spin.duration_ticks = 100;
  sim.add_push(spin);
  run_for(sim, 0.15);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond before = sim.readings().imu_orientation;
    const Eigen::Vector3d rate_before = sim.readings().imu_angular_velocity;
    sim.step();
    const Eigen::Vector3d mean_rate = 0.5 * (rate_before + sim.readings().imu_angular_velocity);
    const Eigen::Vector3d derivative =
        rate_between(before, sim.readings().imu_orientation, sim.config().tick_s);
    ASSERT_GT(mean_rate.norm(), 0.3);  // [rad/s]
    worst = std::max(worst, (derivative - mean_rate).norm() / mean_rate.norm());
  }
  EXPECT_LT(worst, 1e-3);
  RecordProperty("gyro_vs_orientation_derivative", figure(worst));
}

/// One foot's force/torque sensor and the parts below it, tick by tick: the sensor pose,
/// the reading in the world, the CoM of the parts below, the ground's wrench on them.
struct FootRecord {
  std::vector<Eigen::Isometry3d> sensor;
  std::vector<Wrench> reading;  // world axes, torque about the sensor origin
  std::vector<Eigen::Vector3d> com;
  std::vector<Wrench> contact;  // world axes, torque about the sensor origin
  double mass = 0.0;

  void record(const RobotSimulation& sim, model::Side side, model::Data& data) {
    const model::Model& model = sim.robot().model;
    const model::FrameIndex frame = sim.robot().description.fts_frames[side];
    const TruthState& truth = sim.truth();
    model::forward_kinematics(model, data, truth.base_pose, sim.readings().joint_position);
    const Eigen::Isometry3d& x = data.frame_poses[frame];
    const Wrench& w = sim.readings().foot_wrench[side];
    const Eigen::Vector3d o = x.translation();
    const Eigen::Vector3d& f = truth.contact_force[side];
    sensor.push_back(x);
    reading.push_back({x.linear() * w.force, x.linear() * w.torque});
    com.push_back(model::subtree_mass_properties(model, data, frame).com);
    contact.push_back({f, truth.contact_torque[side] + (truth.sole_position[side] - o).cross(f)});
    mass = model.subtree_mass(model.frames()[frame].body);
  }
  /// CoM velocity at the end of tick k (central difference) [m/s].
  Eigen::Vector3d velocity(std::size_t k, double t) const {
    return (com[k + 1] - com[k - 1]) / (2.0 * t);
  }
};

TEST(ForceTorqueSensor, ReadsTheContactWrenchMovedToItMinusWeightAndInertiaDuringAPush) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  const Eigen::Vector3d gravity(0.0, 0.0, -sim.config().gravity);
  const double t = sim.config().tick_s;
  run_for(sim, 0.5);
  Push push;
  push.link = "torso";
  push.point = Eigen::Vector3d(0.0, 0.0, 0.3);
  push.force = Eigen::Vector3d(150.0, -60.0, 0.0);
  push.start_tick = sim.tick() + 10;
  push.duration_ticks = 150;
  sim.add_push(push);
  model::Data data(sim.robot().model);
  std::array<FootRecord, 2> feet;
  for (int k = 0; k < 400; ++k) {
    sim.step();
    for (model::Side side : model::kSides)
      feet[side].record(sim, side, data);
  }
  EXPECT_FALSE(sim.truth().fallen);
  double worst_force = 0.0;  // relative
  for (model::Side side : model::kSides) {
    const FootRecord& foot = feet[side];
    for (std::size_t k = 2; k + 1 < foot.com.size(); ++k) {
      // Mean CoM acceleration over tick k: the velocity change across it.
      const Eigen::Vector3d acceleration = (foot.velocity(k, t) - foot.velocity(k - 1, t)) / t;
      const Eigen::Vector3d o = foot.sensor[k].translation();
      const Eigen::Vector3d inertia_and_weight = foot.mass * (gravity - acceleration);
      const Eigen::Vector3d force = foot.contact[k].force + inertia_and_weight;
      const Eigen::Vector3d torque =
          foot.contact[k].torque + (foot.com[k] - o).cross(inertia_and_weight);
      EXPECT_LT((foot.reading[k].force - force).norm(), 0.01 * force.norm()) << k << " " << side;
      worst_force = std::max(worst_force, (foot.reading[k].force - force).norm() / force.norm());
      EXPECT_LT((foot.reading[k].torque - torque).norm(), 0.01 * force.norm() * 0.11)
          << k << " " << side;
    }
  }
  RecordProperty("fts_during_push_force_error", figure(worst_force));
}

TEST(ForceTorqueSensor, InTheAirItMeasuresTheImpulseOfTheFootsWeightAndInertia) {
  // No contact: the sensor carries the foot, F = m (g - a_com). The robot falls freely (the
  // weight cancels), the ankle swings the foot at 3 Hz. The drives' set points change every
  // tick, so the acceleration jumps within the ticks and only impulses, not 1 kHz samples
  // of positions, tell it: over each 20 ms the sensor's impulse is the weight's impulse
  // minus the foot's momentum change.
  RobotSimulation sim(lola_robot(), ideal_sensors());
  const model::Model& model = sim.robot().model;
  const model::RobotDescription& description = sim.robot().description;
  put_in_air(sim, 3.0);
  const model::JointIndex ankle = model.joint_index("l_ankle_pitch");
  Eigen::VectorXd q = description.nominal_posture();
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(q.size());
  const double amplitude = 0.3, omega = 2.0 * M_PI * 3.0, t = sim.config().tick_s;
  const Eigen::Vector3d gravity(0.0, 0.0, -sim.config().gravity);
  model::Data data(model);
  FootRecord foot;
  for (int k = 0; k < 400; ++k) {
    q[ankle] = description.nominal_posture()[ankle] + amplitude * std::sin(omega * k * t);
    qdot[ankle] = amplitude * omega * std::cos(omega * k * t);
    sim.set_targets(DriveMode::kPosition, q, qdot);
    sim.step();
    foot.record(sim, model::kLeft, data);
    ASSERT_EQ(sim.truth().contact_force[model::kLeft].norm(), 0.0);
  }
  const std::size_t window = 20;
  double peak = 0.0, worst = 0.0;
  for (std::size_t k0 = 100; k0 + window + 1 < foot.com.size(); k0 += 5) {
    const std::size_t k1 = k0 + window;
    Eigen::Vector3d measured = Eigen::Vector3d::Zero();
    for (std::size_t k = k0 + 1; k <= k1; ++k)
      measured += foot.reading[k].force * t;
    const Eigen::Vector3d expected =
        foot.mass * (gravity * (window * t) - (foot.velocity(k1, t) - foot.velocity(k0, t)));
    peak = std::max(peak, expected.norm());
    worst = std::max(worst, (measured - expected).norm());
  }
  EXPECT_GT(peak, 0.05);          // [N s]: the inertia is there (6 N for 20 ms)
  EXPECT_LT(worst, 0.01 * peak);  // and measured
  RecordProperty("fts_in_air_impulse_error", figure(worst / peak));
}

TEST(SensorNoise, TheSameSeedGivesTheSameNoiseAndTheBiasIsThere) {
  SimulationConfig config;  // noise on
  RobotSimulation a(lola_robot(), config);
  RobotSimulation b(lola_robot(), config);
  config.seed = 2;
  RobotSimulation c(lola_robot(), config);
  RobotSimulation ideal(lola_robot(), ideal_sensors());
  Eigen::Vector3d accel_error_sum = Eigen::Vector3d::Zero();
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    a.step();
    b.step();
    c.step();
    ideal.step();
    ASSERT_EQ(a.readings().imu_linear_acceleration, b.readings().imu_linear_acceleration);
    ASSERT_EQ(a.readings().foot_wrench[1].force, b.readings().foot_wrench[1].force);
    ASSERT_NE(a.readings().joint_position, c.readings().joint_position);
    accel_error_sum +=
        a.readings().imu_linear_acceleration - ideal.readings().imu_linear_acceleration;
  }
  const model::ImuNoise& imu = lola_robot().description.noise.imu;
  const Eigen::Vector3d mean_error = accel_error_sum / n;
  // The mean of n samples of std s is within 4 s / sqrt(n) of the bias.
  EXPECT_LT((mean_error - imu.linear_acceleration_bias.vector()).cwiseAbs().maxCoeff(),
            4.0 * imu.linear_acceleration_std / std::sqrt(n));
}

}  // namespace
}  // namespace lola::sim::test
