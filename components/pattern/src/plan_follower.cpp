#include "lola/pattern/plan_follower.hpp"

#include <sstream>
#include <utility>

namespace lola::pattern {

PlanFollower::PlanFollower() {
  active_.reserve_message_capacity();
  for (WalkingPattern& p : pending_)
    p.reserve_message_capacity();
  scratch_.reserve_message_capacity();
}

PlanFollower::Offer PlanFollower::offer(const lola_msgs::msg::WalkingPlan& message) {
  // Revisions only grow; TRANSIENT_LOCAL hands a late or restarted consumer the current plan
  // again, which it may already hold.
  const uint32_t newest =
      pending_count_ > 0 ? pending_[pending_count_ - 1].revision : active_.revision;
  if (has_active_ && message.revision() <= newest) return Offer::kStale;
  const PatternCheck check = from_message(message, scratch_);
  if (!check.ok()) {
    std::ostringstream problem;
    problem << "plan revision " << message.revision() << " refused: " << check.problem;
    problem_ = problem.str();
    return Offer::kRefused;
  }
  if (!has_active_) {
    // Nothing to be continuous with: follow it at once (before its start tick it holds its
    // first values).
    std::swap(active_, scratch_);
    has_active_ = true;
    return Offer::kAccepted;
  }
  // Pending revisions that would start at or after this one never run: it replaces them.
  while (pending_count_ > 0 && pending_[pending_count_ - 1].start_tick >= scratch_.start_tick)
    --pending_count_;
  if (pending_count_ == kMaxPending) {
    std::ostringstream problem;
    problem << "plan revision " << message.revision() << " refused: " << kMaxPending
            << " revisions already wait for their start tick";
    problem_ = problem.str();
    return Offer::kOverflow;
  }
  std::swap(pending_[pending_count_++], scratch_);
  return Offer::kAccepted;
}

bool PlanFollower::advance(uint64_t tick) {
  int due = 0;  // pending revisions whose start tick has come
  while (due < pending_count_ && pending_[due].start_tick <= tick)
    ++due;
  if (due == 0) return false;
  std::swap(active_, pending_[due - 1]);
  for (int i = due; i < pending_count_; ++i)
    std::swap(pending_[i - due], pending_[i]);
  pending_count_ -= due;
  return true;
}

}  // namespace lola::pattern
