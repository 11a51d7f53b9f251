// Touchdowns of the executed pattern, for control/modification (DESIGN.md section 5): a foot
// whose planned contact goes from swing to stance has touched down. Where: leg odometry. The
// foot it stepped from stands where it landed (its reported position, or the executed one for
// the first step); its heading on the ground is measured now (the IMU's orientation through
// the measured joint angles: a stance foot that turned on the ground while the other swung,
// as it does when walking, is seen), and the measured joint angles give the new sole's pose
// relative to it (the kinematics from sole to sole: tilt, drive deflections and early or late
// landings are in it; a stance foot sliding on the ground is not). The planner re-anchors the
// following steps at that pose when it differs from the plan, so the plan follows the feet instead
// of the feet drifting from a plan that believes them elsewhere.
//
// A dragged stance foot: a foot that lands early takes the robot's weight before its
// planned touchdown, and the unloaded stance foot is then dragged by its leg (measured
// walking with the stabilizer on: 5 cm in 70 ms), so the posture at the planned touchdown
// has the drag in it. So the posture is also read when the landing foot takes over the load
// (from the second half of its swing: its sole carries at least load_threshold_n and more
// than the stance sole); if the stance sole let go of the ground after that (below
// load_threshold_n) and the two readings differ by more than drag_threshold_m, the one at
// the take-over counts, else the one at the planned touchdown (the more accurate one when
// nothing was dragged: always reading at the take-over doubled the step placement error of
// undisturbed walking, 5.2 -> 12.5 mm; with the 1 cm threshold it is unchanged). No allocation.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::local_stabilizer_ik {

struct TouchdownEvent {
  int side = 0;             // lola::model::Side (kLeft = 0, kRight = 1)
  uint32_t step_index = 0;  // Footstep.index of the step that landed
  uint64_t tick = 0;        // device tick of the first set point in stance
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // sole centre, world [m]
  double yaw = 0.0;                                    // sole heading [rad]
};

class TouchdownDetector {
 public:
  /// Keeps a reference to `robot`. Allocates its kinematics workspace. The thresholds of a
  /// dragged stance foot (module comment): load [N], distance [m].
  explicit TouchdownDetector(const model::Robot& robot,
                             double load_threshold_n = kDefaultLoadThresholdN,
                             double drag_threshold_m = kDefaultDragThresholdM);
  static constexpr double kDefaultLoadThresholdN = 150.0;
  static constexpr double kDefaultDragThresholdM = 0.01;

  /// Takes the current contact state as it is (no touchdown for a foot already down); the
  /// feet stand where `targets` (the pattern at the resync) has them.
  void reset(const TaskTargets& targets);
  /// One tick: `sample` and `plan` the pattern evaluated for `tick`, `executed` what the
  /// controller executes at it, `measured` the measurements (joint angles; the body
  /// orientation when valid, else the headings are chained from sole to sole). True if a
  /// foot touched down at this tick (last() then).
  bool update(const pattern::PatternSample& sample, const pattern::WalkingPattern& plan,
              const TaskTargets& executed, const SensorInput& measured, uint64_t tick);
  const TouchdownEvent& last() const { return last_; }
  uint32_t count() const { return count_; }  // touchdowns since construction

 private:
  const model::Robot& robot_;
  model::Data data_;
  bool in_swing_[2] = {false, false};
  // Where each foot stands on the ground: its last touchdown (or the executed pose at reset):
  // sole centre in the plane [m] and heading [rad].
  Eigen::Vector2d ground_position_[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  double ground_yaw_[2] = {0.0, 0.0};
  uint32_t swing_step_[2] = {0, 0};
  double load_threshold_n_;
  double drag_threshold_m_;
  // The landing pose of a swinging foot read when it took over the load (update()).
  bool landed_[2] = {false, false};
  bool stance_unloaded_[2] = {false, false};  // the other sole below the threshold since
  Eigen::Vector2d landed_position_[2] = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  double landed_yaw_[2] = {0.0, 0.0};
  // The foot's ground pose from the measured posture: the other (stance) sole's ground pose
  // and the sole-to-sole kinematics.
  void odometry(int foot, const SensorInput& measured, Eigen::Vector2d& position, double& yaw);
  TouchdownEvent last_;
  uint32_t count_ = 0;
};

}  // namespace lola::local_stabilizer_ik
