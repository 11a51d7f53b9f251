// The predictive stabilizer of the paper (section IV-D) for both directions: what the
// mpc_stabilizer process runs every 20 ms, without DDS.
//
// One solve (solve()):
//  1. The result applies from apply_tick = tick + apply_delay_ticks (DESIGN.md section 4):
//     the measured/estimated state of `tick` is propagated there by the model (1 ms Euler)
//     with the modification being executed (the previous u).
//  2. T frame at apply_tick: origin under the planned CoM, x along the stance foot's heading.
//  3. The step to modify: the one in the air, or in double support the next to lift off
//     (pattern sample.footstep). A new step (another Footstep.index than the last solve's)
//     starts with Delta L^0 from the heuristic (21); otherwise the warm start is the last
//     solution. Within freeze_before_touchdown_s of its touchdown Delta L is frozen.
//  4. Per direction (sagittal, lateral): the horizon (horizon_builder.hpp) from the plan, the
//     executed foot offsets and CoM modification; warm start u^0(tau) = u_prev(tau + elapsed)
//     (eq. (20), tail 0); then by mode:
//       off:        nothing (Gamma = 0, u = 0);
//       heuristic:  Delta L = (21) from the prediction with u = 0, no u (the capture-point
//                   style baseline);
//       mpc:        Algorithm 1 (MpcSolver::solve) over u and Delta L; with engage on_lean
//                   only once a measured lean engaged the direction (EngageConfig), before
//                   that nothing (Gamma = 0, u = 0).
//  5. Gamma: Delta L, and from the predicted state at the touchdown the swing foot rotation
//     Delta c (against the predicted inclination) and height Delta z (the contact point meets
//     the ground for the predicted inclination), each with a gain and a limit.
// Step bounds P: sagittal +-max_step_sagittal (max_step_offset if < 0); lateral outward
// max_step_offset, inward max_step_inward (the feet never cross).
// Frames: Delta L, u and Delta c are in the T frame (frame_yaw); the executed modification and
// the foot offsets the input carries are in the world.
// No allocation in solve() after construction. With parallel_directions the lateral
// direction runs on a thread of its own (created with the stabilizer), the sagittal one on the
// caller's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/mpc_stabilizer/horizon_builder.hpp"
#include "lola/mpc_stabilizer/mpc_solver.hpp"
#include "lola/mpc_stabilizer/nominal_gait.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::mpc_stabilizer {

enum class StabilizerMode : uint8_t { kOff = 0, kHeuristic = 1, kMpc = 2 };  // as the IDL's MODE_*
/// "off", "heuristic", "mpc"; parse returns false for anything else.
const char* mode_name(StabilizerMode m);
bool parse_mode(const std::string& text, StabilizerMode& out);

/// When the CoM modification u may act (PredictiveStabilizerConfig::u_gate). Walking, the
/// model's prediction of the unmodified plan is poor (its validation error is 4.7x the
/// excursion there, 0.25x stepping in place: components/mpc_stabilizer/README.md), and the
/// solves hold u at its bound for a fall the robot is not having, until it falls; gated, u's
/// bound grows from 0 with the measured lean |phi + rate_time_s phidot| of the direction
/// (smoothstep from lean_begin_rad to lean_full_rad): a push opens it, undisturbed walking
/// does not. Delta L is never gated.
struct UGateConfig {
  // never | walking (while the plan's stride exceeds walking_stride_m; a walk's last step, with
  // no later step of its foot, counts as not walking: u acts as stepping in place) | always
  std::string mode = "walking";
  double lean_begin_rad = 0.035;  // u's bound starts to open here [rad] (2 deg)
  double lean_full_rad = 0.070;   // and is fully open here [rad] (4 deg)
  double rate_time_s = 0.1;       // lean = |phi + rate_time_s phidot| [s]
  double walking_stride_m = 0.05;  // the plan walks if the modified step and its foot's next one are farther apart [m]
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {"never", "walking", "always"}, "when the lean gates u");
    v.field("lean_begin_rad", lean_begin_rad, "u starts to open [rad]", config::Range{0.0, 1.0});
    v.field("lean_full_rad", lean_full_rad, "u fully open [rad]", config::Range{0.0, 1.0});
    v.field("rate_time_s", rate_time_s, "lean = |phi + this * phidot| [s]", config::Range{0.0, 2.0});
    v.field("walking_stride_m", walking_stride_m, "the plan walks above this stride [m]",
            config::Range{0.0, 2.0});
  }
};

