// Checks of a walking plan before anyone follows it: a consumer that receives a plan from the
// bus validates it (from_message() does) and keeps the previous one if it is refused.
#pragma once

#include <string>

#include "lola/pattern/walking_pattern.hpp"

namespace lola::pattern {

/// The verdict on a plan: ok(), or the first problem found, in words that name the channel,
/// the segment or the footstep, e.g. "LEFT_FOOT_X segment 3: begins at 1.2 s, 0.1 s after the
/// previous one ends (channels must be contiguous)".
struct PatternCheck {
  std::string problem;  // empty when the plan can be used
  bool ok() const { return problem.empty(); }
};

/// Every number finite; step time > 0, double support ratio in [0, 1), CoM height > 0; every
/// channel has at least one segment, durations > 0, each channel's segments in time order and
/// contiguous (within 1e-9 s); footsteps with a valid side, a touchdown after the liftoff, in
/// time order without two feet in the air at once, indices increasing.
PatternCheck validate(const WalkingPattern& pattern);

}  // namespace lola::pattern
