// The predictive stabilizer's modification Delta w, applied on top of w_id (paper section
// IV-D, eq. (22)-(23); DESIGN.md sections 5, 6 and 8): w_mod = w_id + [Delta w_legs; Delta w_com].
// No DDS: the node translates rt/lola/stabilizer (StabilizerOutput) into StabilizerCommand
// (stabilizer_messages.hpp) and offers it; lola_closed_loop can do the same in one process.
//
// Input, one command per mpc_stabilizer solve (~50 Hz), StabilizerCommand:
//   u_x[i], u_y[i]  CoM acceleration modification u = Delta xddot_b in the T frame [m/s^2],
//                   piecewise constant, u[i] on [apply_tick + i h, apply_tick + (i+1) h)
//   Gamma           step offset Delta L [x, y] (T frame) [m], foot rotation Delta c
//                   [about x, about y] (T frame) [rad], foot height Delta z [m], for the
//                   landing of step `step_index` (pattern::Footstep::index) of the plan.
//   T frame         x along frame_yaw (about world z), y left, z up: a vector v_T is
//                   Rz(frame_yaw) v_T in the world W.
//
// Per tick (apply(tick, plan, sample, targets), `targets` = to_task_targets(sample), `tick`
// the device tick of the set point, i.e. the sensors' tick + 1 in the node):
//
// CoM (eq. (9): a double integrator of u). Exact for u piecewise constant per tick: from
// tick k-1 to k, with a = Rz(frame_yaw) u(t_{k-1}) (the command in force at t_{k-1}),
//     Delta x_b += Delta xdot_b dt + a dt^2 / 2,   Delta xdot_b += a dt.
// Before a command's apply_tick the previous command's u keeps running; past the end of a
// command's grid u = 0. Delta x_b is therefore C1 across command updates by construction.
// The executed CoM modification is Delta x_com = r w Delta x_b, r = m_b / M (DESIGN.md
// section 6: only the upper body's mass m_b = M - 2 m_f moves with Delta x_b), w the fade
// weight; targets get its exact time derivatives:
//     com_position     += r w Delta x_b
//     com_velocity     += r (w Delta xdot_b + wdot Delta x_b)
//     com_acceleration += r (w u(t_k) + 2 wdot Delta xdot_b + wddot Delta x_b)
// |Delta x_com| (horizontal norm) is clamped to max_com_offset: Delta x_b is scaled back and
// the outward part of Delta xdot_b removed (counted, com_offset_clamped).
//
// Feet (eq. (22): quintics continuously re-planned when Gamma changes). Each foot's executed
// offset from w_id (position, world [m]; orientation as a rotation vector r, world [rad],
// applied as R = exp(r) R_id, i.e. pre-multiplied) is, by the plan's contact of that foot:
// - in the air: carry(t) + w cmd(t).
//   cmd: the stabilizer's target for this step, [Rz(frame_yaw) Delta L, Delta z] and
//   Rz(frame_yaw) [Delta c, 0]. Each new command restarts cmd as a quintic from its current
//   position, velocity and acceleration (C2) to the target at the step's planned touchdown,
//   ending with zero velocity and acceleration; a command that arrives (is applied) later
//   than touchdown - freeze_before_touchdown_s leaves it as it is (the target is frozen, as
//   the paper freezes Delta L in the last ~0.1 s; counted, step_targets_frozen).
//   carry: what the foot had in stance (below) when it lifted off, blended to 0 by the same
//   kind of quintic over the swing (from the offset's value, velocity and acceleration at
//   liftoff to rest at the planned touchdown).
//   A command for a foot still in stance before that step's liftoff is kept and starts cmd
//   at the liftoff (from 0).
// - in stance: the executed pose it had at touchdown (or when the modification engaged) is
//   held: offset = (executed position at touchdown) - (current plan position), recomputed
//   every tick, and likewise R_off = R_touchdown R_id^T; executed velocities are 0. So when
//   the planner's re-anchored revision moves the landed foot in the plan (to where leg
//   odometry saw it land), the offset shrinks by exactly what the plan moved and the sole
//   target does not jump. Stance offsets are NOT faded: fading would slide a loaded foot on
//   the ground; they go away at the foot's next swing (carry).
//   Settling: from the touchdown on, the held position and heading move to the plan's at no
//   more than stance_settle_speed and stance_settle_yaw_rate. The re-anchored plan has the foot
//   where leg odometry saw it land, the IK world where it was executed; held for the whole
//   stance, that disagreement is never taken back and grows step by step (measured walking
//   with mpc: 1.5 -> 3.7 cm in 8 steps, the heading 0.24 rad off, a fall at 28.7 s; stepping
//   in place 0.64 m of drift in 60 s), and the IK puts the CoM off the real feet by it.
//   Taken back at once (the way w_id jumps with the re-anchor in mode off) or within 0.1-0.6
//   s, the large disagreements of a push recovery moved a loaded foot's target fast and the
//   recoveries failed. At 2 cm/s a walking step's few millimetres settle within the step,
//   a recovery's centimetres over seconds (the body moves over the loaded foot instead).
//   Before the planner's answer arrives (a few ticks) the hold settles towards the plan of
//   the touchdown, i.e. back by Delta L: by at most 1 mm. A landing the planner does not
//   re-anchor (within its reanchor_threshold_m, 2 mm) settles onto the plan. Settling only
//   onto a newer revision kept those small offsets, and they added up (the heuristic drifted
//   0.40 m in 60 s stepping in place instead of 0.02 m).
//   Except the height and the tilt (the held offset's z and the roll/pitch of R_off, i.e.
//   what Delta z and Delta c put there): they go back to the plan by a quintic smootherstep
//   over landed_release_s from the touchdown. Delta z and Delta c let the swing foot meet the
//   ground of an inclined robot flat and on time; held for the stance they would keep the
//   robot inclined by them (measured: with Delta z on and held, stepping in place fell
//   within 3.4 s). Moving them does not slide the foot: the loaded foot stays, the robot is
//   turned back upright about it. 0 holds them for the stance.
//
// Re-anchored plans: a revision whose CoM starts with the executed CoM modification
// (WalkingPattern::absorbed_com_offset a, velocity a_v; the planner's answer to a touchdown)
// takes it over where it is first applied (its start tick, up to kAbsorbWindowTicks later): Delta x_b -= a / (r w), Delta xdot_b -= a_v / (r w),
// so w_id + Delta x_com is continuous and the shift the moved foot now carries in the plan is
// not counted twice (without this the CoM offset outlives the step and every following step
// is moved again). With w < 0.5 (fading) a / r is taken; not engaged, nothing (a is 0 then).
//
// Fade: w = s(f), s the quintic smootherstep (C2 at both ends), f in [0, 1] moving by
// dt / fade_time_s per tick towards 1 while the newest command in force is fresh (its
// apply_tick at most stale_after_s old) and not MODE_OFF, towards 0 otherwise (no command
// yet, stale: counted once per episode in stale_fades, or mode OFF). w multiplies the CoM
// modification and cmd. Once w reaches 0 the command in force is dropped and Delta x_b,
// Delta xdot_b, cmd and pending targets are reset to 0 (continuous: they were weighted by 0).
// A reversal in the middle of a fade makes wdot change sign (a bounded velocity step of
// r |Delta wdot| |Delta x_b|, no position jump).
//
// Decisions:
// - Nothing before the first command: until a command other than MODE_OFF has been applied
//   (after construction or reset()), apply() leaves `targets` untouched, so a graph without
//   the mpc_stabilizer (or with it in mode off) runs bit-identically on w_id; from then on
//   the feet are held as above even while w = 0.
// - A command whose plan_revision is unknown (not among the last kRevisionMemory revisions
//   this object has seen active in apply()), whose step_index is not in the active plan,
//   has landed already, or is not that foot's next step: its u is used, its Gamma ignored
//   (counted, step_targets_ignored).
// - Commands are queued by apply_tick (kMaxPending) and become the one in force at their
//   apply_tick; one whose apply_tick is not after the newest accepted one is refused (a
//   redelivery or out of order), as is a non-finite one or one with a grid step <= 0 or more
//   than kMaxStabilizerSamples samples. A command offered after apply() passed its
//   apply_tick (counted, commands_late: in lockstep such a run depends on timing) runs its
//   grid from apply_tick on (the samples before now are skipped, not re-integrated);
//   of several due at once (a burst of late deliveries) only the newest is used (the others
//   count as superseded), also when the queue is full.
// - Gamma is clamped per component in the T frame to max_step_offset, max_foot_rotation,
//   max_foot_height (counted once per command, commands_clamped).
// - A MODE_OFF command is accepted: it fades the modification out (its u and Gamma are 0).
// - The device tick going back, or a jump of more than kMaxTickGap ticks, resets.
//
// No allocation in offer(), apply() or reset().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/pattern/polynomial.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::local_stabilizer_ik {

