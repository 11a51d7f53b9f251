// Touchdowns of the executed pattern, for control/modification (DESIGN.md section 5): a foot
// whose planned contact goes from swing to stance has touched down, at the pose the
// controller executes for it from then on (w_mod with the local stabilizer's modification:
// where the IK holds the stance foot). The planner re-anchors the following steps at it.
// No allocation.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::local_stabilizer_ik {

struct TouchdownEvent {
  int side = 0;              // lola::model::Side (kLeft = 0, kRight = 1)
  uint32_t step_index = 0;   // Footstep.index of the step that landed
  uint64_t tick = 0;         // device tick of the first set point in stance
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // executed sole centre, world [m]
  double yaw = 0.0;          // executed sole heading [rad]
};

class TouchdownDetector {
 public:
  /// Takes the current contact state as it is (no touchdown for a foot already down).
  void reset(const TaskTargets& executed);
  /// One tick: `sample` and `plan` the pattern evaluated for `tick`, `executed` what the
  /// controller executes at it. True if a foot touched down at this tick (last() then).
  bool update(const pattern::PatternSample& sample, const pattern::WalkingPattern& plan,
              const TaskTargets& executed, uint64_t tick);
  const TouchdownEvent& last() const { return last_; }
  uint32_t count() const { return count_; }  // touchdowns since construction

 private:
  bool in_swing_[2] = {false, false};
  uint32_t swing_step_[2] = {0, 0};
  TouchdownEvent last_;
  uint32_t count_ = 0;
};

}  // namespace lola::local_stabilizer_ik