/// When the mpc acts at all (PredictiveStabilizerConfig::engage), per direction. Always on,
/// the solves answer the planned gait itself as a disturbance: before the first liftoff u
/// resists the planned weight shift, the first steps are moved, and the gait the push meets
/// has drifted 4-5 cm from the plan (components/mpc_stabilizer/README.md, "Engaged by a
/// push"). on_lean: a direction's output (u, Delta L, Delta c, Delta z) is 0 until its
/// measured lean |phi + rate_time_s phidot| exceeds its lean_rad (with `together`, either
/// direction's), and stays on until hold_s after the lean was last above it. Disengaged,
/// nothing is optimized and a moved foot lands where it is going; a step in the air when it
/// engages starts from (21)'s Delta L^0, as a new step does. While the plan walks
/// (SolveContext::walking) the walking_*_lean_rad bounds apply: the walking gait leans by
/// itself, and with the in-place bound the whole walk ran engaged.
struct EngageConfig {
  std::string mode = "always";  // always | on_lean
  // Engages above this lean [rad]. Per direction: stepping in place the lateral lean is ~1 deg
  // in every single support, the sagittal one 0.2 deg.
  double sagittal_lean_rad = 0.035;
  double lateral_lean_rad = 0.035;
  // The bounds while the plan walks (SolveContext::walking) [rad]; < 0: the ones above.
  // Walking at 0.3 m/s the sagittal lean is ~0.7 deg on average and up to 1.8 deg.
  double walking_sagittal_lean_rad = -1.0;
  double walking_lateral_lean_rad = -1.0;
  double rate_time_s = 0.1;  // lean = |phi + rate_time_s phidot| [s]
  double hold_s = 1.6;    // stays engaged this long after the lean was last above its lean_rad [s]
  bool together = false;  // a lean above its bound in one direction engages both
  // A step that engages closer than this to its planned touchdown keeps where it is going [s]
  // (0: off). Moved in its last ~0.1 s, the foot lands early, part way, and drags the robot.
  double late_step_s = 0.0;
  // Disengaged, the CoM modification the local stabilizer still executes (the offset and rate
  // the last engagement left) returns to the plan: u = -w^2 dx_b - 2 w dxdot_b within u's
  // bound, a critically damped double integrator [rad/s]. 0: u = 0, so the offset keeps its
  // rate: a push's recovery that disengaged at 7 mm/s drifted the CoM 4.7 cm off the plan in
  // 3.5 s and the robot fell 7 s after the push.
  double return_omega = 0.0;
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {"always", "on_lean"}, "when the mpc acts");
    v.field("sagittal_lean_rad", sagittal_lean_rad, "engages above this sagittal lean [rad]",
            config::Range{0.0, 1.0});
    v.field("lateral_lean_rad", lateral_lean_rad, "engages above this lateral lean [rad]",
            config::Range{0.0, 1.0});
    v.field("walking_sagittal_lean_rad", walking_sagittal_lean_rad,
            "sagittal bound while walking [rad], < 0: sagittal_lean_rad", config::Range{-1.0, 1.0});
    v.field("walking_lateral_lean_rad", walking_lateral_lean_rad,
            "lateral bound while walking [rad], < 0: lateral_lean_rad", config::Range{-1.0, 1.0});
    v.field("rate_time_s", rate_time_s, "lean = |phi + this * phidot| [s]",
            config::Range{0.0, 2.0});
    v.field("hold_s", hold_s, "engaged after the lean was last above its lean_rad [s]",
            config::Range{0.0, 60.0});
    v.field("together", together, "a lean in one direction engages both");
    v.field("late_step_s", late_step_s,
            "a step engaged this close to its touchdown is left as it is [s]",
            config::Range{0.0, 2.0});
    v.field("return_omega", return_omega,
            "disengaged, the CoM modification returns to the plan at this rate [rad/s], 0: not",
            config::Range{0.0, 50.0});
  }
};

