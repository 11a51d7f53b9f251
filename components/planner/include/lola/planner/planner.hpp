// The walking pattern planner (paper section III-B: "user commands ... are translated into an
// ideal step sequence which is then used in the trajectory planning"): commands and executed
// touchdowns in, the ideal walking pattern w_id out, as a lola_pattern WalkingPattern.
//
// Algorithm (README.md has the figures):
//  - Footsteps: a velocity command moves a walking frame; steps land around it at their
//    touchdown time, clamped to StepLimits (never crossing, turned feet kept apart). From
//    standing, the first step follows a weight shift in double support; stopping ends with
//    the feet side by side and a final weight shift to their middle. While walking, the plan
//    holds `horizon_steps` steps and a provisional stop; it is extended at every liftoff.
//  - ZMP reference: on the stance foot's sole centre in single support, moving to the next
//    one in double support (C1 cubic), to the middle of the feet at the end.
//  - CoM: the exact LIPM solution for that ZMP (lipm.hpp), joined to the running motion by a
//    DCM-matching ZMP adjustment and brought exactly to rest at the end, then carried as C2
//    quintic Hermite pieces through the exact solution at knots every <= max_piece_s.
//  - Swing feet: quintics in x, y, yaw with zero velocity and acceleration at liftoff and
//    touchdown; height up and down as two quintics (apex step_height_m); soles flat.
//  - Upper body: yaw the mean of the feet's yaws, roll and pitch 0. Toes 0.
//  - Re-planning (a command, an extension, a re-anchored touchdown) at tick t_r: steps in the
//    air and those lifting off within min_change_lead_s are kept; the new plan starts at t_r
//    from the old plan's state there (CoM position, velocity and acceleration, feet, body
//    yaw), and its revision is the next one. Before it is accepted, the planner samples its
//    LIPM ZMP (p = c - c'' z_c / g) against the support polygon: it keeps more planned steps
//    if a change would come too early, and refuses a command that cannot be walked.
//
// Deterministic: the plans are a function of the inputs and the ticks they take effect at,
// so a restarted planner that replays the same inputs rebuilds the same plans. No DDS, no
// file I/O.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "lola/pattern/walking_pattern.hpp"
#include "lola/planner/footsteps.hpp"
#include "lola/planner/geometry.hpp"
#include "lola/planner/planner_config.hpp"

namespace lola::planner {

/// The robot as the planner needs it (from lola_model: the nominal posture standing).
struct RobotStance {
  std::array<FootPose, 2> feet;  // sole centres standing in the nominal posture [Foot]
  double com_height_m = 0.0;     // its CoM height over the soles [m]
  SoleSize sole;
};

/// A user command (lola_msgs UserCommand without the bus).
struct Command {
  enum class Mode { kStand, kStepInPlace, kWalk, kFootsteps };
  Mode mode = Mode::kStand;
  Velocity velocity;                       // kWalk, heading frame
  std::vector<FootstepRequest> footsteps;  // kFootsteps, world frame, in order
  uint32_t sequence = 0;                   // UserCommand.sequence_number
};

/// A touchdown the local stabilizer executed (lola_msgs ExecutedModification touchdown_*).
struct Touchdown {
  uint32_t step_index = 0;  // PlannedStep::index / Footstep.index
  Foot side = Foot::kLeft;
  Pose2 pose;  // actual sole centre and heading
  // The stabilizer's executed CoM modification at com_offset_tick (ExecutedModification
  // touchdown_com_offset, touchdown_com_velocity_offset at touchdown_tick: the touchdown's own,
  // whichever later sample the node reads; world frame). The re-anchored plan starts its CoM
  // with it (extrapolated to the plan's start tick) and says so in absorbed_com_offset: the
  // feet moved with it, so it becomes part of w_id instead of being counted again on top.
  Eigen::Vector2d com_offset = Eigen::Vector2d::Zero();           // [m]
  Eigen::Vector2d com_velocity_offset = Eigen::Vector2d::Zero();  // [m/s]
  Tick com_offset_tick = 0;
};

/// What a call did.
struct PlanOutcome {
  enum class Result {
    kNewPlan,    // pattern() is a new revision
    kUnchanged,  // nothing to change (e.g. a touchdown where it was planned)
    kRejected,   // the input cannot be followed; the plan is unchanged; `reason` says why
  };
  Result result = Result::kUnchanged;
  std::string reason;
  int extra_kept_steps = 0;       // steps kept beyond the minimum to stay feasible
  double min_zmp_margin_m = 0.0;  // of the new plan's checked span [m]
  bool below_zmp_margin = false;  // an extension or re-anchor that could not keep the margin
};

class Planner {
 public:
  /// Throws std::invalid_argument for an inconsistent config (e.g. a step time that leaves no
  /// single support).
  Planner(const PlannerConfig& config, const RobotStance& robot);

