// The joint drives: an explicit PD law at the substep rate, stable on the light links with
// the configured substeps and unstable without them; torque and speed limits; the modes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

/// Largest |qdot| of the given joints over `seconds`, and the largest kinetic energy.
struct Peaks {
  double joint_speed = 0.0;     // [rad/s]
  double kinetic_energy = 0.0;  // [J]
};
Peaks peaks(RobotSimulation& sim, double seconds, const std::vector<model::JointIndex>& joints) {
  Peaks p;
  for (int k = ticks(sim, seconds); k > 0; --k) {
    sim.step();
    for (model::JointIndex j : joints)
      p.joint_speed = std::max(p.joint_speed, std::abs(sim.readings().joint_velocity[j]));
    p.kinetic_energy = std::max(p.kinetic_energy, sim.truth().kinetic_energy);
  }
  return p;
}

std::vector<model::JointIndex> light_joints() {
  const model::Model& model = lola_robot().model;
  return {model.joint_index("l_toe"), model.joint_index("r_toe"), model.joint_index("head_pan"),
          model.joint_index("head_tilt")};
}

TEST(Drives, StandingWithTheConfiguredSubstepsNoJointOscillates) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  ASSERT_EQ(sim.config().physics_substeps, 4);
  const Peaks settling = peaks(sim, 1.0, light_joints());
  const Peaks later = peaks(sim, 2.0, light_joints());
  EXPECT_LT(later.joint_speed, 1e-3);                        // [rad/s]
  EXPECT_LT(later.kinetic_energy, settling.kinetic_energy);  // the energy decays
  EXPECT_LT(later.kinetic_energy, 1e-4);                     // [J]
  RecordProperty("light_joint_peak_speed", figure(later.joint_speed));
}

TEST(Drives, WithOneSubstepPerTickTheSameRobotIsUnstable) {
  // The stability limit of the explicit PD, set by the hip drives' damping (h < 2 I / kd),
  // lies near h = 0.6 ms: one 1 ms step is beyond it (config/lola_sim.yaml).
  SimulationConfig config = ideal_sensors();
  config.physics_substeps = 1;
  RobotSimulation sim(lola_robot(), config);
  const Peaks p = peaks(sim, 1.0, light_joints());
  EXPECT_GT(p.joint_speed, 0.5);
  EXPECT_GT(p.kinetic_energy, 0.1);
}

TEST(Drives, ThePositionErrorTimesKpIsTheMotorTorque) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  run_for(sim, 1.0);
  const Eigen::VectorXd& q_d = sim.robot().description.nominal_posture();
  const SensorReadings& r = sim.readings();
  for (model::JointIndex j = 0; j < sim.robot().model.joint_count(); ++j) {
    const model::DriveParameters& p = sim.robot().description.drives[j].parameters;
    const double pd = p.kp * (q_d[j] - r.joint_position[j]) - p.kd * r.joint_velocity[j];
    EXPECT_NEAR(r.joint_torque[j], pd, 0.005 * std::abs(pd) + 1e-3) << j;
  }
  const model::JointIndex knee = sim.robot().model.joint_index("l_knee");
  EXPECT_GT(std::abs(r.joint_torque[knee]), 10.0);  // the bent knees carry the body
}

TEST(Drives, TheSpeedLimitStopsFurtherAcceleration) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  const model::JointIndex pan = sim.robot().model.joint_index("head_pan");
  const double limit = sim.robot().description.drives[pan].velocity_limit;
  Eigen::VectorXd q = sim.robot().description.nominal_posture();
  q[pan] = 1.1;  // far: the PD alone would run the head well past its rated speed
  command_posture(sim, q);
  double peak = 0.0;
  bool flagged = false;
  for (int k = 0; k < 400; ++k) {
    sim.step();
    peak = std::max(peak, std::abs(sim.readings().joint_velocity[pan]));
    flagged = flagged || sim.readings().joint_at_limit[pan];
  }
  EXPECT_GT(peak, 0.95 * limit);
  EXPECT_LT(peak, 1.1 * limit);
  EXPECT_TRUE(flagged);
  EXPECT_NEAR(sim.readings().joint_position[pan], 1.1, 0.01);
}

TEST(Drives, TheTorqueLimitHolds) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  const model::JointIndex elbow = sim.robot().model.joint_index("l_elbow");
  Eigen::VectorXd q = sim.robot().description.nominal_posture();
  q[elbow] = -1.5;
  command_posture(sim, q);
  sim.step();
  const double limit = sim.robot().description.drives[elbow].torque_limit;
  EXPECT_NEAR(std::abs(sim.readings().joint_torque[elbow]), limit, 1e-9);
  EXPECT_TRUE(sim.readings().joint_at_limit[elbow]);
}

TEST(Drives, HoldKeepsThePositionOfTheModeSwitch) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  const model::JointIndex pan = sim.robot().model.joint_index("head_pan");
  Eigen::VectorXd q = sim.robot().description.nominal_posture();
  q[pan] = 0.8;
  command_posture(sim, q);
  run_for(sim, 0.1);  // on its way
  const double at_switch = sim.readings().joint_position[pan];
  ASSERT_GT(at_switch, 0.2);
  ASSERT_LT(at_switch, 0.7);
  sim.set_targets(DriveMode::kHold, q, Eigen::VectorXd::Zero(q.size()));  // q is ignored
  run_for(sim, 0.5);
  // The overshoot of the moment it had, then back to where the switch happened.
  EXPECT_NEAR(sim.readings().joint_position[pan], at_switch, 0.01);
  EXPECT_LT(std::abs(sim.readings().joint_velocity[pan]), 1e-3);
}

TEST(Drives, DampStopsTheJointsWithoutHoldingThem) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  const model::JointIndex pan = sim.robot().model.joint_index("head_pan");
  Eigen::VectorXd q = sim.robot().description.nominal_posture();
  q[pan] = 0.8;
  command_posture(sim, q);
  run_for(sim, 0.1);
  ASSERT_GT(std::abs(sim.readings().joint_velocity[pan]), 1.0);
  sim.set_targets(DriveMode::kDamp, q, Eigen::VectorXd::Zero(q.size()));
  run_for(sim, 0.5);
  EXPECT_LT(std::abs(sim.readings().joint_velocity[pan]), 1e-2);
  EXPECT_LT(sim.readings().joint_position[pan], 0.75);  // stopped short of the set point
}

TEST(Drives, LimpTheRobotCollapsesAndFallsWithinTwoSeconds) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  run_for(sim, 0.2);
  ASSERT_FALSE(sim.truth().fallen);
  sim.set_targets(DriveMode::kOff, sim.robot().description.nominal_posture(),
                  Eigen::VectorXd::Zero(sim.robot().model.joint_count()));
  int fallen_at = -1;
  for (int k = 0; k < ticks(sim, 2.0) && fallen_at < 0; ++k) {
    sim.step();
    if (sim.truth().fallen) fallen_at = k;
  }
  ASSERT_GE(fallen_at, 0);
  RecordProperty("limp_fallen_after_s", figure((fallen_at + 1) * sim.config().tick_s));
  EXPECT_EQ(sim.readings().joint_torque.cwiseAbs().maxCoeff(), 0.0);  // no motor torque
}

}  // namespace
}  // namespace lola::sim::test