/// config/mpc_stabilizer.yaml (the algorithm's part).
struct PredictiveStabilizerConfig {
  std::string mode = "mpc";            // off | heuristic | mpc
  std::string directions = "both";     // both | sagittal | lateral: the others are not modified
  double horizon_s = 0.8;              // T_opt [s] (one step time; Fig. 7: 0.72, 0.96)
  double euler_step_s = 0.003;         // h [s]
  int apply_delay_ticks = 4;           // L: the result applies at tick + L [ticks]
  double heuristic_gain = 0.6;         // k_1 of (21) in mode heuristic [-]
  double initial_step_gain = 0.6;      // k_1 of (21) for mpc's Delta L^0 [-]
  double freeze_before_touchdown_s = 0.1;  // Delta L frozen this close to the touchdown [s]
  double max_step_offset = 0.15;           // |Delta L| lateral outward (sagittal: below) [m]
  double max_step_sagittal = -1.0;         // |Delta L| sagittal [m]; < 0: max_step_offset
  double max_step_inward = 0.03;       // lateral Delta L towards the stance foot [m]
  double foot_rotation_gain = 1.0;     // Delta c = -gain * predicted inclination [-]
  double max_foot_rotation = 0.08;     // [rad]
  double foot_height_gain = 1.0;       // [-]
  double max_foot_height = 0.02;       // |Delta z| [m]
  bool predict_disturbance = false;    // keep the observer's disturbance torque over the horizon
  // Directions whose model holds the unmodified plan upright (add_equilibrium_torque):
  // none | sagittal | lateral | both.
  std::string equilibrium_torque = "none";
  // The other foot's next step lands moved by Delta L as well (the planner re-anchors it at
  // the moved foot), when it is in the horizon; false: it lands as planned.
  bool follow_step = false;
  // The lateral direction solved on a second thread while the caller solves the sagittal one
  // (the directions are independent: the same result either way, in about half the time on
  // two free cores).
  bool parallel_directions = true;
  // The lateral CoM modification's bound [m/s^2]; < 0: solver.u_max as sagittally.
  double lateral_u_max = -1.0;
  UGateConfig u_gate;  // when u may act (walking: opened by a push)
  EngageConfig engage;  // when the mpc acts at all (on_lean: from a push on)
  // The cost's reference: the model's prediction of the undisturbed gait (nominal_gait.hpp).
  NominalGaitConfig nominal_gait;
  ModelParameters sagittal;
  ModelParameters lateral;
  CostWeights weights;
  SolverConfig solver;
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {"off", "heuristic", "mpc"}, "predictive stabilization mode");
    v.choice("directions", directions, {"both", "sagittal", "lateral"}, "directions stabilized");
    v.field("horizon_s", horizon_s, "T_opt [s]", config::Range{0.05, 2.0});
    v.field("euler_step_s", euler_step_s, "h [s]", config::Range{1e-4, 0.05});
    v.field("apply_delay_ticks", apply_delay_ticks, "L [ticks]", config::Range{0, 100});
    v.field("heuristic_gain", heuristic_gain, "k_1 of (21), mode heuristic",
            config::Range{0.0, 2.0});
    v.field("initial_step_gain", initial_step_gain, "k_1 of (21) for mpc's Delta L^0",
            config::Range{0.0, 2.0});
    v.field("freeze_before_touchdown_s", freeze_before_touchdown_s, "[s]", config::Range{0.0, 1.0});
    v.field("max_step_offset", max_step_offset, "[m]", config::Range{0.0, 0.5});
    v.field("max_step_inward", max_step_inward, "[m]", config::Range{0.0, 0.3});
    v.field("max_step_sagittal", max_step_sagittal, "[m] (< 0: max_step_offset)",
            config::Range{-1.0, 0.5});
    v.field("foot_rotation_gain", foot_rotation_gain, "", config::Range{0.0, 5.0});
    v.field("max_foot_rotation", max_foot_rotation, "[rad]", config::Range{0.0, 0.5});
    v.field("foot_height_gain", foot_height_gain, "", config::Range{0.0, 5.0});
    v.field("max_foot_height", max_foot_height, "[m]", config::Range{0.0, 0.1});
    v.field("predict_disturbance", predict_disturbance, "use the estimated disturbance torque");
    v.choice("equilibrium_torque", equilibrium_torque, {"none", "sagittal", "lateral", "both"},
             "directions whose model holds the unmodified plan upright");
    v.field("follow_step", follow_step, "the step after the modified one moves with it");
    v.field("parallel_directions", parallel_directions, "the lateral direction on a second thread");
    v.field("lateral_u_max", lateral_u_max, "lateral bound of u [m/s^2] (< 0: solver.u_max)",
            config::Range{-1.0, 100.0});
    v.section("u_gate", u_gate, "when the measured lean gates u");
    v.section("engage", engage, "when the mpc acts at all");
    v.section("nominal_gait", nominal_gait, "the cost's reference: the undisturbed gait");
    v.section("sagittal", sagittal, "prediction model, x direction");
    v.section("lateral", lateral, "prediction model, y direction");
    v.section("weights", weights, "cost (2)");
    v.section("solver", solver, "conjugate gradient");
  }
};

