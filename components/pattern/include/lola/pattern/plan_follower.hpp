// The plan a consumer follows, switching revisions at the right tick (WalkingPlan: "consumers
// switch at start_tick of a new revision"). The planner publishes a new revision ahead of its
// start tick, continuous with the one before at that tick; a consumer that switched earlier or
// later would see the old plan's future replaced while it is still being executed. Several
// revisions can be on their way at once (a command, then an extension of the plan it made):
// each is followed from its own start tick, so none is skipped.
//
//   lola::pattern::PlanFollower plans;          // start-up: reserves three patterns
//   plan_reader.take_each([&](const WalkingPlan& m) { plans.offer(m); });   // on arrival
//   plans.advance(tick);                        // per tick, then:
//   if (plans.has_plan()) plans.active().evaluate(plans.active().time_of(tick), sample);
//
// No allocation after construction, except for the problem text of a refused plan.
#pragma once

#include <array>
#include <string>

#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::pattern {

class PlanFollower {
 public:
  enum class Offer {
    kAccepted,  // it is the plan to follow from its start tick on (or at once if none yet)
    kStale,     // not newer than the active or pending revision: a redelivery, ignored
    kRefused,   // invalid: problem() says why; the plans held are unchanged
    kOverflow,  // kMaxPending revisions already wait: refused, problem() says so
  };

  /// Revisions waiting for their start tick at most (the planner has one or two in flight).
  static constexpr int kMaxPending = 4;

  PlanFollower();

  /// Takes a plan received from the bus. A newer revision that starts no later than a pending
  /// one replaces it (the planner re-planned before that one started).
  Offer offer(const lola_msgs::msg::WalkingPlan& message);
  /// Switches to the newest pending revision whose start tick `tick` reached; true if it did.
  bool advance(uint64_t tick);

  bool has_plan() const { return has_active_; }
  bool has_pending() const { return pending_count_ > 0; }
  const WalkingPattern& active() const { return active_; }
  /// The pending revision that starts first.
  const WalkingPattern& pending() const { return pending_[0]; }
  /// Why the last refused plan was refused.
  const std::string& problem() const { return problem_; }

 private:
  WalkingPattern active_;
  std::array<WalkingPattern, kMaxPending> pending_;  // [0, pending_count_), by start tick
  WalkingPattern scratch_;
  bool has_active_ = false;
  int pending_count_ = 0;
  std::string problem_;
};

}  // namespace lola::pattern