/// Most samples per direction of u (StabilizerOutput's sequence bound).
inline constexpr int kMaxStabilizerSamples = 512;

/// StabilizerOutput_Constants::MODE_*.
enum class StabilizerMode : uint8_t { kOff = 0, kHeuristic = 1, kMpc = 2 };

/// The library's mirror of lola_msgs StabilizerOutput (fixed size: no allocation).
struct StabilizerCommand {
  uint64_t tick = 0;           // device tick of the estimate the solve started from
  uint64_t apply_tick = 0;     // device tick (of the set point) at which u[0] applies
  uint32_t plan_revision = 0;  // WalkingPlan.revision the solve used
  uint32_t step_index = 0;     // pattern::Footstep::index of the step whose landing is modified
  StabilizerMode mode = StabilizerMode::kOff;
  double frame_yaw = 0.0;                                   // T frame heading in W [rad]
  Eigen::Vector2d step_offset = Eigen::Vector2d::Zero();    // Delta L [x, y], T frame [m]
  Eigen::Vector2d foot_rotation = Eigen::Vector2d::Zero();  // Delta c [about x, y], T [rad]
  double foot_height = 0.0;                                 // Delta z [m]
  double u_step_s = 0.003;                                  // grid step h [s], > 0
  int u_x_count = 0;                                        // samples of u_x in use
  int u_y_count = 0;                                        // samples of u_y in use
  std::array<double, kMaxStabilizerSamples> u_x{};          // sagittal (T x) [m/s^2]
  std::array<double, kMaxStabilizerSamples> u_y{};          // lateral (T y) [m/s^2]
};

