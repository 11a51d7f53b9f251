// LocalStabilizer: the signs of the hybrid force/position control (inclination error ->
// restoring CoP shift -> foot rotation; force distribution -> height difference), their
// magnitudes, saturations, the leak, contact handling and the fade.
#include "lola/local_stabilizer_ik/local_stabilizer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ik_test_support.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using model::kLeft;
using model::kRight;
constexpr double kTick = 0.001;  // [s]
constexpr double kGravity = 9.81;

/// The default parameters without the fade, so one step shows the unfaded control law.
LocalStabilizerConfig without_fade() {
  LocalStabilizerConfig config;
  config.fade_time = 0.0;
  return config;
}

/// Standing on the nominal posture: both feet planned and measured in contact, each carrying
/// half the weight at the CoP the plan implies (the CoM is 2 mm in front of the soles).
struct Standing {
  const model::Robot& robot = testing::lola_robot();
  TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot),
                                            robot.description.nominal_posture());
  SensorInput sensors;
  double weight = robot.model.total_mass() * kGravity;  // [N]

  Standing() {
    sensors.inclination_valid = true;
    for (model::Side side : model::kSides) {
      sensors.contact[side] = true;
      sensors.sole_wrench_valid[side] = true;
      set_measured_cop(side, targets.com_position.x() - targets.feet[side].position.x(), 0.0,
                       0.5 * weight);
    }
  }
  /// The measured wrench of a foot with its CoP at (x, y) in its sole frame.
  void set_measured_cop(model::Side side, double x, double y, double normal_force) {
    sensors.sole_wrench[side].force = Eigen::Vector3d(0.0, 0.0, normal_force);
    sensors.sole_wrench[side].torque = Eigen::Vector3d(y * normal_force, -x * normal_force, 0.0);
  }
  /// Single support on `side`: the other foot planned in swing and unloaded.
  void single_support(model::Side side) {
    const model::Side other = side == kLeft ? kRight : kLeft;
    targets.contact[other] = false;
    sensors.contact[other] = false;
    set_measured_cop(other, 0.0, 0.0, 0.0);
    targets.com_position.head<2>() = targets.feet[side].position.head<2>();
    set_measured_cop(side, 0.0, 0.0, weight);
  }
};

