// LocalStabilizerIk, the chain the node calls: config file, resynchronization to a measured
// posture with a jump-free blend, the local stabilizer's modification reaching the IK, and
// switching the stabilization off.
#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"
#include "lola/local_stabilizer_ik/node_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "ik_test_support.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using model::kLeft;
using model::kRight;

/// Ideal sensors for standing still on `targets`: both feet loaded half-half under the CoM,
/// no inclination error.
SensorInput standing_sensors(const model::Robot& robot, const TaskTargets& targets,
                             const Eigen::VectorXd& q) {
  SensorInput sensors;
  sensors.joint_position = q;
  sensors.inclination_valid = true;
  const double half_weight = 0.5 * robot.model.total_mass() * 9.81;
  for (model::Side side : model::kSides) {
    sensors.contact[side] = true;
    sensors.sole_wrench_valid[side] = true;
    const double x = targets.com_position.x() - targets.feet[side].position.x();
    sensors.sole_wrench[side].force = Eigen::Vector3d(0.0, 0.0, half_weight);
    sensors.sole_wrench[side].torque = Eigen::Vector3d(0.0, -x * half_weight, 0.0);
  }
  return sensors;
}

TEST(LocalStabilizerIk, ConfigFileLoads) {
  // The file holds the node's parameters and, at its top level, the algorithm's.
  NodeConfig config;
  config::load_file(std::string(LOLA_CONFIG_DIR) + "/local_stabilizer_ik.yaml", config);
  EXPECT_NO_THROW(LocalStabilizerIk(testing::lola_robot(), config.algorithm));
  // Load and save are symmetric: what the file says survives a round trip.
  NodeConfig again;
  config::load_node(config::parse_yaml(config::to_yaml(config), "round trip"), "round trip", again);
  EXPECT_EQ(config::to_yaml(again), config::to_yaml(config));
}

TEST(LocalStabilizerIk, TheStabilizerDefaultsAreTheShippedTuning) {
  // A LocalStabilizerConfig built in code behaves as the shipped file does: its defaults are
  // the file's `stabilizer` section, key for key (to_yaml names the key that differs).
  NodeConfig config;
  config::load_file(std::string(LOLA_CONFIG_DIR) + "/local_stabilizer_ik.yaml", config);
  EXPECT_EQ(config::to_yaml(LocalStabilizerConfig{}), config::to_yaml(config.algorithm.stabilizer));
}

TEST(LocalStabilizerIk, RefusesAFeedbackGainBeyondDeadBeat) {
  LocalStabilizerIkConfig config;
  config.ik.task_feedback_gain = 1.5 / config.tick_s;
  EXPECT_THROW(LocalStabilizerIk(testing::lola_robot(), config), std::invalid_argument);
}

TEST(LocalStabilizerIk, StepNeedsAResynchronizationFirst) {
  const model::Robot& robot = testing::lola_robot();
  LocalStabilizerIk controller(robot, LocalStabilizerIkConfig{});
  const TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot),
                                                  robot.description.nominal_posture());
  EXPECT_THROW(controller.step(
                   targets, standing_sensors(robot, targets, robot.description.nominal_posture())),
               std::logic_error);
}

TEST(LocalStabilizerIk, ResynchronizesToTheMeasuredPostureAndBlendsWithoutAJump) {
  const model::Robot& robot = testing::lola_robot();
  const model::Model& m = robot.model;
  LocalStabilizerIkConfig config;
  // The sensors below are frozen (they would not react to the motion): the foot admittance
  // would integrate their mismatch, so this test runs the IK side only.
  config.local_stabilization = false;
  const TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot),
                                                  robot.description.nominal_posture());
  // After a restart the robot stands somewhere else: every joint up to 0.05 rad off.
  std::mt19937_64 random(11);
  const Eigen::VectorXd measured = testing::random_posture(robot, random, 0.05, 0.05);
  const SensorInput sensors = standing_sensors(robot, targets, measured);

  LocalStabilizerIk controller(robot, config);
  controller.resynchronize(sensors, targets);
  EXPECT_TRUE(controller.ik().q().isApprox(measured, 0.0));
  EXPECT_EQ(controller.resync_weight(), 1.0);

  const int blend_ticks = static_cast<int>(std::lround(config.resync_blend_time / config.tick_s));
  Eigen::VectorXd previous = measured;
  Eigen::VectorXd previous_rate = Eigen::VectorXd::Zero(m.joint_count());
  double max_step = 0.0, max_rate_change = 0.0, first_step = 0.0;
  for (int k = 0; k < blend_ticks + 300; ++k) {
    const JointSetpoint& setpoint = controller.step(targets, sensors);
    const double step = (setpoint.position - previous).cwiseAbs().maxCoeff();
    if (k == 0) first_step = step;
    max_step = std::max(max_step, step);
    max_rate_change =
        std::max(max_rate_change, (setpoint.velocity - previous_rate).cwiseAbs().maxCoeff());
    previous = setpoint.position;
    previous_rate = setpoint.velocity;
  }
  TaskKinematics check(robot);
  const double final_error =
      testing::task_error_norm(check, controller.ik().base_pose(), controller.ik().q(), targets);
  std::printf(
      "[ figures  ] resync from 0.05 rad off: first step %.1e rad, max step %.1e rad per "
      "tick, max rate change %.1e rad/s per tick, final task error %.1e\n",
      first_step, max_step, max_rate_change, final_error);
  EXPECT_LT(first_step, 1e-6);       // the first set point is the measured posture
  EXPECT_LT(max_step, 5e-4);         // a smooth blend, far from any speed limit (6e-3 rad/tick)
  EXPECT_LT(max_rate_change, 2e-3);  // no velocity jump either
  EXPECT_EQ(controller.resync_weight(), 0.0);
  EXPECT_LT(final_error, 1e-8);  // and then on the targets
}