  /// Standing still at the nominal stance from `tick` on (revision 1).
  void start(Tick tick);

  /// Answers `command` with a plan that takes effect at `tick` (clamped to the current plan's
  /// start: a plan never changes what is already being executed).
  PlanOutcome command(const Command& command, Tick tick);
  /// Re-anchors the steps after a touchdown that landed away from the plan: the foot stands
  /// where it is from `tick` on, every following step moves with it.
  PlanOutcome touchdown(const Touchdown& touchdown, Tick tick);
  /// The tick at which a walking plan must be extended (the next liftoff), if any.
  std::optional<Tick> next_extension() const { return next_extension_; }
  /// Re-plans at `tick` with the current intent: the extension at next_extension(), or a
  /// fresh revision of the same plan from a later tick (a restarted planner resynchronizing).
  PlanOutcome replan(Tick tick);

  const pattern::WalkingPattern& pattern() const { return pattern_; }
  /// Revisions continue above `revision` (after a restart: above what the consumers follow).
  void continue_revisions_after(uint32_t revision);
  /// sqrt(g / z_c) of the LIPM [1/s].
  double omega() const { return omega_; }
  const PlannerConfig& config() const { return config_; }
  const RobotStance& robot() const { return robot_; }

 private:
  enum class IntentKind { kStand, kWalk, kFootsteps };
  struct Intent {
    IntentKind kind = IntentKind::kStand;
    Tick stop_tick = 0;                      // kStand: the walking frame stops there
    Velocity velocity;                       // kWalk: the frame's velocity
    std::vector<FootstepRequest> footsteps;  // kFootsteps: those not yet kept for good
    int64_t list_first_index = -1;           // kFootsteps: step index of footsteps[0]
    bool reset_frame = false;                // after a list: the frame starts where the feet are
  };
  /// A ZMP reference phase: from `from` to `to` (a cubic with zero slope at both ends) over
  /// [begin, end); a hold when from == to.
  struct ZmpPhase {
    Tick begin = 0, end = 0;
    Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
  };
  /// A ZMP term added on [begin, end): the DCM adjustments and the re-plan blends.
  struct ZmpOffset {
    Tick begin = 0, end = 0;
    pattern::Coefficients x{}, y{};  // in s = (t - begin) [s]
  };
  struct Reanchor {
    uint32_t step_index = 0;
    Pose2 planned, actual;
    Eigen::Vector2d com_offset = Eigen::Vector2d::Zero(), com_velocity_offset = Eigen::Vector2d::Zero();
    Tick com_offset_tick = 0;
  };
  struct Draft;

  PlanOutcome adopt(Tick tick, const Intent& intent, const WalkingFrame& frame, bool is_command,
                    const std::optional<Reanchor>& reanchor);
  std::optional<Draft> build(Tick tick, const Intent& intent, const WalkingFrame& frame,
                             int extra_kept, const std::optional<Reanchor>& reanchor,
                             std::string& problem) const;
  void remember(const std::vector<PlannedStep>& steps);

  PlannerConfig config_;
  RobotStance robot_;
  StepLimits limits_;
  StepDurations durations_;
  Tick weight_shift_ = 0, final_shift_ = 0, final_hold_ = 0, blend_ = 0, dcm_adjust_ = 0;
  Tick max_piece_ = 0, min_change_lead_ = 0, min_retarget_ = 0, check_period_ = 0;
  double com_height_ = 0.0;
  double omega_ = 0.0;

  pattern::WalkingPattern pattern_;
  Tick start_ = 0;                         // start tick of pattern_
  std::vector<PlannedStep> steps_;         // of pattern_: in the air at start_, or later
  std::array<FootPose, 2> feet_at_start_;  // each foot's ground pose at start_ (a foot in the
                                           // air: where it lifted off)
  std::array<int64_t, 2> feet_at_start_step_{-1, -1};  // the step that put it there (-1: none)
  std::vector<ZmpPhase> phases_;                       // ZMP reference of pattern_, from its start
  std::vector<ZmpOffset> offsets_;                     // ZMP terms of pattern_
  Intent intent_;
  WalkingFrame frame_;
  uint32_t revision_ = 0;
  uint32_t sequence_ = 0;
  std::optional<Tick> next_extension_;
  std::deque<PlannedStep> recent_;  // the last steps planned, for touchdown look-ups
};

}  // namespace lola::planner