/// The state one solve starts from, at `tick`.
struct StabilizerInput {
  uint64_t tick = 0;
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();       // world [about x, about y] [rad]
  Eigen::Vector2d inclination_rate = Eigen::Vector2d::Zero();  // [rad/s]
  std::array<double, 2> z{0.0, 0.0};        // per direction [m]; NaN: the static compression
  std::array<double, 2> zd{0.0, 0.0};       // [m/s]
  // The observer's disturbance torque d as a world torque [about x, about y] [N m]: its
  // per-direction figures rotated like the lean (model::inclination_of_lean with the
  // estimate's frame yaw), so a horizon heading elsewhere takes its own components.
  Eigen::Vector2d disturbance = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_offset = Eigen::Vector2d::Zero();    // executed Delta x_com, world [m]
  Eigen::Vector2d com_velocity_offset = Eigen::Vector2d::Zero();  // [m/s]
  std::array<Eigen::Vector3d, 2> foot_offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

/// One solve's output (the StabilizerOutput message without the header).
struct StabilizerResult {
  bool valid = false;
  uint64_t tick = 0, apply_tick = 0;
  uint32_t plan_revision = 0;
  uint32_t step_index = 0;
  bool has_step = false;
  StabilizerMode mode = StabilizerMode::kOff;
  double frame_yaw = 0.0;
  Eigen::Vector2d step_offset = Eigen::Vector2d::Zero();    // Delta L, T frame [m]
  Eigen::Vector2d foot_rotation = Eigen::Vector2d::Zero();  // Delta c [about T x, about T y] [rad]
  double foot_height = 0.0;                                 // Delta z [m]
  double u_step_s = 0.003;
  std::array<std::vector<double>, 2> u;  // per direction, N values [m/s^2]
  std::array<SolveStats, 2> stats;
};

class PredictiveStabilizer {
 public:
  /// Throws std::invalid_argument for a bad mode or horizon.
  PredictiveStabilizer(const PredictiveStabilizerConfig& config, const MassSplit& masses);
  ~PredictiveStabilizer();
  PredictiveStabilizer(const PredictiveStabilizer&) = delete;  // the direction thread holds this
  PredictiveStabilizer& operator=(const PredictiveStabilizer&) = delete;

  /// One solve from `input` on `plan` (module comment). Returns the result (also kept).
  const StabilizerResult& solve(const StabilizerInput& input, const pattern::WalkingPattern& plan);

  /// Builds both horizons for `input` on `plan` as solve() does and predicts them with u = 0
  /// and the modified foot landing where it is going now (no optimization, any mode; the
  /// warm start is left alone, result() is overwritten). The predictions: prediction(d),
  /// the horizons: horizon(d). For validating and identifying the model.
  void predict(const StabilizerInput& input, const pattern::WalkingPattern& plan);

  /// Forgets the warm start (after a gap, a plan reset, a mode change).
  void reset();
  void set_mode(StabilizerMode m) { mode_ = m; }
  StabilizerMode mode() const { return mode_; }
  const StabilizerResult& result() const { return result_; }
  /// The horizon and the predicted trajectory of direction d of the last solve.
  const Horizon& horizon(Direction d) const { return horizons_[static_cast<std::size_t>(direction_index(d))]; }
  const std::vector<State>& prediction(Direction d) const {
    return solvers_[static_cast<std::size_t>(direction_index(d))].trajectory();
  }
  const PredictiveStabilizerConfig& config() const { return config_; }
  int steps() const { return steps_; }

