// Re-plans: commands at any moment of the gait, re-anchoring at a touchdown that landed away
// from the plan, explicit footsteps, refusals, determinism and a restarted planner's replay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "checks.hpp"

namespace lola::planner {
namespace {

using test::PlanRunner;

TEST(Replan, CommandsAtAnyMomentJoinTheRunningMotion) {
  // Commands land in single support, double support, the start's weight shift and a stop's
  // final shift; every switch must be C2 for the CoM and the body, and continuous for the feet.
  PlanRunner r;
  r.at(100, test::walk(0.3));
  r.at(700, test::walk(0.5));               // during the start's weight shift
  r.at(2630, test::walk(0.2, 0.05, 0.2));   // single support
  r.at(4010, test::walk(0.4, 0.0, -0.25));  // double support
  r.at(6000, test::step_in_place());
  r.at(8000, test::stand());
  r.at(10200, test::walk(-0.15));  // during the stop's final shift
  r.at(13000, test::walk(0.0, -0.08, 0.3));
  r.at(16000, test::stand());
  r.run_until(22000);
  for (const auto& o : r.outcomes())
    EXPECT_EQ(o.result, PlanOutcome::Result::kNewPlan) << o.reason;
  const test::SwitchJumps j = test::switch_jumps(r);
  const auto [margin, where] = test::min_zmp_margin(r);
  bool sides_kept = false;
  const double gap = test::min_sole_gap(r, &sides_kept);
  int extra = 0;
  for (const auto& o : r.outcomes())
    extra = std::max(extra, o.extra_kept_steps);
  std::printf(
      "[figures] mixed commands: %d switches, largest jump CoM %.1e m %.1e m/s %.1e "
      "m/s^2, feet %.1e, body %.1e rad/s^2; min ZMP margin %.4f m (at %.3f s); min sole "
      "gap %.4f m; at most %d extra kept steps\n",
      j.switches, j.com[0], j.com[1], j.com[2], j.feet[0], j.body[2], margin, where * 1e-3, gap,
      extra);
  test::expect_continuous_switches(r);
  test::expect_c2_everywhere(r);
  EXPECT_GE(margin, 0.015);
  EXPECT_GT(gap, 0.0);
  EXPECT_TRUE(sides_kept);
  const auto& last = r.timeline().back().sample;
  EXPECT_LT(last.com_velocity.norm() + last.com_acceleration.norm(), 1e-9);
}

TEST(Replan, ChangesOnlyFutureStepsAndIncrementsTheRevision) {
  PlanRunner r;
  r.at(100, test::walk(0.3));
  r.run_until(3000);
  const auto before = r.footsteps();
  const uint32_t revision = r.planner().pattern().revision;
  const std::size_t plans = r.plans().size();
  r.at(3001, test::walk(0.5));  // effective at 3.251 s: step 2 is in the air (2.75..3.39 s)
  r.run_until(6000);
  ASSERT_GT(r.plans().size(), plans);
  EXPECT_EQ(r.plans()[plans].revision, revision + 1);
  EXPECT_EQ(r.plans()[plans].start_tick, 3251u);
  const auto after = r.footsteps();
  for (uint32_t i = 0; i <= 2; ++i)
    EXPECT_EQ(after.at(i).position, before.at(i).position) << i;
  EXPECT_GT(after.at(4).position.x() - after.at(3).position.x(), 0.3);  // longer steps later
}

TEST(Replan, ReanchorsTheFollowingStepsAtAModifiedTouchdown) {
  // The same walk twice; in the second a touchdown is reported 3 cm forward and 2 cm to the
  // right of the plan: every following step moves by that, the foot stands where it landed.
  PlanRunner reference, r;
  for (PlanRunner* p : {&reference, &r})
    p->at(100, test::walk(0.3));
  reference.run_until(9000);
  const auto planned = reference.footsteps();
  const uint32_t k = 4;  // left, lands at 4.99 s
  Touchdown td;
  td.step_index = k;
  td.side = planned.at(k).side;
  const Eigen::Vector3d error(0.03, -0.02, 0.0);
  td.pose = {planned.at(k).position.x() + error.x(), planned.at(k).position.y() + error.y(),
             planned.at(k).yaw};
  r.touchdown_at(5000, td);
  // Step 6 then lands where the re-anchored plan has it: that changes nothing.
  Touchdown exact;
  exact.step_index = 6;
  exact.side = planned.at(6).side;
  exact.pose = {planned.at(6).position.x() + error.x(), planned.at(6).position.y() + error.y(),
                planned.at(6).yaw};
  r.touchdown_at(6700, exact);
  r.run_until(9000);
  const auto moved = r.footsteps();
  EXPECT_EQ(r.outcomes().size(), reference.outcomes().size() + 2);
  EXPECT_EQ(std::count_if(
                r.outcomes().begin(), r.outcomes().end(),
                [](const PlanOutcome& o) { return o.result == PlanOutcome::Result::kUnchanged; }),
            1);
  for (const auto& [i, step] : moved) {
    if (i <= k) {
      EXPECT_EQ(step.position, planned.at(i).position) << i;  // landed before the re-plan
    } else if (planned.count(i)) {
      EXPECT_NEAR((step.position - planned.at(i).position - error).norm(), 0.0, 1e-12) << i;
      EXPECT_NEAR(step.yaw, planned.at(i).yaw, 1e-12) << i;
    }
  }
  // From the re-plan on, the stance foot is where it landed.
  const auto& stance = r.timeline()[5300].sample.feet[pattern::foot_index(td.side)];
  EXPECT_NEAR(stance.position.x(), td.pose.x, 1e-12);
  EXPECT_NEAR(stance.position.y(), td.pose.y, 1e-12);
  test::expect_continuous_switches(r, /*feet_too=*/false);  // the stance foot jumps by design
  test::expect_c2_everywhere(r);
  const auto [margin, where] = test::min_zmp_margin(r);
  std::printf(
      "[figures] re-anchor by (3, -2) cm: following steps shifted by the error to "
      "1e-12 m, min ZMP margin %.4f m (at %.3f s, the blend from the planned foot)\n",
      margin, where * 1e-3);
  EXPECT_GT(margin, 0.0);
}

TEST(Replan, AReanchoredPlanTakesOverTheExecutedComOffset) {
  // A touchdown 4 cm forward while the stabilizer has the CoM 3 cm forward (and moving): the
  // re-anchored plan starts its CoM there (extrapolated to its start tick) and says how much
  // it took over, so local_stabilizer_ik can remove it from its own modification.
  PlanRunner reference, r;
  for (PlanRunner* p : {&reference, &r})
    p->at(100, test::walk(0.3));
  reference.run_until(9000);
  const auto planned = reference.footsteps();
  const uint32_t k = 4;
  Touchdown td;
  td.step_index = k;
  td.side = planned.at(k).side;
  td.pose = {planned.at(k).position.x() + 0.04, planned.at(k).position.y(), planned.at(k).yaw};
  td.com_offset = {0.03, -0.01};
  td.com_velocity_offset = {0.05, 0.02};
  td.com_offset_tick = 4990;
  r.touchdown_at(5000, td);
  r.run_until(9000);
  const pattern::WalkingPattern* reanchored = nullptr;
  for (const auto& p : r.plans())
    if (p.start_tick == 5000 + test::kLead) reanchored = &p;
  ASSERT_NE(reanchored, nullptr);
  const double ahead = (5000 + test::kLead - 4990) * pattern::kTickPeriodS;
  const Eigen::Vector2d absorbed = td.com_offset + ahead * td.com_velocity_offset;
  EXPECT_NEAR((reanchored->absorbed_com_offset - absorbed).norm(), 0.0, 1e-12);
  EXPECT_NEAR((reanchored->absorbed_com_velocity_offset - td.com_velocity_offset).norm(), 0.0, 1e-12);
  for (const auto& p : reference.plans())
    EXPECT_EQ(p.absorbed_com_offset, Eigen::Vector2d::Zero());  // nothing to take over
  // At its start tick the followed CoM jumps by exactly that (position and velocity).
  const auto& at = r.timeline()[5000 + test::kLead];
  ASSERT_TRUE(at.switched);
  ASSERT_TRUE(at.previous.has_value());
  EXPECT_NEAR((at.sample.com_position.head<2>() - at.previous->com_position.head<2>() - absorbed).norm(), 0.0, 1e-9);
  EXPECT_NEAR((at.sample.com_velocity.head<2>() - at.previous->com_velocity.head<2>() - td.com_velocity_offset).norm(),
              0.0, 1e-9);
  // One step later the CoM is over the moved feet: the new plan's CoM is the old one moved
  // by about the foot's 4 cm, not 4 cm plus the 3 cm offset.
  const Tick later = 6600;
  const double shift = r.timeline()[later].sample.com_position.x() - reference.timeline()[later].sample.com_position.x();
  std::printf("[figures] absorbed (%.4f, %.4f) m; CoM %.3f s later %.4f m ahead of the reference\n", absorbed.x(),
              absorbed.y(), (later - 5000 - test::kLead) * 1e-3, shift);
  EXPECT_NEAR(shift, 0.04, 0.01);
}

TEST(Replan, ReanchoringATurnedTouchdownTurnsTheFollowingSteps) {
  PlanRunner r;
  r.at(100, test::walk(0.3));
  r.run_until(5000);
  const auto planned = r.footsteps();
  Touchdown td;
  td.step_index = 4;
  td.side = planned.at(4).side;
  td.pose = {planned.at(4).position.x(), planned.at(4).position.y(), planned.at(4).yaw + 0.05};
  r.touchdown_at(5001, td);
  r.run_until(9000);
  const auto moved = r.footsteps();
  for (uint32_t i = 5; i < 8; ++i) {
    const Pose2 rel_planned =
        relative({planned.at(4).position.x(), planned.at(4).position.y(), planned.at(4).yaw},
                 {planned.at(i).position.x(), planned.at(i).position.y(), planned.at(i).yaw});
    const Pose2 rel_moved =
        relative(td.pose, {moved.at(i).position.x(), moved.at(i).position.y(), moved.at(i).yaw});
    EXPECT_NEAR(rel_moved.x, rel_planned.x, 1e-9) << i;
    EXPECT_NEAR(rel_moved.y, rel_planned.y, 1e-9) << i;
    EXPECT_NEAR(rel_moved.yaw, rel_planned.yaw, 1e-9) << i;
  }
  test::expect_continuous_switches(r, false);
}

TEST(Replan, FollowsAnExplicitFootstepList) {
  PlanRunner r;
  Command c;
  c.mode = Command::Mode::kFootsteps;
  const double xs[] = {0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.6};
  for (int k = 0; k < 9; ++k) {
    FootstepRequest f;
    f.side = k % 2 == 0 ? pattern::Foot::kLeft : pattern::Foot::kRight;
    f.target = {{xs[k], f.side == pattern::Foot::kLeft ? 0.1 : -0.1, 0.05 * k}, 0.0};
    c.footsteps.push_back(f);
  }
  r.at(100, c);
  r.run_until(14000);
  const auto steps = r.footsteps();
  ASSERT_EQ(steps.size(), 9u);  // more than the horizon: extended on the way
  int k = 0;
  for (const auto& [i, s] : steps) {
    EXPECT_NEAR(s.position.x(), c.footsteps[k].target.pose.x, 1e-12);
    EXPECT_NEAR(s.position.y(), c.footsteps[k].target.pose.y, 1e-12);
    EXPECT_NEAR(s.yaw, c.footsteps[k].target.pose.yaw, 1e-12);
    EXPECT_EQ(s.side, c.footsteps[k].side);
    ++k;
  }
  EXPECT_GE(test::min_zmp_margin(r).first, 0.015);
  test::expect_continuous_switches(r);
  const auto& last = r.timeline().back().sample;
  EXPECT_NEAR(last.com_position.x(), 1.6, 1e-9);
  EXPECT_LT(last.com_velocity.norm(), 1e-9);
}

TEST(Replan, RefusesFootstepsThatCrossOrReachTooFar) {
  struct Case {
    Pose2 left;
    const char* reason;
  };
  for (const Case& c :
       {Case{{0.1, -0.05, 0.0}, "closer than 0.14 m (the feet would touch or cross)"},
        Case{{0.7, 0.09, 0.0}, "more than max_step_forward_m 0.45"},
        Case{{0.1, 0.09, 0.6}, "more than max_yaw_out_rad 0.4"}}) {
    PlanRunner r;
    Command command;
    command.mode = Command::Mode::kFootsteps;
    FootstepRequest f;
    f.side = pattern::Foot::kLeft;
    f.target = {c.left, 0.0};
    command.footsteps = {f};
    r.at(100, command);
    r.run_until(400);
    ASSERT_EQ(r.outcomes().size(), 1u);
    EXPECT_EQ(r.outcomes()[0].result, PlanOutcome::Result::kRejected);
    EXPECT_NE(r.outcomes()[0].reason.find(c.reason), std::string::npos) << r.outcomes()[0].reason;
    EXPECT_EQ(r.outcomes()[0].reason.rfind("footstep 0 (left): ", 0), 0u);
    EXPECT_EQ(r.plans().size(), 1u);  // still the standing plan
  }
}

TEST(Replan, PlansAreAFunctionOfTheInputs) {
  // Two planners with the same inputs: identical messages. A third, started later (a
  // restart) and fed the same inputs at the same ticks, rebuilds the same plan.
  auto run = [](Tick until) {
    auto r = std::make_unique<PlanRunner>();
    r->at(100, test::walk(0.4, 0.0, 0.1));
    r->at(3100, test::walk(0.2));
    Touchdown td;
    td.step_index = 3;
    td.side = pattern::Foot::kRight;
    td.pose = {0.58, -0.11, 0.12};
    r->touchdown_at(4300, td);
    r->run_until(until);
    return r;
  };
  const auto a = run(7000), b = run(7000);
  ASSERT_EQ(a->plans().size(), b->plans().size());
  for (std::size_t i = 0; i < a->plans().size(); ++i) {
    lola_msgs::msg::WalkingPlan ma, mb;
    pattern::to_message(a->plans()[i], ma);
    pattern::to_message(b->plans()[i], mb);
    EXPECT_TRUE(ma == mb) << "plan " << i;
  }
  // Replay: the planner alone, inputs and extensions in tick order, up to the same tick.
  Planner replayed(PlannerConfig{}, test::lola_stance());
  replayed.start(300);  // another start: the standing plan does not depend on it
  replayed.command(test::walk(0.4, 0.0, 0.1), 100 + test::kLead);
  auto extend_until = [&](Tick t) {
    while (replayed.next_extension() && *replayed.next_extension() <= t)
      replayed.replan(*replayed.next_extension());
  };
  extend_until(3100 + test::kLead);
  replayed.command(test::walk(0.2), 3100 + test::kLead);
  extend_until(4300 + test::kLead);
  Touchdown td;
  td.step_index = 3;
  td.side = pattern::Foot::kRight;
  td.pose = {0.58, -0.11, 0.12};
  replayed.touchdown(td, 4300 + test::kLead);
  extend_until(7000 + test::kLead);
  lola_msgs::msg::WalkingPlan original, rebuilt;
  pattern::to_message(a->planner().pattern(), original);
  pattern::to_message(replayed.pattern(), rebuilt);
  EXPECT_TRUE(original == rebuilt);
}

}  // namespace
}  // namespace lola::planner