TEST(LocalStabilizer, NoErrorNoModification) {
  Standing s;
  LocalStabilizer stabilizer(s.robot, LocalStabilizerConfig{}, kTick);
  for (int k = 0; k < 500; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const LocalStabilizerState& state = stabilizer.state();
  for (model::Side side : model::kSides) {
    EXPECT_LT(state.feet[side].rotation.cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(std::abs(state.feet[side].height), 1e-12);
    EXPECT_NEAR(state.desired_normal_force[side], 0.5 * s.weight, 1e-9);
  }
  EXPECT_NEAR(state.fade, 1.0, 0.0);
}

TEST(LocalStabilizer, ForwardLeanMovesTheCopForwardAndTurnsTheToesDown) {
  Standing s;
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.inclination = Eigen::Vector2d(0.0, 0.02);  // leaning forward by 0.02 rad
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  // dT_y = -K_p,y phi_y: a restoring torque, i.e. the CoP moves forward by K_p phi / (M g).
  EXPECT_NEAR(state.torque_modification.y(), -config.inclination_stiffness.y * 0.02, 1e-12);
  EXPECT_NEAR(state.torque_modification.x(), 0.0, 1e-12);
  const double shift = config.inclination_stiffness.y * 0.02 / s.weight;
  EXPECT_NEAR(state.desired_cop.x() - state.ideal_zmp.x(), shift, 1e-12);
  for (model::Side side : model::kSides) {
    const double cop_x = s.targets.com_position.x() - s.targets.feet[side].position.x() + shift;
    EXPECT_NEAR(state.desired_torque[side].y(), -cop_x * 0.5 * s.weight, 1e-9);
    // The measured torque exceeds the desired (the CoP is behind it): the sole rotates
    // toes-down, about +y, at (tau_m - tau_d) / D.
    const double rate = (shift * 0.5 * s.weight) / config.foot_torque_damping.y;
    EXPECT_NEAR(state.feet[side].rotation_rate.y(), rate, 1e-9);
    EXPECT_GT(state.feet[side].rotation.y(), 0.0);
    EXPECT_NEAR(state.feet[side].rotation.x(), 0.0, 1e-15);
  }
  // A backward lean turns the toes up.
  s.sensors.inclination = Eigen::Vector2d(0.0, -0.02);
  LocalStabilizer backward(s.robot, config, kTick);
  EXPECT_LT(backward.step(s.targets, s.sensors, true).feet[kLeft].rotation.y(), 0.0);
}

TEST(LocalStabilizer, InclinationRateAddsDamping) {
  Standing s;
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.inclination_rate = Eigen::Vector2d(0.1, 0.0);  // tipping about +x (to the right)
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  EXPECT_NEAR(state.torque_modification.x(), -config.inclination_damping.x * 0.1, 1e-12);
  EXPECT_LT(state.desired_cop.y(), state.ideal_zmp.y());  // the CoP moves to the right
}

TEST(LocalStabilizer, LateralLeanShiftsTheLoadTowardsTheLean) {
  Standing s;
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.inclination = Eigen::Vector2d(0.02, 0.0);  // tilted about +x: the top to the right
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  // The restoring CoP shift to the right is along the line between the feet: it moves load
  // to the right foot rather than torque into the soles.
  const double shift = config.inclination_stiffness.x * 0.02 / s.weight;
  const double feet_distance =
      s.targets.feet[kLeft].position.y() - s.targets.feet[kRight].position.y();
  const double alpha = 0.5 - shift / feet_distance;
  EXPECT_NEAR(state.desired_normal_force[kLeft], alpha * s.weight, 1e-9);
  EXPECT_NEAR(state.desired_normal_force[kRight], (1.0 - alpha) * s.weight, 1e-9);
  EXPECT_NEAR(state.desired_torque[kLeft].x(), 0.0, 1e-9);
  // The left foot, overloaded against that, is raised and the right one lowered.
  EXPECT_GT(state.feet[kLeft].height_rate, 0.0);
  EXPECT_LT(state.feet[kRight].height_rate, 0.0);
  EXPECT_NEAR(state.feet[kLeft].height_rate - state.feet[kRight].height_rate,
              (2.0 * alpha - 1.0) * -s.weight / config.force_difference_damping, 1e-9);
}

TEST(LocalStabilizer, SingleSupportLateralLeanRollsTheStanceSole) {
  Standing s;
  s.single_support(kLeft);
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.inclination = Eigen::Vector2d(0.02, 0.0);  // top to the right
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  // CoP to the right of the sole centre: tau_x = y f < 0; the sole rolls about +x (its right
  // edge down) to get there. The swing foot is not controlled, and no height difference.
  EXPECT_LT(state.desired_torque[kLeft].x(), 0.0);
  EXPECT_GT(state.feet[kLeft].rotation_rate.x(), 0.0);
  EXPECT_FALSE(state.torque_controlled[kRight]);
  EXPECT_FALSE(state.force_distribution_controlled);
  EXPECT_EQ(state.feet[kRight].rotation_rate.x(), 0.0);
  EXPECT_EQ(state.feet[kLeft].height_rate, 0.0);
  EXPECT_NEAR(state.desired_normal_force[kLeft], s.weight, 1e-9);
}

TEST(LocalStabilizer, ForceDistributionFollowsTheIdealZmpInDoubleSupport) {
  Standing s;
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  // The CoM three quarters of the way to the left foot: 75% of the load belongs there.
  const double y_left = s.targets.feet[kLeft].position.y();
  const double y_right = s.targets.feet[kRight].position.y();
  s.targets.com_position.y() = y_right + 0.75 * (y_left - y_right);
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  EXPECT_NEAR(state.desired_normal_force[kLeft], 0.75 * s.weight, 1e-9);
  EXPECT_NEAR(state.desired_normal_force[kRight], 0.25 * s.weight, 1e-9);
  // Measured 50/50: the left foot is underloaded, so it goes down and the right one up.
  const double rate = (0.0 - 0.5 * s.weight) / config.force_difference_damping;
  EXPECT_NEAR(state.feet[kLeft].height_rate, 0.5 * rate, 1e-12);
  EXPECT_NEAR(state.feet[kRight].height_rate, -0.5 * rate, 1e-12);
  // An accelerating CoM moves the ideal ZMP against the acceleration: cddot_y < 0 brings it
  // to the left (the LIPM: p = c - z / g cddot).
  s.targets.com_position.y() = 0.0;
  s.targets.com_acceleration.y() = -0.5;
  const double height = s.targets.com_position.z() - s.targets.feet[kLeft].position.z();
  EXPECT_NEAR(stabilizer.step(s.targets, s.sensors, true).ideal_zmp.y(), height / kGravity * 0.5,
              1e-12);
}

TEST(LocalStabilizer, AdmittanceSettlesWhereTheLeakBalancesTheTorqueError) {
  Standing s;
  s.single_support(kLeft);
  LocalStabilizerConfig config;
  LocalStabilizer stabilizer(s.robot, config, kTick);
  // A constant pitch torque error of 0.5 N m (a sensor offset): delta -> T e / D.
  s.sensors.sole_wrench[kLeft].torque.y() += 0.5;
  for (int k = 0; k < 5000; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const double expected = config.foot_rotation_time_constant * 0.5 / config.foot_torque_damping.y;
  EXPECT_NEAR(stabilizer.state().feet[kLeft].rotation.y(), expected, 1e-3 * expected);
  // Lifted off (planned swing): it returns to zero with the time constant.
  s.targets.contact[kLeft] = false;
  for (int k = 0; k < 500; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  EXPECT_NEAR(stabilizer.state().feet[kLeft].rotation.y(), expected * std::exp(-1.0),
              2e-3 * expected);
}

TEST(LocalStabilizer, SaturationsHold) {
  Standing s;
  s.single_support(kLeft);
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.inclination = Eigen::Vector2d(1.0, -1.0);
  s.sensors.inclination_rate = Eigen::Vector2d(10.0, -10.0);
  const model::SoleGeometry& sole = s.robot.description.sole;
  double max_rotation_rate = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
    EXPECT_LE(std::abs(state.torque_modification.x()), config.max_torque_modification.x);
    EXPECT_LE(std::abs(state.torque_modification.y()), config.max_torque_modification.y);
    // The desired CoP stays within the sole less the margin.
    const Eigen::Vector2d& tau = state.desired_torque[kLeft];
    EXPECT_LE(std::abs(tau.x()), s.weight * (0.5 * sole.width - config.cop_margin) + 1e-9);
    EXPECT_LE(std::abs(tau.y()), s.weight * (0.5 * sole.length - config.cop_margin) + 1e-9);
    const FootModification& foot = state.feet[kLeft];
    EXPECT_LE(std::abs(foot.rotation.x()), config.max_foot_rotation.x + 1e-15);
    EXPECT_LE(std::abs(foot.rotation.y()), config.max_foot_rotation.y + 1e-15);
    EXPECT_LE(std::abs(foot.rotation_rate.x()), config.max_foot_rotation_rate.x + 1e-12);
    EXPECT_LE(std::abs(foot.rotation_rate.y()), config.max_foot_rotation_rate.y + 1e-12);
    max_rotation_rate = std::max(max_rotation_rate, foot.rotation_rate.cwiseAbs().maxCoeff());
  }
  EXPECT_NEAR(std::abs(stabilizer.state().torque_modification.x()),
              config.max_torque_modification.x, 1e-12);
  EXPECT_NEAR(max_rotation_rate, config.max_foot_rotation_rate.x, 1e-12);  // it did saturate
  EXPECT_NEAR(std::abs(stabilizer.state().feet[kLeft].rotation.x()), config.max_foot_rotation.x,
              1e-12);
  // The height difference in double support with a grossly wrong distribution.
  Standing both;
  LocalStabilizer heights(both.robot, config, kTick);
  both.set_measured_cop(kLeft, 0.0, 0.0, 3.0 * both.weight);  // beyond what leak and limits allow
  both.set_measured_cop(kRight, 0.0, 0.0, 0.0);
  both.sensors.contact[kRight] = true;
  for (int k = 0; k < 3000; ++k) {
    const LocalStabilizerState& state = heights.step(both.targets, both.sensors, true);
    EXPECT_LE(std::abs(state.feet[kLeft].height_rate), 0.5 * config.max_height_rate + 1e-12);
    EXPECT_LE(state.feet[kLeft].height - state.feet[kRight].height,
              config.max_height_difference + 1e-15);
  }
  EXPECT_NEAR(heights.state().feet[kLeft].height - heights.state().feet[kRight].height,
              config.max_height_difference, 1e-12);
}

TEST(LocalStabilizer, InvalidOrMissingMeasurementsOnlyLeak) {
  Standing s;
  LocalStabilizer stabilizer(s.robot, LocalStabilizerConfig{}, kTick);
  s.sensors.inclination = Eigen::Vector2d(0.05, 0.05);
  s.sensors.inclination_valid = false;  // the IMU sample failed the hal's checks
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  EXPECT_TRUE(state.torque_modification.isZero(0.0));
  EXPECT_LT(state.feet[kLeft].rotation.cwiseAbs().maxCoeff(), 1e-12);
  // A foot planned in contact whose sensor is invalid or which is not touching is not driven.
  Standing t;
  t.sensors.sole_wrench_valid[kLeft] = false;
  t.sensors.contact[kRight] = false;
  LocalStabilizer other(t.robot, LocalStabilizerConfig{}, kTick);
  const LocalStabilizerState& o = other.step(t.targets, t.sensors, true);
  EXPECT_FALSE(o.torque_controlled[kLeft]);
  EXPECT_FALSE(o.torque_controlled[kRight]);
  EXPECT_FALSE(o.force_distribution_controlled);
}

TEST(LocalStabilizer, FadesInAndOutContinuously) {
  Standing s;
  s.single_support(kLeft);
  const LocalStabilizerConfig config;  // fade over 0.1 s
  LocalStabilizer stabilizer(s.robot, config, kTick);
  s.sensors.sole_wrench[kLeft].torque.y() += 2.0;  // something to modify
  const int fade_ticks = static_cast<int>(std::lround(config.fade_time / kTick));
  double previous = 0.0;
  double max_jump = 0.0;
  auto run = [&](int ticks, bool enabled) {
    for (int k = 0; k < ticks; ++k) {
      const FootModification& foot = stabilizer.step(s.targets, s.sensors, enabled).feet[kLeft];
      max_jump = std::max(max_jump, std::abs(foot.rotation.y() - previous));
      // The reported rate is the derivative of the faded output (to O(tick)).
      EXPECT_NEAR(foot.rotation_rate.y(), (foot.rotation.y() - previous) / kTick, 5e-3);
      previous = foot.rotation.y();
    }
  };
  run(300, false);  // off: no output, though the integrator runs
  EXPECT_EQ(stabilizer.state().fade, 0.0);
  EXPECT_EQ(stabilizer.state().feet[kLeft].rotation.y(), 0.0);
  run(fade_ticks / 2, true);
  EXPECT_NEAR(stabilizer.state().fade, 0.5, 1e-9);
  run(fade_ticks / 2, true);
  EXPECT_NEAR(stabilizer.state().fade, 1.0, 1e-9);
  run(fade_ticks, false);
  EXPECT_NEAR(stabilizer.state().fade, 0.0, 1e-9);
  EXPECT_LT(max_jump, 5e-4);  // never a jump (the output is ~0.01 rad)
}

TEST(LocalStabilizer, ApplyRotatesTheSolesAboutTheirOwnAxesAndMovesThemVertically) {
  Standing s;
  s.single_support(kLeft);
  LocalStabilizer stabilizer(s.robot, LocalStabilizerConfig{}, kTick);
  s.sensors.sole_wrench[kLeft].torque += Eigen::Vector3d(1.0, 3.0, 0.0);
  // A yawed stance foot: the rotation is about its own axes, not the world's.
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  s.targets.feet[kLeft].orientation = yaw;
  for (int k = 0; k < 200; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  TaskTargets modified = s.targets;
  stabilizer.apply(modified);
  const FootModification& m = stabilizer.state().feet[kLeft];
  ASSERT_GT(m.rotation.norm(), 1e-3);
  const Eigen::Quaterniond expected =
      yaw *
      Eigen::Quaterniond(Eigen::AngleAxisd(
          m.rotation.norm(), Eigen::Vector3d(m.rotation.x(), m.rotation.y(), 0.0).normalized()));
  EXPECT_LT(expected.angularDistance(modified.feet[kLeft].orientation), 1e-12);
  EXPECT_TRUE(modified.feet[kLeft].position.isApprox(s.targets.feet[kLeft].position, 1e-15));
  EXPECT_TRUE(modified.feet[kLeft].angular_velocity.isApprox(
      yaw * Eigen::Vector3d(m.rotation_rate.x(), m.rotation_rate.y(), 0.0), 1e-12));
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