TEST(LocalStabilizerIk, TheStabilizersFootModificationReachesTheJoints) {
  const model::Robot& robot = testing::lola_robot();
  LocalStabilizerIkConfig config;
  config.resync_blend_time = 0.0;
  const Eigen::VectorXd nominal = robot.description.nominal_posture();
  const TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot), nominal);
  SensorInput sensors = standing_sensors(robot, targets, nominal);
  sensors.inclination = Eigen::Vector2d(0.0, 0.02);  // leaning forward

  LocalStabilizerIk controller(robot, config);
  controller.resynchronize(sensors, targets);
  TaskKinematics check(robot);
  // The IK follows the executed (modified) targets, not the plan: within its lag behind a
  // target that moves (task_feedback_gain 200 /s), far below the modification (> 1e-3 rad).
  double max_error = 0.0;
  for (int k = 0; k < 500; ++k) {
    controller.step(targets, sensors);
    max_error = std::max(
        max_error, testing::task_error_norm(check, controller.ik().base_pose(), controller.ik().q(),
                                            controller.executed_targets()));
  }
  std::printf("[ figures  ] IK error against the executed targets: max %.2e\n", max_error);
  EXPECT_LT(max_error, 2e-5);
  // Toes down on both soles (rotation about their +y), realized by the ankle pitch joints.
  const TaskTargets& executed = controller.executed_targets();
  for (model::Side side : model::kSides) {
    const Eigen::Vector3d rotation =
        rotation_log((targets.feet[side].orientation.conjugate() * executed.feet[side].orientation)
                         .toRotationMatrix());
    EXPECT_GT(rotation.y(), 1e-3);
    EXPECT_NEAR(rotation.y(), controller.stabilizer().state().feet[side].rotation.y(), 1e-12);
  }
  const model::JointIndex ankle = robot.model.joint_index("l_ankle_pitch");
  EXPECT_GT(controller.ik().q()[ankle], nominal[ankle] + 1e-3);

  // Switched off, the modification fades out and the joints return to the plan.
  controller.set_local_stabilization(false);
  for (int k = 0; k < 500; ++k)
    controller.step(targets, sensors);
  EXPECT_EQ(controller.stabilizer().state().fade, 0.0);
  EXPECT_LT(
      testing::task_error_norm(check, controller.ik().base_pose(), controller.ik().q(), targets),
      1e-8);
}

TEST(LocalStabilizerIk, NonFiniteInputNeverReachesTheSetPoint) {
  const model::Robot& robot = testing::lola_robot();
  const Eigen::VectorXd nominal = robot.description.nominal_posture();
  const TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot), nominal);
  SensorInput sensors = standing_sensors(robot, targets, nominal);
  LocalStabilizerIk controller(robot, LocalStabilizerIkConfig{});
  controller.resynchronize(sensors, targets);
  for (int k = 0; k < 10; ++k)
    controller.step(targets, sensors);
  const Eigen::VectorXd before = controller.ik().q();

  TaskTargets bad = targets;
  bad.feet[kRight].position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(controller.step(bad, sensors), std::invalid_argument);
  bad = targets;
  bad.toe_rate[kLeft] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(controller.step(bad, sensors), std::invalid_argument);
  EXPECT_TRUE(controller.ik().q().isApprox(before, 0.0));  // state unchanged

  // Non-finite measurements flagged valid are ignored, not integrated.
  sensors.inclination.x() = std::numeric_limits<double>::quiet_NaN();
  sensors.sole_wrench[kLeft].torque.y() = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 10; ++k) {
    const JointSetpoint& setpoint = controller.step(targets, sensors);
    ASSERT_TRUE(setpoint.position.allFinite() && setpoint.velocity.allFinite());
  }
  EXPECT_FALSE(controller.stabilizer().state().torque_controlled[kLeft]);
  EXPECT_TRUE(controller.stabilizer().state().torque_modification.isZero(0.0));
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
