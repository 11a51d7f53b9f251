// StabilizerModification::offer() and apply() allocate nothing: a stepping plan with the
// 50 Hz command stream (CoM and step targets, retargets, a touchdown, the hold, a re-anchored
// revision, the next liftoff, fade-out and reset), counted by lola_test_allocation_counter.
#include <gtest/gtest.h>

#include "lola/local_stabilizer_ik/pattern_targets.hpp"
#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"
#include "lola/test/allocation_counter.hpp"
#include "stabilizer_test_plan.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using testing::tick_at;

TEST(NoAllocation, StabilizerModificationOfferAndApply) {
  StabilizerModification mod({}, 0.95);
  const pattern::WalkingPattern first = testing::stepping_plan(1);
  const pattern::WalkingPattern reanchored = testing::stepping_plan(2, Eigen::Vector2d(0.03, 0.01));
  pattern::PatternSample sample;
  TaskTargets targets;
  StabilizerCommand command =
      testing::command(0, Eigen::Vector2d(0.2, -0.1), 10, Eigen::Vector2d(0.03, 0.01));
  double sink = 0.0;

  lola::test::AllocationCounter counter;
  for (uint64_t k = tick_at(0.0); k <= tick_at(2.6); ++k) {
    if (k >= tick_at(0.3) && k <= tick_at(1.5) && (k - tick_at(0.3)) % 20 == 0) {
      command.apply_tick = k + 4;
      command.step_index = k < tick_at(0.8) ? 10 : 11;
      command.step_offset.x() = 0.03 + 1e-5 * static_cast<double>(k % 100);
      command.frame_yaw = 0.2;
      mod.offer(command);
    }
    const pattern::WalkingPattern& plan = k < tick_at(1.05) ? first : reanchored;
    plan.evaluate(plan.time_of(k), sample);
    to_task_targets(sample, targets);
    mod.apply(k, plan, sample, targets);
    sink += targets.feet[1].position.x() + targets.com_position.x();
  }
  mod.reset();
  const long allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(mod.counters().commands_accepted, 50u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
