// Footsteps: the walking frame a velocity command moves, the limits of where a foot may land,
// and the step sequences of the gaits (walk / step in place, stop, an explicit list).
//
// Timing of a step: the foot lifts off at `liftoff`, is in the air for the single support
// time and lands at `touchdown`; the next step lifts off one double support time later. Ticks
// are device ticks (1 ms).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lola/pattern/walking_pattern.hpp"
#include "lola/planner/geometry.hpp"
#include "lola/planner/planner_config.hpp"

namespace lola::planner {

using Tick = int64_t;
using pattern::Foot;

/// A velocity command in the robot's heading frame: [m/s], [m/s], [rad/s].
struct Velocity {
  double vx = 0.0;
  double vy = 0.0;
  double yaw_rate = 0.0;
};

/// The pose reached from `start` moving with constant `v` (heading frame) for `duration_s`:
/// an arc of a circle, exact.
Pose2 integrate_velocity(const Pose2& start, const Velocity& v, double duration_s);

/// The walking frame: where the middle of the feet is meant to be, heading included. A velocity
/// command moves it; footsteps are placed around it. It is piecewise a constant-velocity
/// motion; before its first piece it rests at that piece's pose.
class WalkingFrame {
 public:
  /// At rest at `pose` (from `tick` on, and before).
  void reset(Tick tick, const Pose2& pose);
  /// From `from` on, moves with `v` (what was planned after `from` is replaced).
  void set_velocity(Tick from, const Velocity& v);
  Pose2 pose_at(Tick tick) const;
  Velocity velocity_at(Tick tick) const;
  /// Applies the rigid motion that takes `planned` to `actual` (a re-anchored touchdown).
  void reanchor(const Pose2& planned, const Pose2& actual);

 private:
  struct Piece {
    Tick begin = 0;
    Pose2 pose;
    Velocity velocity;
  };
  std::vector<Piece> pieces_{Piece{}};
};

/// The rigid motion that takes `planned` to `actual`, applied to `pose`.
Pose2 reanchor_pose(const Pose2& pose, const Pose2& planned, const Pose2& actual);

/// One planned step: the `side` foot lifts off, flies, and lands on `target`.
struct PlannedStep {
  uint32_t index = 0;  // in the planner's step sequence (kept across revisions)
  Foot side = Foot::kLeft;
  FootPose target;
  Tick liftoff = 0;
  Tick touchdown = 0;
};

/// Where a foot may land relative to the other (stance) foot, in the stance foot's frame:
/// forward/backward reach, sideways between a minimum distance (the feet never cross, widened
/// for a turned foot so the soles keep a clearance) and a maximum, and the yaw turned away
/// from (out) or towards (in) the stance foot.
class StepLimits {
 public:
  StepLimits(const StepLimitsConfig& config, const SoleSize& sole);
  /// The allowed landing pose nearest to `desired` for the `side` foot (component-wise clamp in
  /// the stance foot's frame; the yaw stays unwrapped).
  FootPose clamp(const FootPose& stance, Foot side, const FootPose& desired) const;
  /// Why the `side` foot may not land on `target`; empty if it may.
  std::string check(const FootPose& stance, Foot side, const FootPose& target) const;
  /// The command within the velocity bounds.
  Velocity clamp(const Velocity& v) const;
  /// Least sideways distance of the sole centres for a foot turned by `relative_yaw` [m].
  double min_lateral_distance(double relative_yaw) const;
  const StepLimitsConfig& config() const { return config_; }

 private:
  StepLimitsConfig config_;
  SoleSize sole_;
};

/// The step clock and where the sequence starts.
struct StepSequenceStart {
  std::array<FootPose, 2> feet;    // both feet before the first new step
  std::optional<Foot> first_side;  // the foot that must swing first, if one must
  Tick first_liftoff = 0;
  uint32_t first_index = 0;
};

struct StepDurations {
  Tick single_support = 640;  // [ticks]
  Tick double_support = 160;  // [ticks]
};

/// What the steps do after the sequence start.
enum class Gait {
  kWalk,   // keep stepping around the moving frame; `max_steps`, then a provisional stop
  kStand,  // step around the frame until `stop_tick`, then until the feet stand around it
};

/// The poses both feet take standing around the frame pose `centre`.
std::array<FootPose, 2> stance_around(const Pose2& centre, double lateral_distance, double z);

/// Steps placed around the walking frame at their touchdown tick, clamped to the limits. The
/// sequence ends with the feet side by side around the frame (at `stop_tick` for kStand, at
/// the last walking touchdown for kWalk); if the limits need more than 6 closing steps for
/// that, it ends where the 6th put them.
std::vector<PlannedStep> frame_steps(const WalkingFrame& frame, Gait gait, Tick stop_tick,
                                     int max_steps, const StepSequenceStart& start,
                                     const StepDurations& durations, const StepLimits& limits);

/// A footstep asked for explicitly (world frame; its timing is the planner's).
struct FootstepRequest {
  Foot side = Foot::kLeft;
  FootPose target;
};

/// The requested steps in order, timed by the step clock; empty and `problem` set if one of
/// them is outside the limits relative to the foot it steps from.
std::vector<PlannedStep> requested_steps(const std::vector<FootstepRequest>& requests,
                                         const StepSequenceStart& start,
                                         const StepDurations& durations, const StepLimits& limits,
                                         std::string& problem);

}  // namespace lola::planner
