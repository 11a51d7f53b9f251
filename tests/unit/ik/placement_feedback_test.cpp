// LocalStabilizer step 5b, swing foot placement feedback: the real swing sole relative to the
// stance sole (measured joint angles, measured inclination) against the planned relative;
// the correction integrates the difference with T_p, saturates at c_max, is applied to the
// swing target, is off with placement_feedback = false, and fades out in double support.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "ik_test_support.hpp"
#include "lola/local_stabilizer_ik/local_stabilizer.hpp"
#include "lola/local_stabilizer_ik/whole_body_ik.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using model::kLeft;
using model::kRight;
constexpr double kTick = 0.001;  // [s]

LocalStabilizerConfig without_fade() {
  LocalStabilizerConfig config;
  config.fade_time = 0.0;
  return config;
}

/// Single support on the right foot with the left one planned in swing; the measured posture
/// is the nominal one, the inclination valid and zero. No force/torque sensor input: the
/// foot rotations and the height difference stay zero, only step 5b acts.
struct Swinging {
  const model::Robot& robot = testing::lola_robot();
  TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot),
                                            robot.description.nominal_posture());
  SensorInput sensors;

  Swinging() {
    targets.contact[kLeft] = false;
    targets.contact[kRight] = true;
    sensors.joint_position = robot.description.nominal_posture();
    sensors.inclination_valid = true;
    sensors.contact = {false, true};
  }
};

