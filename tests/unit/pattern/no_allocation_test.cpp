// Evaluating a pattern, and reading a plan message into a pattern that reserved the message
// bounds, allocate nothing, counted by lola_test_allocation_counter (malloc & co. replaced).
#include <gtest/gtest.h>

#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/test/allocation_counter.hpp"
#include "test_patterns.hpp"

using lola::test::AllocationCounter;

namespace lola::pattern {
namespace {

TEST(NoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(NoAllocation, EvaluateAndReadingAMessage) {
  const WalkingPattern source = test::random_pattern(31, 40);  // 640 segments
  lola_msgs::msg::WalkingPlan message;
  to_message(source, message);
  WalkingPattern pattern;
  pattern.reserve_message_capacity();
  PlanFollower follower;
  PatternSample sample;
  double sink = 0.0;

  AllocationCounter counter;
  const PatternCheck check = from_message(message, pattern);
  for (int tick = 0; tick < 2000; ++tick) {
    const double t = -0.5 + 1e-3 * tick;
    pattern.evaluate(t, sample);
    sink +=
        sample.com_position.x() + sample.feet[1].yaw + pattern.evaluate(Channel::kComY, t).velocity;
  }
  follower.offer(message);
  follower.advance(source.start_tick);
  const long allocations = counter.count();
  EXPECT_TRUE(check.ok());
  EXPECT_EQ(allocations, 0);
  EXPECT_NE(sink, 0.0);
}

}  // namespace
}  // namespace lola::pattern