 private:
  double u_at(int d, uint64_t tick) const;
  // Step 4-5 of one direction of the solve in context_ (module comment).
  void solve_direction(Direction d);
  // Grid point k of direction d's horizon motion from the plan sampled there.
  void set_motion(Direction d, int k, const pattern::PatternSample& sample, const TFrame& frame,
                  const StabilizerInput& in);

  // What solve() decides once for both directions.
  struct SolveContext {
    const StabilizerInput* input = nullptr;
    const pattern::WalkingPattern* plan = nullptr;
    TFrame frame;
    const pattern::Footstep* step = nullptr;       // the step to modify, or none
    const pattern::Footstep* following = nullptr;  // the other foot's step after it
    bool same_step = false;                        // the last solve modified the same step
    int feet_on_ground = 2;
    double t_apply = 0.0;        // plan time of apply_tick [s]
    double ratio = 1.0;          // Delta x_com / Delta x_b [-]
    double time_constant = 0.3;  // sqrt(h / g) of the heuristic (21) [s]
    double elapsed = 0.0;        // since the previous solve's apply_tick [s]
    bool walking = false;        // the plan walks (plan_walks)
    std::array<bool, 2> engaged{true, true};         // per direction (EngageConfig)
    std::array<bool, 2> just_engaged{false, false};  // engaged with this solve
  };
  // With nominal_gait on for d: learns this solve's initial state, and sets the horizon's
  // reference to the nominal gait's prediction if its phase is known (com_error: that
  // prediction's CoM error at grid point k1, for (21)); otherwise no reference.
  void set_nominal_reference(Direction d, int k1, Eigen::Vector2d& com_error);
  // True if `step` and its foot's next step in `plan` are more than stride_m apart.
  static bool plan_walks(const pattern::WalkingPattern& plan, const pattern::Footstep* step,
                         double stride_m);
  // This solve's bound of u (Horizon::u_max; < 0: the config's) from one direction's lean.
  double u_gate(Direction d, double phi, double phid) const;
  // Direction d's bound of u before the gate: solver.u_max, laterally lateral_u_max if set.
  double u_max_of(Direction d) const;
  // Both directions' engagement (EngageConfig) for this solve into context_.
  void update_engagement(const StabilizerInput& in, const TFrame& frame);
  class DirectionThread;
  enum class UGateMode { kNever, kWalking, kAlways };

  PredictiveStabilizerConfig config_;
  MassSplit masses_;
  StabilizerMode mode_;
  int steps_;
  std::array<MpcSolver, 2> solvers_;
  std::array<Horizon, 2> horizons_;
  StabilizerResult result_;
  StabilizerResult previous_;
  pattern::PatternSample sample_;
  std::array<pattern::PatternSample, 2> direction_samples_;  // per direction (two threads)
  std::array<double, 2> foot_height_{0.0, 0.0};  // each direction's share of Delta z [m]
  SolveContext context_;
  bool predict_only_ = false;
  std::array<bool, 2> equilibrium_{false, false};  // per direction, from equilibrium_torque
  std::array<bool, 2> nominal_on_{false, false};   // per direction, from nominal_gait.directions
  std::array<NominalGait, 2> nominal_;             // per direction
  std::array<std::vector<double>, 2> zero_u_;      // u = 0 for the nominal prediction
  std::array<std::vector<ModelInputs>, 2> nominal_motion_;  // the plan's motion without offsets
  UGateMode u_gate_mode_ = UGateMode::kWalking;    // from u_gate.mode
  bool engage_on_lean_ = false;                    // engage.mode on_lean
  std::array<bool, 2> engaged_{false, false};      // per direction, at the last solve
  std::array<uint64_t, 2> lean_tick_{0, 0};        // per direction: the last tick above lean_rad
  // Per direction: 1 + the index of a step engaged within late_step_s of its touchdown (0: none).
  std::array<uint64_t, 2> late_step_{0, 0};
  std::unique_ptr<DirectionThread> worker_;  // parallel_directions; last: it uses the rest
};

}  // namespace lola::mpc_stabilizer
