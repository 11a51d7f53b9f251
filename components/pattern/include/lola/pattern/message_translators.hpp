// lola_msgs WalkingPlan <-> WalkingPattern. No DDS entities, only the generated types.
#pragma once

#include "lola/pattern/validation.hpp"
#include "lola/pattern/walking_pattern.hpp"
#include "lola_msgs/msg/WalkingPlan.h"

namespace lola::pattern {

/// Writes `pattern` into `message` (segments channel by channel, each in time order).
void to_message(const WalkingPattern& pattern, lola_msgs::msg::WalkingPlan& message);

/// Reads `message` into `pattern` and validates it (channel ids, then validate()). On a
/// refusal `pattern` holds the refused content: read into a scratch pattern and swap it in on
/// success (PlanFollower does). No allocation once `pattern` reserved the message capacity,
/// unless the plan is refused (the problem text).
PatternCheck from_message(const lola_msgs::msg::WalkingPlan& message, WalkingPattern& pattern);

}  // namespace lola::pattern