/// Why `command` cannot be used (non-finite number, sample count out of [0,
/// kMaxStabilizerSamples], u_step_s <= 0, unknown mode), or nullptr if it can.
const char* check_command(const StabilizerCommand& command);

/// Section `modification` of config/local_stabilizer_ik.yaml.
struct StabilizerModificationConfig {
  double fade_time_s = 0.1;  // fade in / out of the modification [s]
  double stale_after_s =
      0.06;  // command in force older than this (from its apply_tick): fade out [s]
  double freeze_before_touchdown_s = 0.1;  // later commands leave the swing target as it is [s]
  double landed_release_s = 0.2;  // a landed foot's height and tilt back to the plan [s]; 0: held
  double stance_settle_speed = 0.02;  // a stance foot's held position to the plan's [m/s]; 0: held
  double stance_settle_yaw_rate = 0.1;  // its held heading to the plan's [rad/s]; 0: held
  // r = m_b / M, the share of the mass that moves with Delta x_b [-]; 0: from the robot model
  // (body_mass_ratio(robot): 1 - 2 m_f / M).
  double body_mass_ratio = 0.0;
  double max_step_offset = 0.2;    // |Delta L_x|, |Delta L_y| (T frame) [m]
  double max_foot_rotation = 0.1;  // |Delta c_x|, |Delta c_y| [rad]
  double max_foot_height = 0.03;   // |Delta z| [m]
  double max_com_offset = 0.1;     // |Delta x_com| horizontal [m]
  template <class V>
  void visit(V& v) {
    v.field("fade_time_s", fade_time_s, "[s]", config::Range{0.001, 10.0});
    v.field("stale_after_s", stale_after_s, "[s]", config::Range{0.001, 10.0});
    v.field("freeze_before_touchdown_s", freeze_before_touchdown_s, "[s]", config::Range{0.0, 2.0});
    v.field("landed_release_s", landed_release_s, "[s], 0: held for the stance",
            config::Range{0.0, 2.0});
    v.field("stance_settle_speed", stance_settle_speed, "[m/s], 0: held", config::Range{0.0, 1.0});
    v.field("stance_settle_yaw_rate", stance_settle_yaw_rate, "[rad/s], 0: held",
            config::Range{0.0, 5.0});
    v.field("body_mass_ratio", body_mass_ratio, "m_b / M [-], 0: from the robot model",
            config::Range{0.0, 1.0});
    v.field("max_step_offset", max_step_offset, "[m]", config::Range{0.0, 1.0});
    v.field("max_foot_rotation", max_foot_rotation, "[rad]", config::Range{0.0, 0.5});
    v.field("max_foot_height", max_foot_height, "[m]", config::Range{0.0, 0.2});
    v.field("max_com_offset", max_com_offset, "[m]", config::Range{0.0, 0.5});
  }
};

