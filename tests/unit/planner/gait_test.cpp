// The gaits end to end: plans as a consumer follows them, sampled every ms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "checks.hpp"

namespace lola::planner {
namespace {

using test::PlanRunner;

constexpr double kMargin = 0.015;  // zmp_margin_m: the ZMP stays this far inside [m]

/// Swing feet start and end at rest, rise to the step height and never go below the ground.
void expect_swing_profiles(const PlanRunner& r, double step_height) {
  for (const auto& [index, step] : r.footsteps()) {
    const std::size_t lo = static_cast<std::size_t>(std::llround(step.t_liftoff_s * 1000.0));
    const std::size_t td = static_cast<std::size_t>(std::llround(step.t_touchdown_s * 1000.0));
    if (td >= r.timeline().size()) continue;
    const int f = pattern::foot_index(step.side);
    for (const std::size_t k : {lo, td}) {
      const auto& foot = r.timeline()[k].sample.feet[f];
      EXPECT_LT(foot.velocity.norm() + std::abs(foot.yaw_rate), 1e-9) << "step " << index;
      EXPECT_LT(foot.acceleration.norm() + std::abs(foot.yaw_acceleration), 1e-9)
          << "step " << index;
    }
    double apex = -1.0, lowest = 1.0;
    for (std::size_t k = lo; k <= td; ++k) {
      apex = std::max(apex, r.timeline()[k].sample.feet[f].position.z());
      lowest = std::min(lowest, r.timeline()[k].sample.feet[f].position.z());
    }
    EXPECT_NEAR(apex, step.position.z() + step_height, 1e-6) << "step " << index;
    EXPECT_GE(lowest, -1e-12) << "step " << index;
    EXPECT_EQ(r.timeline()[(lo + td) / 2].sample.feet[f].contact, pattern::Contact::kSwing);
    EXPECT_NEAR(r.timeline()[td].sample.feet[f].position.x(), step.position.x(), 1e-12);
    EXPECT_NEAR(r.timeline()[td].sample.feet[f].position.y(), step.position.y(), 1e-12);
  }
}

/// The CoM starts and ends at rest, centred between the feet at the end.
void expect_rest_at_both_ends(const PlanRunner& r) {
  const auto& first = r.timeline().front().sample;
  const auto& last = r.timeline().back().sample;
  EXPECT_LT(first.com_velocity.norm() + first.com_acceleration.norm(), 1e-12);
  EXPECT_LT(last.com_velocity.norm(), 1e-9);
  EXPECT_LT(last.com_acceleration.norm(), 1e-9);
  const Eigen::Vector3d middle = 0.5 * (last.feet[0].position + last.feet[1].position);
  EXPECT_NEAR(last.com_position.x(), middle.x(), 1e-9);
  EXPECT_NEAR(last.com_position.y(), middle.y(), 1e-9);
  EXPECT_EQ(last.support, pattern::Support::kDouble);
}

TEST(Gait, StandsAtTheNominalStanceWithoutACommand) {
  PlanRunner r;
  r.run_until(2000);
  const auto& s = r.timeline().back().sample;
  const RobotStance& robot = test::lola_stance();
  EXPECT_NEAR(robot.com_height_m, 0.9348, 1e-3);
  EXPECT_NEAR(s.com_position.z(), robot.com_height_m, 1e-12);
  EXPECT_NEAR(s.com_position.y(), 0.0, 1e-12);
  EXPECT_NEAR(s.feet[0].position.y(), 0.09, 1e-9);
  EXPECT_NEAR(s.feet[1].position.y(), -0.09, 1e-9);
  EXPECT_EQ(r.plans().size(), 1u);
  EXPECT_EQ(r.plans()[0].revision, 1u);
  EXPECT_EQ(s.support, pattern::Support::kDouble);
  EXPECT_EQ(s.footstep, -1);
}

TEST(Gait, StepsInPlaceFor20Seconds) {
  PlanRunner r;
  r.at(100, test::step_in_place());
  r.at(20100, test::stand());
  r.run_until(24000);
  const auto steps = r.footsteps();
  EXPECT_GE(steps.size(), 25u);
  for (const auto& [index, step] : steps) {
    const double y = step.side == pattern::Foot::kLeft ? 0.09 : -0.09;
    EXPECT_NEAR(step.position.x(), 0.0, 1e-9) << "step " << index;
    EXPECT_NEAR(step.position.y(), y, 1e-9) << "step " << index;
    EXPECT_NEAR(step.yaw, 0.0, 1e-12) << "step " << index;
  }
  double sway = 0.0;
  for (const auto& t : r.timeline()) {
    const auto& s = t.sample;
    sway = std::max(sway, std::abs(s.com_position.y()));
    EXPECT_LT(s.com_position.y(), s.feet[0].position.y()) << t.tick;
    EXPECT_GT(s.com_position.y(), s.feet[1].position.y()) << t.tick;
    EXPECT_NEAR(s.com_position.x(), 0.0, 1e-9) << t.tick;
  }
  const auto [margin, where] = test::min_zmp_margin(r);
  std::printf(
      "[figures] step in place 20 s: %zu steps, lateral CoM sway +-%.4f m, min ZMP margin "
      "%.4f m (at %.3f s)\n",
      steps.size(), sway, margin, where * 1e-3);
  EXPECT_GT(sway, 0.03);  // the CoM moves over each stance foot in turn
  EXPECT_GE(margin, kMargin);
  expect_swing_profiles(r, 0.05);
  expect_rest_at_both_ends(r);
  test::expect_c2_everywhere(r);
  test::expect_continuous_switches(r);
}

void walk_forward(double v) {
  PlanRunner r;
  const double distance = 5.0;
  const Tick walking = static_cast<Tick>(std::llround(distance / v * 1000.0));
  r.at(100, test::walk(v));
  r.at(100 + walking, test::stand());
  r.run_until(100 + walking + 4500);
  const auto steps = r.footsteps();
  // Steady steps are v * step time long; the first one, flown while the frame starts, shorter.
  double worst_length_error = 0.0;
  std::vector<pattern::Footstep> list;
  for (const auto& [i, s] : steps)
    list.push_back(s);
  for (std::size_t k = 2; k + 3 < list.size(); ++k)
    worst_length_error = std::max(
        worst_length_error, std::abs(list[k].position.x() - list[k - 1].position.x() - v * 0.8));
  EXPECT_LT(worst_length_error, 1e-9);
  EXPECT_NEAR(list[0].position.x(), v * 0.64, 1e-9);
  // In steady single support the ZMP of the carried CoM pieces sits on the stance foot's centre:
  // what it is off by is the error of the quintic pieces against the exact LIPM.
  double zmp_off_centre = 0.0;
  const double w2 = 1.0 / (r.planner().omega() * r.planner().omega());
  for (std::size_t k = 3; k + 3 < list.size(); ++k) {
    const std::size_t lo = static_cast<std::size_t>(std::llround(list[k].t_liftoff_s * 1000.0));
    const std::size_t td = static_cast<std::size_t>(std::llround(list[k].t_touchdown_s * 1000.0));
    for (std::size_t i = lo; i < td; ++i) {
      const auto& s = r.timeline()[i].sample;
      const auto& stance = s.feet[pattern::foot_index(pattern::other_foot(list[k].side))];
      const Eigen::Vector2d zmp = s.com_position.head<2>() - s.com_acceleration.head<2>() * w2;
      zmp_off_centre = std::max(zmp_off_centre, (zmp - stance.position.head<2>()).norm());
    }
  }
  EXPECT_LT(zmp_off_centre, 2e-4);
  const auto& last = r.timeline().back().sample;
  const double reached = 0.5 * (last.feet[0].position.x() + last.feet[1].position.x());
  EXPECT_NEAR(reached, v * static_cast<double>(walking) * 1e-3, 1e-9);      // v x commanded time
  EXPECT_NEAR(last.feet[0].position.x(), last.feet[1].position.x(), 1e-9);  // side by side
  const auto [margin, where] = test::min_zmp_margin(r);
  std::size_t most_segments = 0;
  for (const auto& p : r.plans())
    most_segments = std::max(most_segments, p.segments().size());
  std::printf(
      "[figures] walk %.1f m/s for %.1f m: %zu steps of %.3f m (error %.1e m), reached "
      "%.6f m, min ZMP margin %.4f m (at %.3f s), %zu plans, <= %zu segments, single support "
      "ZMP within %.1e m of the foot centre\n",
      v, distance, list.size(), v * 0.8, worst_length_error, reached, margin, where * 1e-3,
      r.plans().size(), most_segments, zmp_off_centre);
  EXPECT_GE(margin, kMargin);
  expect_swing_profiles(r, 0.05);
  expect_rest_at_both_ends(r);
  test::expect_c2_everywhere(r);
  test::expect_continuous_switches(r);
  bool sides_kept = false;
  EXPECT_GT(test::min_sole_gap(r, &sides_kept), 0.0);
  EXPECT_TRUE(sides_kept);
}

TEST(Gait, WalksForward5mAt0_3) {
  walk_forward(0.3);
}
TEST(Gait, WalksForward5mAt0_5) {
  walk_forward(0.5);
}

TEST(Gait, TurnsNinetyDegreesWhileWalking) {
  PlanRunner r;
  const double yaw_rate = 0.3;
  const Tick turning = static_cast<Tick>(std::llround(M_PI / 2 / yaw_rate * 1000.0));
  r.at(100, test::walk(0.1, 0.0, yaw_rate));
  r.at(100 + turning, test::stand());
  r.run_until(100 + turning + 5000);
  const auto& last = r.timeline().back().sample;
  const double heading = 0.5 * (last.feet[0].yaw + last.feet[1].yaw);
  const auto [margin, where] = test::min_zmp_margin(r);
  bool sides_kept = false;
  const double gap = test::min_sole_gap(r, &sides_kept);
  std::printf(
      "[figures] turn 90 deg at 0.3 rad/s: final heading %.3f deg (feet %.3f / %.3f, body "
      "%.3f), min sole gap %.4f m, min ZMP margin %.4f m\n",
      heading * 180 / M_PI, last.feet[0].yaw * 180 / M_PI, last.feet[1].yaw * 180 / M_PI,
      last.body_rpy.z() * 180 / M_PI, gap, margin);
  EXPECT_NEAR(heading, M_PI / 2, M_PI / 180);
  EXPECT_NEAR(last.feet[0].yaw, last.feet[1].yaw, 1e-9);
  EXPECT_NEAR(last.body_rpy.z(), heading, 1e-9);
  EXPECT_GT(gap, 0.0);
  EXPECT_TRUE(sides_kept);
  EXPECT_GE(margin, kMargin);
  expect_swing_profiles(r, 0.05);
  expect_rest_at_both_ends(r);
  test::expect_c2_everywhere(r);
  test::expect_continuous_switches(r);
}

TEST(Gait, StepsSidewaysWithoutCrossingTheFeet) {
  for (const double vy : {0.1, -0.1}) {
    PlanRunner r;
    r.at(100, test::walk(0.0, vy, 0.0));
    r.at(4100, test::stand());
    r.run_until(9000);
    const auto& last = r.timeline().back().sample;
    EXPECT_NEAR(0.5 * (last.feet[0].position.y() + last.feet[1].position.y()), vy * 4.0, 1e-6);
    bool sides_kept = false;
    const double gap = test::min_sole_gap(r, &sides_kept);
    const auto [margin, where] = test::min_zmp_margin(r);
    double closest = 1.0;
    for (const auto& t : r.timeline())
      closest = std::min(closest, t.sample.feet[0].position.y() - t.sample.feet[1].position.y());
    std::printf(
        "[figures] sideways %.2f m/s: closest sole centres %.4f m, min sole gap %.4f m, "
        "min ZMP margin %.4f m\n",
        vy, closest, gap, margin);
    EXPECT_GE(closest, 0.14 - 1e-9);
    EXPECT_GT(gap, 0.0);
    EXPECT_TRUE(sides_kept);
    EXPECT_GE(margin, kMargin);
    test::expect_c2_everywhere(r);
    test::expect_continuous_switches(r);
  }
}

TEST(Gait, VelocityCommandsAreBounded) {
  PlanRunner r;
  r.at(100, test::walk(2.0, 1.0, 3.0));
  r.run_until(6000);
  const auto steps = r.footsteps();
  double longest = 0.0, widest = 0.0;
  std::vector<pattern::Footstep> list;
  for (const auto& [i, s] : steps)
    list.push_back(s);
  for (std::size_t k = 1; k < list.size(); ++k) {
    const Pose2 from{list[k - 1].position.x(), list[k - 1].position.y(), list[k - 1].yaw};
    const Pose2 to{list[k].position.x(), list[k].position.y(), list[k].yaw};
    const Pose2 rel = relative(from, to);
    longest = std::max(longest, rel.x);
    widest = std::max(widest, std::abs(rel.y));
  }
  EXPECT_LE(longest, 0.45 + 1e-9);
  EXPECT_LE(widest, 0.32 + 1e-9);
  bool sides_kept = false;
  EXPECT_GT(test::min_sole_gap(r, &sides_kept), 0.0);
  EXPECT_TRUE(sides_kept);
  EXPECT_GE(test::min_zmp_margin(r).first, kMargin);
}

}  // namespace
}  // namespace lola::planner
