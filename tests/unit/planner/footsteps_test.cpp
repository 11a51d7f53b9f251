#include "lola/planner/footsteps.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lola::planner {
namespace {

using pattern::Foot;

TEST(Geometry, ComposeAndRelativeAreInverse) {
  const Pose2 a{0.3, -0.2, 0.7}, b{0.1, 0.05, -0.3};
  const Pose2 c = compose(a, b);
  const Pose2 back = relative(a, c);
  EXPECT_NEAR(back.x, b.x, 1e-15);
  EXPECT_NEAR(back.y, b.y, 1e-15);
  EXPECT_NEAR(back.yaw, b.yaw, 1e-15);
  EXPECT_NEAR(wrap_angle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-15);
}

TEST(Geometry, SupportMarginOfOneAndTwoSoles) {
  const SoleSize sole{0.22, 0.10};
  const std::array<Pose2, 2> feet{Pose2{0.0, 0.09, 0.0}, Pose2{0.0, -0.09, 0.0}};
  EXPECT_NEAR(support_margin({0.0, 0.09}, feet, 1, sole), 0.05, 1e-12);
  EXPECT_NEAR(support_margin({0.1, 0.09}, feet, 1, sole), 0.01, 1e-12);
  EXPECT_LT(support_margin({0.0, 0.0}, feet, 1, sole), 0.0);
  EXPECT_NEAR(support_margin({0.0, 0.0}, feet, 2, sole), 0.11, 1e-12);  // the hull's front edge
  EXPECT_NEAR(support_margin({0.0, 0.13}, feet, 2, sole), 0.01, 1e-12);
  const std::array<Pose2, 2> turned{Pose2{0.0, 0.0, M_PI / 2}, Pose2{}};
  EXPECT_NEAR(support_margin({0.0, 0.1}, turned, 1, sole), 0.01, 1e-12);
}

TEST(WalkingFrame, IntegratesArcsExactly) {
  const Velocity v{0.2, 0.0, 0.5};
  const Pose2 half = integrate_velocity({1.0, 0.0, 0.0}, v, M_PI / 0.5);
  EXPECT_NEAR(half.x, 1.0, 1e-12);
  EXPECT_NEAR(half.y, 2 * 0.2 / 0.5, 1e-12);  // a semicircle of radius v / yaw rate
  EXPECT_NEAR(half.yaw, M_PI, 1e-12);
  const Pose2 straight = integrate_velocity({}, {0.3, -0.1, 0.0}, 2.0);
  EXPECT_NEAR(straight.x, 0.6, 1e-15);
  EXPECT_NEAR(straight.y, -0.2, 1e-15);
  const Pose2 almost = integrate_velocity({}, {0.3, -0.1, 1e-12}, 2.0);
  EXPECT_NEAR(almost.x, straight.x, 1e-12);
  EXPECT_NEAR(almost.y, straight.y, 1e-12);

  WalkingFrame frame;
  frame.reset(1000, {0.5, 0.0, 0.0});
  frame.set_velocity(2000, {0.4, 0.0, 0.0});
  frame.set_velocity(3000, {});
  EXPECT_NEAR(frame.pose_at(0).x, 0.5, 1e-15);
  EXPECT_NEAR(frame.pose_at(2500).x, 0.7, 1e-12);
  EXPECT_NEAR(frame.pose_at(9000).x, 0.9, 1e-12);
  EXPECT_EQ(frame.velocity_at(2500).vx, 0.4);
  frame.set_velocity(2500, {0.0, 0.1, 0.0});  // replaces what followed 2.5 s
  EXPECT_NEAR(frame.pose_at(3500).y, 0.1, 1e-12);
  EXPECT_NEAR(frame.pose_at(3500).x, 0.7, 1e-12);
  frame.reanchor({0.7, 0.0, 0.0}, {0.75, 0.02, 0.0});
  EXPECT_NEAR(frame.pose_at(3500).x, 0.75, 1e-12);
  EXPECT_NEAR(frame.pose_at(3500).y, 0.12, 1e-12);
}

class Limits : public ::testing::Test {
 protected:
  StepLimits limits{StepLimitsConfig{}, SoleSize{0.22, 0.10}};
  FootPose right{{0.0, -0.09, 0.0}, 0.0};
};

TEST_F(Limits, ClampKeepsTheFeetApartAndWithinReach) {
  // Asked to land on the other side: put beside the stance foot at the minimum distance.
  const FootPose crossed = limits.clamp(right, Foot::kLeft, {{0.1, -0.2, 0.0}, 0.0});
  EXPECT_NEAR(crossed.pose.y, -0.09 + 0.14, 1e-12);
  EXPECT_NEAR(crossed.pose.x, 0.1, 1e-12);
  const FootPose far = limits.clamp(right, Foot::kLeft, {{0.9, 0.5, 0.0}, 0.0});
  EXPECT_NEAR(far.pose.x, 0.45, 1e-12);
  EXPECT_NEAR(far.pose.y, -0.09 + 0.32, 1e-12);
  const FootPose turned_in = limits.clamp(right, Foot::kLeft, {{0.0, 0.09, -0.5}, 0.0});
  EXPECT_NEAR(turned_in.pose.yaw, -0.2, 1e-12);
  const FootPose turned_out = limits.clamp(right, Foot::kLeft, {{0.0, 0.09, 0.9}, 0.0});
  EXPECT_NEAR(turned_out.pose.yaw, 0.4, 1e-12);
  // Turned by 0.4 rad the sole reaches further sideways: the minimum distance widens.
  EXPECT_NEAR(limits.min_lateral_distance(0.4),
              0.05 + 0.11 * std::sin(0.4) + 0.05 * std::cos(0.4) + 0.01, 1e-12);
  EXPECT_GT(limits.min_lateral_distance(0.4), 0.14);
  EXPECT_EQ(limits.min_lateral_distance(0.0), 0.14);
  // The right foot mirrors the left.
  const FootPose left{{0.0, 0.09, 0.0}, 0.0};
  const FootPose mirrored = limits.clamp(left, Foot::kRight, {{0.1, 0.2, 0.0}, 0.0});
  EXPECT_NEAR(mirrored.pose.y, 0.09 - 0.14, 1e-12);
  EXPECT_TRUE(limits.check(left, Foot::kRight, right).empty());
}

TEST_F(Limits, CheckSaysWhatIsWrong) {
  EXPECT_EQ(limits.check(right, Foot::kLeft, {{0.0, 0.0, 0.0}, 0.0}),
            "0.09 m beside the right foot, closer than 0.14 m (the feet would touch or cross)");
  EXPECT_EQ(limits.check(right, Foot::kLeft, {{-0.3, 0.09, 0.0}, 0.0}),
            "0.3 m behind the right foot, more than max_step_backward_m 0.2");
  EXPECT_EQ(limits.check(right, Foot::kLeft, {{0.0, 0.09, -0.3}, 0.0}),
            "turned in by 0.3 rad towards the right foot, more than max_yaw_in_rad 0.2");
  EXPECT_EQ(limits.check(right, Foot::kLeft, {{0.0, 0.5, 0.0}, 0.0}),
            "0.59 m beside the right foot, farther than max_lateral_distance_m 0.32");
  const Velocity v = limits.clamp(Velocity{1.0, -0.5, 2.0});
  EXPECT_EQ(v.vx, 0.6);
  EXPECT_EQ(v.vy, -0.1);
  EXPECT_EQ(v.yaw_rate, 0.35);
}

TEST_F(Limits, FrameStepsAlternateAndStopSideBySide) {
  WalkingFrame frame;
  frame.reset(0, {});
  frame.set_velocity(1000, {0.4, 0.0, 0.0});
  StepSequenceStart start;
  start.feet = stance_around({}, 0.18, 0.0);
  start.first_liftoff = 1000;
  const auto steps = frame_steps(frame, Gait::kWalk, 0, 4, start, StepDurations{}, limits);
  ASSERT_EQ(steps.size(), 5u);  // 4 walking, 1 closing
  EXPECT_EQ(steps[0].side, Foot::kLeft);
  EXPECT_EQ(steps[1].side, Foot::kRight);
  EXPECT_NEAR(steps[0].target.pose.x, 0.4 * 0.64, 1e-12);
  EXPECT_NEAR(steps[2].target.pose.x - steps[1].target.pose.x, 0.4 * 0.8, 1e-12);
  EXPECT_NEAR(steps[4].target.pose.x, steps[3].target.pose.x, 1e-12);
  EXPECT_EQ(steps[1].liftoff, steps[0].touchdown + 160);
  EXPECT_EQ(steps[4].index, 4u);
}

}  // namespace
}  // namespace lola::planner