/// 1 - 2 m_f / M of the model: M its total mass, m_f the mass below each ankle, i.e. of the
/// body the sole frame is fixed to with everything it carries (LOLA: foot and toe segment,
/// 1.6 kg of 60 kg: 0.947), the mean of both sides.
double body_mass_ratio(const model::Robot& robot);

/// What apply() counted since construction (reset() keeps them).
struct StabilizerModificationCounters {
  uint64_t commands_accepted = 0;
  uint64_t commands_rejected = 0;     // refused by offer(): problem() says why
  uint64_t commands_superseded = 0;   // never in force: a newer one's apply_tick came too
  uint64_t commands_late = 0;         // offered after apply() passed their apply_tick
  uint64_t commands_clamped = 0;      // Gamma clamped to the limits
  uint64_t com_offset_clamped = 0;    // ticks with |Delta x_com| at max_com_offset
  uint64_t step_targets_ignored = 0;  // unknown revision or step, landed, not the next one
  uint64_t step_targets_frozen = 0;   // applied within freeze_before_touchdown_s of touchdown
  uint64_t stale_fades = 0;           // fade-outs because the command in force went stale
  uint64_t resets = 0;                // reset() and tick jumps
  uint64_t com_offsets_absorbed = 0;  // plan revisions that took over Delta x_com (below)
};

/// The executed offset of one foot from w_id, world frame.
struct FootOffset {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();       // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();       // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();   // [m/s^2] (0 in stance)
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();       // rotation vector of R_off [rad]
  Eigen::Vector3d rotation_rate = Eigen::Vector3d::Zero();  // d/dt of it [rad/s] (swing)
};

class StabilizerModification {
 public:
  static constexpr int kMaxPending = 8;          // commands waiting for their apply_tick
  static constexpr int kRevisionMemory = 8;      // plan revisions remembered as known
  static constexpr uint64_t kMaxTickGap = 1000;  // a larger jump between apply() calls resets
  static constexpr uint64_t kAbsorbWindowTicks = 20;  // a revision first applied later absorbs nothing

  enum class Offer { kAccepted, kRejected };

  /// `mass_ratio_from_model` (m_b / M) is used when config.body_mass_ratio is 0. Throws
  /// std::invalid_argument if the ratio in use is not in (0, 1] or tick_s <= 0.
  StabilizerModification(const StabilizerModificationConfig& config, double mass_ratio_from_model,
                         double tick_s = pattern::kTickPeriodS);
  /// The same with the ratio from the robot model (body_mass_ratio(robot)).
  StabilizerModification(const StabilizerModificationConfig& config, const model::Robot& robot,
                         double tick_s = pattern::kTickPeriodS);

  /// Queues a command (any thread, under the caller's lock); it takes effect at its
  /// apply_tick. kRejected (problem() says why, counted) leaves the state unchanged.
  Offer offer(const StabilizerCommand& command);
  const char* problem() const { return problem_; }

  /// One tick: adds Delta w to `targets`, the set point of device tick `tick` built by
  /// to_task_targets() from `sample` = plan.evaluate(plan.time_of(tick)). Call once per tick
  /// with increasing ticks.
  void apply(uint64_t tick, const pattern::WalkingPattern& plan,
             const pattern::PatternSample& sample, TaskTargets& targets);

  /// Back to the state after construction (no command, not engaged, w = 0); counters kept.
  /// For a resynchronization or a device restart.
  void reset();

  // What the last apply() executed (all world frame W).
  double fade() const { return weight_; }  // w [-]
  bool engaged() const { return engaged_; }
  const Eigen::Vector2d& body_offset() const { return body_offset_; }              // Delta x_b [m]
  const Eigen::Vector2d& body_velocity_offset() const { return body_velocity_; }   // [m/s]
  const Eigen::Vector2d& body_acceleration() const { return body_acceleration_; }  // u [m/s^2]
  Eigen::Vector2d com_offset() const { return com_offset_; }             // r w Delta x_b [m]
  Eigen::Vector2d com_velocity_offset() const { return com_velocity_; }  // its rate [m/s]
  Eigen::Vector2d com_acceleration_offset() const { return com_acceleration_; }  // [m/s^2]
  const FootOffset& foot_offset(int side) const { return feet_[side].offset; }
  /// The offset of the foot the plan has in the air (0 in double support).
  Eigen::Vector3d swing_foot_offset() const;
  const StabilizerModificationCounters& counters() const { return counters_; }
  double body_mass_ratio() const { return ratio_; }
  const StabilizerModificationConfig& config() const { return config_; }

