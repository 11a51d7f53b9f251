// The planned touchdowns a run reaches, for the foot placement metric: at the tick a
// footstep of the plan being followed lands, its planned sole centre is compared with where
// the foot actually is (the simulator's truth). Each step index counts once, even if later
// revisions re-plan it. No DDS.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <set>

#include "lola/pattern/walking_pattern.hpp"

namespace lola::scenario {

class PlannedTouchdowns {
 public:
  /// Calls `f(const pattern::Footstep&)` for each step of `plan` landing at `tick` that was
  /// not reported before.
  template <class F>
  void at_tick(const pattern::WalkingPattern& plan, uint64_t tick, F&& f) {
    for (const pattern::Footstep& step : plan.footsteps) {
      const double t = step.t_touchdown_s / pattern::kTickPeriodS + static_cast<double>(plan.start_tick);
      if (static_cast<uint64_t>(std::llround(t)) != tick) continue;
      if (!reported_.insert(step.index).second) continue;
      f(step);
    }
  }

 private:
  std::set<uint32_t> reported_;
};

}  // namespace lola::scenario
