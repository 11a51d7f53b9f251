// The planned touchdowns a run reaches, for the foot placement metrics: at the tick a
// footstep of the plan being followed lands, its planned sole centre is compared with where
// the foot actually is (the simulator's truth). Each step index counts once, even if later
// revisions re-plan it. No DDS.
//
// Two measures (README "Numbers"):
// - foot placement: |truth - planned| in the world. The planner re-anchors the following
//   steps at every touchdown as leg odometry saw it, so this also holds the odometry's drift
//   against the truth, which grows with every step (about 1 mm per step walking: the sole
//   slides a little, odometry does not see it);
// - step placement (StepPlacement): the step as taken, truth minus the truth at the previous
//   touchdown, against the step as planned, the same two footsteps in the plan in force at
//   this touchdown. That is what the controllers place, free of the odometry's drift.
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

/// The step placement error of consecutive touchdowns (header comment).
class StepPlacement {
 public:
  /// At the touchdown of `step` of `plan` (the revision in force), the foot's true sole centre
  /// `truth` (world, plane) [m]. Returns |taken step - planned step| [m], or NaN for the first
  /// touchdown (nothing to measure from).
  double at_touchdown(const pattern::WalkingPattern& plan, const pattern::Footstep& step,
                      const Eigen::Vector2d& truth) {
    double error = std::nan("");
    if (have_) {
      // The previous step as this revision has it (re-anchored), else as it was planned.
      Eigen::Vector2d previous_planned = previous_planned_;
      for (const pattern::Footstep& s : plan.footsteps)
        if (s.index == previous_index_) previous_planned = s.position.head<2>();
      error = ((truth - previous_truth_) - (step.position.head<2>() - previous_planned)).norm();
    }
    have_ = true;
    previous_index_ = step.index;
    previous_truth_ = truth;
    previous_planned_ = step.position.head<2>();
    return error;
  }

 private:
  bool have_ = false;
  uint32_t previous_index_ = 0;
  Eigen::Vector2d previous_truth_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d previous_planned_ = Eigen::Vector2d::Zero();
};

}  // namespace lola::scenario