 private:
  // A quintic per coordinate (3 position + 3 rotation vector), plan-independent time: device
  // ticks from `origin`.
  struct Blend {
    bool active = false;
    uint64_t origin = 0;    // tick at s = 0
    double duration = 0.0;  // [s]
    std::array<pattern::Coefficients, 6> c{};
  };
  struct State6 {
    Eigen::Matrix<double, 6, 1> p = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
    Eigen::Matrix<double, 6, 1> a = Eigen::Matrix<double, 6, 1>::Zero();
  };
  struct Foot {
    bool stance = true;  // the plan's contact at the last apply()
    Eigen::Vector3d hold_position = Eigen::Vector3d::Zero();  // executed sole at touchdown
    Eigen::Quaterniond hold_orientation = Eigen::Quaterniond::Identity();
    uint64_t touchdown_tick = 0;  // when the hold was taken
    double hold_height = 0.0;     // hold_position z - the plan's, at the touchdown [m]
    Eigen::Vector3d hold_tilt = Eigen::Vector3d::Zero();  // roll/pitch of R_off then, z = 0 [rad]
    Eigen::Vector3d stance_position = Eigen::Vector3d::Zero();  // executed at the last apply()
    Eigen::Quaterniond stance_orientation = Eigen::Quaterniond::Identity();
    Blend carry;  // stance offset at liftoff -> 0 (not faded)
    Blend cmd;    // the stabilizer's target (faded)
    uint32_t cmd_step = 0;
    bool pending = false;  // a target for the next swing, commanded in stance
    uint32_t pending_step = 0;
    Eigen::Matrix<double, 6, 1> pending_target = Eigen::Matrix<double, 6, 1>::Zero();
    FootOffset offset;
  };

  void integrate_to(uint64_t tick);
  bool promote(uint64_t tick);  // pending commands due at `tick` -> in force; true if any
  Eigen::Vector2d u_world(uint64_t tick) const;
  void update_fade(uint64_t ticks);  // ticks elapsed since the last apply()
  void clear_modification();
  void engage(const pattern::PatternSample& sample, TaskTargets& targets);
  void take_step_target(uint64_t tick, const pattern::WalkingPattern& plan,
                        const pattern::PatternSample& sample);
  void update_foot(int side, uint64_t tick, const pattern::WalkingPattern& plan,
                   const pattern::PatternSample& sample, FootTarget& target);
  State6 evaluate(const Blend& b, uint64_t tick) const;
  void start_blend(Blend& b, uint64_t tick, const State6& from,
                   const Eigen::Matrix<double, 6, 1>& to, double duration) const;
  bool known_revision(uint32_t revision) const;

  StabilizerModificationConfig config_;
  double ratio_;
  double dt_;
  uint64_t stale_ticks_;
  StabilizerModificationCounters counters_;
  const char* problem_ = "";

  std::array<StabilizerCommand, kMaxPending> pending_{};
  int pending_count_ = 0;
  StabilizerCommand current_{};
  bool has_current_ = false;
  bool new_in_force_ = false;  // current_ came into force during this apply()
  uint64_t newest_apply_tick_ = 0;
  bool have_newest_ = false;

  bool engaged_ = false;
  bool have_tick_ = false;
  uint64_t last_tick_ = 0;
  double fade_state_ = 0.0;  // f
  double weight_ = 0.0, weight_rate_ = 0.0, weight_acceleration_ = 0.0;
  bool stale_counted_ = false;

  Eigen::Vector2d body_offset_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d body_velocity_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d body_acceleration_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_offset_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_acceleration_ = Eigen::Vector2d::Zero();

  std::array<Foot, 2> feet_{};
  std::array<uint32_t, kRevisionMemory> revisions_{};
  int revision_count_ = 0;
  int revision_next_ = 0;
};

}  // namespace lola::local_stabilizer_ik
