#include "lola/pattern/plan_follower.hpp"

#include <gtest/gtest.h>

#include "test_patterns.hpp"

namespace lola::pattern {
namespace {

lola_msgs::msg::WalkingPlan plan(uint32_t revision, uint64_t start_tick, unsigned seed) {
  WalkingPattern p = test::random_pattern(seed);
  p.revision = revision;
  p.start_tick = start_tick;
  lola_msgs::msg::WalkingPlan m;
  to_message(p, m);
  return m;
}

TEST(PlanFollower, FirstPlanIsFollowedAtOnce) {
  PlanFollower f;
  EXPECT_FALSE(f.has_plan());
  EXPECT_EQ(f.offer(plan(1, 1000, 1)), PlanFollower::Offer::kAccepted);
  EXPECT_TRUE(f.has_plan());
  EXPECT_FALSE(f.has_pending());
  EXPECT_EQ(f.active().revision, 1u);
}

TEST(PlanFollower, SwitchesAtTheStartTickOfTheNewRevision) {
  PlanFollower f;
  f.offer(plan(1, 1000, 1));
  EXPECT_EQ(f.offer(plan(2, 2000, 2)), PlanFollower::Offer::kAccepted);
  EXPECT_FALSE(f.advance(1999));
  EXPECT_EQ(f.active().revision, 1u);
  EXPECT_TRUE(f.advance(2000));
  EXPECT_EQ(f.active().revision, 2u);
  EXPECT_FALSE(f.has_pending());
  EXPECT_FALSE(f.advance(2001));
}

TEST(PlanFollower, EveryPendingRevisionIsFollowedFromItsOwnStart) {
  PlanFollower f;
  f.offer(plan(1, 1000, 1));
  f.offer(plan(2, 2000, 2));
  f.offer(plan(3, 2500, 3));  // made from revision 2: it must run from 2000 to 2500
  EXPECT_FALSE(f.advance(1999));
  EXPECT_TRUE(f.advance(2100));
  EXPECT_EQ(f.active().revision, 2u);
  EXPECT_TRUE(f.advance(2500));
  EXPECT_EQ(f.active().revision, 3u);
  EXPECT_FALSE(f.has_pending());
}

TEST(PlanFollower, ALateTickSkipsToTheNewestDueRevision) {
  PlanFollower f;
  f.offer(plan(1, 1000, 1));
  f.offer(plan(2, 2000, 2));
  f.offer(plan(3, 2500, 3));
  EXPECT_TRUE(f.advance(3000));
  EXPECT_EQ(f.active().revision, 3u);
}

TEST(PlanFollower, ANewerRevisionStartingNoLaterReplacesAPendingOne) {
  PlanFollower f;
  f.offer(plan(1, 1000, 1));
  f.offer(plan(2, 2000, 2));
  f.offer(plan(3, 2000, 3));  // re-planned at the same tick before 2 started
  EXPECT_TRUE(f.advance(2000));
  EXPECT_EQ(f.active().revision, 3u);
  EXPECT_FALSE(f.has_pending());
  for (uint32_t r = 4; r < 4 + PlanFollower::kMaxPending; ++r)
    EXPECT_EQ(f.offer(plan(r, 3000 + r, 1)), PlanFollower::Offer::kAccepted);
  EXPECT_EQ(f.offer(plan(9, 4000, 1)), PlanFollower::Offer::kOverflow);
}

TEST(PlanFollower, RedeliveriesAreStaleAndBadPlansRefused) {
  PlanFollower f;
  f.offer(plan(2, 1000, 1));
  EXPECT_EQ(f.offer(plan(2, 1000, 1)), PlanFollower::Offer::kStale);
  EXPECT_EQ(f.offer(plan(1, 900, 1)), PlanFollower::Offer::kStale);
  lola_msgs::msg::WalkingPlan bad = plan(3, 3000, 4);
  bad.segments()[0].duration_s(-1.0);
  EXPECT_EQ(f.offer(bad), PlanFollower::Offer::kRefused);
  EXPECT_EQ(f.problem(), "plan revision 3 refused: COM_X segment 0: duration -1 s is not positive");
  EXPECT_FALSE(f.has_pending());
  EXPECT_EQ(f.active().revision, 2u);
  EXPECT_TRUE(validate(f.active()).ok());
}

}  // namespace
}  // namespace lola::pattern