TEST(PlacementFeedback, NoErrorNoCorrection) {
  Swinging s;
  LocalStabilizer stabilizer(s.robot, without_fade(), kTick);
  for (int k = 0; k < 200; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const LocalStabilizerState& state = stabilizer.state();
  EXPECT_LT(state.feet[kLeft].placement.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(state.feet[kRight].placement, Eigen::Vector3d::Zero());
  // The real relative is the planned one (the nominal soles side by side).
  const Eigen::Vector3d planned =
      s.targets.feet[kLeft].position - s.targets.feet[kRight].position;
  EXPECT_LT((state.swing_relative - planned).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(state.swing_relative.y(), 0.18, 0.01);
}

TEST(PlacementFeedback, ShortFootGrowsAForwardCorrectionUpToTheLimit) {
  // The left target 1 cm further forward than the measured posture puts the sole: the real
  // foot is 1 cm short in x. Open loop (the measured posture does not follow), so the
  // correction grows at 1 cm / T_p until it saturates.
  Swinging s;
  const LocalStabilizerConfig config = without_fade();
  s.targets.feet[kLeft].position.x() += 0.01;
  LocalStabilizer stabilizer(s.robot, config, kTick);
  const double rate = 0.01 / config.placement_time_constant;  // [m/s]
  double previous = 0.0;
  for (int k = 1; k <= 300; ++k) {
    const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
    const Eigen::Vector3d& c = state.feet[kLeft].placement;
    EXPECT_GT(c.x(), 0.0) << k;
    EXPECT_GE(c.x(), previous) << k;
    EXPECT_LE(c.x(), config.max_placement_correction) << k;
    EXPECT_NEAR(c.x(), std::min(k * kTick * rate, config.max_placement_correction), 1e-9) << k;
    EXPECT_LT(std::abs(c.y()) + std::abs(c.z()), 1e-9) << k;
    EXPECT_EQ(state.feet[kRight].placement, Eigen::Vector3d::Zero()) << k;
    if (k * kTick * rate < config.max_placement_correction - 1e-9) {
      EXPECT_NEAR(state.feet[kLeft].placement_rate.x(), rate, 1e-6) << k;
    }
    previous = c.x();
  }
  EXPECT_DOUBLE_EQ(stabilizer.state().feet[kLeft].placement.x(), config.max_placement_correction);
  EXPECT_NEAR(stabilizer.state().feet[kLeft].placement_rate.x(), 0.0, 1e-12);

  // apply() moves the swing target by the correction, the stance target not at all.
  TaskTargets applied = s.targets;
  stabilizer.apply(applied);
  EXPECT_LT((applied.feet[kLeft].position - s.targets.feet[kLeft].position -
             stabilizer.state().feet[kLeft].placement)
                .norm(),
            1e-15);
  EXPECT_NEAR(applied.feet[kLeft].position.x() - s.targets.feet[kLeft].position.x(),
              config.max_placement_correction, 1e-12);
  EXPECT_EQ(applied.feet[kRight].position, s.targets.feet[kRight].position);
  EXPECT_LT((applied.feet[kLeft].orientation.coeffs() - s.targets.feet[kLeft].orientation.coeffs())
                .norm(),
            1e-12);
}

TEST(PlacementFeedback, ApplyAddsTheCorrectionAndItsRate) {
  Swinging s;
  s.targets.feet[kLeft].position.x() += 0.01;
  s.targets.feet[kLeft].linear_velocity = Eigen::Vector3d(0.4, 0.0, 0.1);
  LocalStabilizer stabilizer(s.robot, without_fade(), kTick);
  for (int k = 0; k < 50; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const FootModification& m = stabilizer.state().feet[kLeft];
  ASSERT_GT(m.placement.x(), 0.01);
  TaskTargets applied = s.targets;
  stabilizer.apply(applied);
  EXPECT_NEAR(applied.feet[kLeft].position.x(), s.targets.feet[kLeft].position.x() + m.placement.x(),
              1e-15);
  EXPECT_NEAR(applied.feet[kLeft].linear_velocity.x(), 0.4 + m.placement_rate.x(), 1e-12);
  EXPECT_GT(m.placement_rate.x(), 0.0);
}

TEST(PlacementFeedback, ClosedLoopDrivesTheRealFootOntoTheTarget) {
  // The "real robot": the IK's posture for the applied targets, but its left foot ends up
  // 1 cm behind the target (a drive deflection). The correction converges to +1 cm with
  // dc/dt = (1 cm - c) / T_p (one tick of measurement delay).
  Swinging s;
  const LocalStabilizerConfig config = without_fade();
  LocalStabilizer stabilizer(s.robot, config, kTick);
  WholeBodyIk plant(s.robot, WholeBodyIkConfig{}, kTick);
  TaskTargets deflected = s.targets;
  deflected.feet[kLeft].position.x() -= 0.01;
  ASSERT_TRUE(plant.solve(deflected, 20, 1e-11).converged);
  s.sensors.joint_position = plant.q();

  double previous = 0.0;
  double expected = 0.0;  // the discrete law, with the one-tick delay of the plant
  for (int k = 1; k <= 100; ++k) {
    const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
    const double c = state.feet[kLeft].placement.x();
    expected += kTick * (0.01 - expected) / config.placement_time_constant;
    EXPECT_GT(c, 0.0) << k;
    EXPECT_GT(c, previous) << k;
    EXPECT_LE(c, 0.01 + 1e-9) << k;
    EXPECT_NEAR(c, expected, 1e-7) << k;
    EXPECT_LT(state.feet[kLeft].placement.tail<2>().cwiseAbs().maxCoeff(), 1e-7) << k;
    previous = c;
    // The plant follows the applied targets, 1 cm short.
    TaskTargets applied = s.targets;
    stabilizer.apply(applied);
    applied.feet[kLeft].position.x() -= 0.01;
    ASSERT_TRUE(plant.solve(applied, 20, 1e-11).converged) << k;
    s.sensors.joint_position = plant.q();
  }
  // After 100 ticks (3.3 T_p) within 4 % of the 1 cm, and the real foot within 0.4 mm of
  // the (unmodified) target.
  const double c = stabilizer.state().feet[kLeft].placement.x();
  EXPECT_GT(c, 0.0096);
  EXPECT_LT(c, 0.0100);
  const Eigen::Vector3d wanted = s.targets.feet[kLeft].position - s.targets.feet[kRight].position;
  stabilizer.step(s.targets, s.sensors, true);
  EXPECT_LT((stabilizer.state().swing_relative - wanted).norm(), 4e-4);
}

TEST(PlacementFeedback, OffWhenDisabledInTheConfig) {
  Swinging s;
  LocalStabilizerConfig config = without_fade();
  config.placement_feedback = false;
  s.targets.feet[kLeft].position.x() += 0.01;
  LocalStabilizer stabilizer(s.robot, config, kTick);
  for (int k = 0; k < 200; ++k) {
    const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
    EXPECT_EQ(state.feet[kLeft].placement, Eigen::Vector3d::Zero()) << k;
    EXPECT_EQ(state.feet[kLeft].placement_rate, Eigen::Vector3d::Zero()) << k;
  }
  TaskTargets applied = s.targets;
  stabilizer.apply(applied);
  EXPECT_EQ(applied.feet[kLeft].position, s.targets.feet[kLeft].position);
}

TEST(PlacementFeedback, OffWithoutAValidInclinationOrPosture) {
  Swinging s;
  s.targets.feet[kLeft].position.x() += 0.01;
  {
    LocalStabilizer stabilizer(s.robot, without_fade(), kTick);
    SensorInput sensors = s.sensors;
    sensors.inclination_valid = false;
    for (int k = 0; k < 50; ++k)
      EXPECT_EQ(stabilizer.step(s.targets, sensors, true).feet[kLeft].placement,
                Eigen::Vector3d::Zero());
  }
  {
    LocalStabilizer stabilizer(s.robot, without_fade(), kTick);
    SensorInput sensors = s.sensors;
    sensors.joint_position.resize(0);  // not sized: no measured posture
    for (int k = 0; k < 50; ++k)
      EXPECT_EQ(stabilizer.step(s.targets, sensors, true).feet[kLeft].placement,
                Eigen::Vector3d::Zero());
  }
}

TEST(PlacementFeedback, DecaysOnceBothFeetArePlannedDown) {
  Swinging s;
  const LocalStabilizerConfig config = without_fade();
  s.targets.feet[kLeft].position.x() += 0.01;
  LocalStabilizer stabilizer(s.robot, config, kTick);
  for (int k = 0; k < 60; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const double built = stabilizer.state().feet[kLeft].placement.x();
  ASSERT_NEAR(built, 60 * kTick * 0.01 / config.placement_time_constant, 1e-9);

  // Touchdown: both feet planned down. The same 1 cm error remains, but c fades out,
  // c(k+1) = c(k) (1 - tick / placement_fade_time).
  s.targets.contact[kLeft] = true;
  double previous = built;
  const double factor = 1.0 - kTick / config.placement_fade_time;
  const int ticks = static_cast<int>(std::ceil(5.0 * config.placement_fade_time / kTick));  // e^-5
  for (int k = 1; k <= ticks; ++k) {
    const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
    const double c = state.feet[kLeft].placement.x();
    EXPECT_LT(c, previous) << k;
    EXPECT_GT(c, 0.0) << k;
    EXPECT_NEAR(c, built * std::pow(factor, k), 1e-12) << k;
    EXPECT_EQ(state.swing_relative, Eigen::Vector3d::Zero()) << k;
    previous = c;
  }
  EXPECT_LT(stabilizer.state().feet[kLeft].placement.x(), 0.01 * built);
  EXPECT_EQ(stabilizer.state().feet[kRight].placement, Eigen::Vector3d::Zero());
}

TEST(PlacementFeedback, FadeScalesTheOutput) {
  // With the default fade-in (fade_time 0.1 s) the output is s c while c integrates at full
  // rate: after 50 ticks s = smoothstep(0.5) = 0.5.
  Swinging s;
  LocalStabilizerConfig config;
  ASSERT_NEAR(config.fade_time, 0.1, 1e-12);
  s.targets.feet[kLeft].position.x() += 0.01;
  LocalStabilizer stabilizer(s.robot, config, kTick);
  for (int k = 0; k < 50; ++k)
    stabilizer.step(s.targets, s.sensors, true);
  const LocalStabilizerState& state = stabilizer.state();
  EXPECT_NEAR(state.fade, 0.5, 1e-9);
  const double c = 50 * kTick * 0.01 / config.placement_time_constant;
  EXPECT_NEAR(state.feet[kLeft].placement.x(), 0.5 * c, 1e-9);
}

TEST(PlacementFeedback, MeasuredTiltRaisesTheSwingFoot) {
  // Standing on the right foot, the robot tilted about +x (its top to the right) by 0.02 rad:
  // the left sole, 0.18 m to the left, is higher than the stance sole by 0.18 sin(0.02), so
  // the correction lowers the swing target.
  Swinging s;
  s.sensors.inclination = Eigen::Vector2d(0.02, 0.0);
  LocalStabilizer stabilizer(s.robot, without_fade(), kTick);
  const LocalStabilizerState& state = stabilizer.step(s.targets, s.sensors, true);
  const Eigen::Vector3d planned =
      s.targets.feet[kLeft].position - s.targets.feet[kRight].position;
  EXPECT_NEAR(state.swing_relative.z(), planned.y() * std::sin(0.02), 1e-6);
  EXPECT_GT(state.swing_relative.z(), 0.003);
  EXPECT_LT(state.feet[kLeft].placement.z(), 0.0);
  // A forward lean (about +y) of side-by-side soles changes no height, to first order.
  Swinging t;
  t.sensors.inclination = Eigen::Vector2d(0.0, 0.02);
  LocalStabilizer forward(t.robot, without_fade(), kTick);
  EXPECT_LT(std::abs(forward.step(t.targets, t.sensors, true).swing_relative.z()), 1e-6);
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
