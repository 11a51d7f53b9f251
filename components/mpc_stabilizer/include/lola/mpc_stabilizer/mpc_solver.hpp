// The optimal control problem of the paper (section IV-C) for one direction and its solver:
// Fletcher-Reeves conjugate gradient on discrete-adjoint gradients, projected onto box
// bounds, with a backtracking line search (Algorithm 1, eq. (13)-(19)).
//
// State x = [z, phi, zdot, phidot, dx_b, dxdot_b] (eq. (9)): the prediction model's DoFs and
// the upper body's horizontal modification dx_b (a double integrator of u). Input u = dxddot_b
// [m/s^2], piecewise constant on the grid; parameter p = Delta L [m], the landing offset of the
// modified foot. Explicit Euler with step h over N steps:
//   x_{k+1} = x_k + h f(x_k, t_k, p, u_k),   k = 0 .. N-1
//   J = sum_k h (e_k^T Q e_k + R u_k^2) + e_N^T S e_N,   e_k = x_k - r_k - [0, 0, 0, 0, p, 0]   (2)
// r_k is the horizon's reference (Horizon::reference; 0 without one: the paper's cost).
// The gradient is the exact derivative of this discrete J (the discrete adjoint of the Euler
// scheme; within a step the model's active contacts and saturation branch are those of x_k):
//   psi_N = 2 S e_N,  psi_k = 2 h Q e_k + (I + h f_x,k)^T psi_{k+1}
//   dJ/du_k = 2 h R u_k + h f_u,k^T psi_{k+1}
//   dJ/dp = sum_k (-2 h Q_44 e_k,4 + h f_p,k^T psi_{k+1}) - 2 S_44 e_N,4
// p moves the modified foot by (p - offset_start) sigma_k and the other foot's following step
// by the same times its own blend (the planner re-anchors it at the moved foot).
// CG works on the stacked vector [u; p] with the inner product <a, b> = sum_k h a_k b_k + w a_p b_p
// (its gradient is [dJ/du_k / h; dJ/dp / w]), one Fletcher-Reeves beta, the steepest descent
// again whenever the direction is not a descent one, and directions projected onto the
// tangent cone of the bounds U = [-u_max, u_max]^N, P = [p_min, p_max].
// Every iterate is feasible and J never increases (a failed line search ends the solve with
// the last iterate), so the solve can stop after any iteration.
//
// Horizon: the time-varying motion of the masses on the grid (from the plan, the executed
// offsets and the blend of the modified foot towards p), built by horizon_builder.hpp.
// No allocation in cost(), gradient() or solve() within the capacity given at construction.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/mpc_stabilizer/prediction_model.hpp"

namespace lola::mpc_stabilizer {

using State = Eigen::Matrix<double, 6, 1>;  // [z, phi, zdot, phidot, dx_b, dxdot_b]

/// What the prediction needs over one horizon, one direction. Arrays have steps + 1 entries
/// (grid points t_k = k h, k = 0 .. N).
struct Horizon {
  double step_s = 0.003;  // h [s]
  int steps = 0;          // N
  // Planned motion of the masses in the T frame, with each foot's executed offset at the
  // horizon start already added and dx_b = 0, p not applied.
  std::vector<ModelInputs> motion;
  int modified_foot = -1;             // foot (0/1) that lands at +p; -1: no step to modify
  std::vector<double> blend;          // sigma_k: 0 -> 1 from the foot's move start to its touchdown
  std::vector<double> blend_rate;     // d sigma / dt [1/s]
  std::vector<double> blend_acceleration;  // [1/s^2]
  // The other foot's next step, when it lands after the modified one: the planner re-anchors
  // it at the moved foot, so it lands moved by as much (0 -> 1 over its swing; all 0 when it
  // is not in the horizon or follow_step is off).
  std::vector<double> follow_blend;
  std::vector<double> follow_blend_rate;          // [1/s]
  std::vector<double> follow_blend_acceleration;  // [1/s^2]
  double offset_start = 0.0;          // the modified foot's offset included in `motion` [m]
  int touchdown_step = -1;            // grid index of the modified foot's touchdown, -1: none
  State initial = State::Zero();      // x_0
  // r_k of the cost's error (k = 0 .. N), used when use_reference: the model's prediction of
  // the undisturbed gait (PredictiveStabilizer's nominal gait), so that only the deviation
  // from it is an error. Otherwise r = 0 (the paper's cost).
  std::vector<State> reference;
  bool use_reference = false;
  double parameter_min = -0.2;        // P [m]
  double parameter_max = 0.2;
  // U of this horizon: |u| <= min(u_max, SolverConfig::u_max); negative: the config's [m/s^2].
  double u_max = -1.0;

  /// Allocates the arrays for up to `max_steps` steps.
  void reserve(int max_steps);
  /// Sets N (<= the reserved capacity: no allocation); blends are zeroed, motion left as is.
  void set_steps(int n);
  /// Zeroes both feet's blends (no step modified, no following step moved). No allocation.
  void clear_blends();
};

/// Cost weights of (2) (Q, S diagonal over [z, phi, zdot, phidot, dx_b - p, dxdot_b]; R).
struct CostWeights {
  double q_z = 0.0, q_phi = 1000.0, q_zd = 0.0, q_phid = 10.0, q_dx = 100.0, q_dxd = 1.0;
  double s_z = 0.0, s_phi = 100.0, s_zd = 0.0, s_phid = 10.0, s_dx = 100.0, s_dxd = 10.0;
  double r = 0.1;
  template <class V>
  void visit(V& v) {
    const config::Range nonneg{0.0, 1e9};
    v.field("q_z", q_z, "Q: z [1/(m^2 s)]", nonneg);
    v.field("q_phi", q_phi, "Q: inclination [1/(rad^2 s)]", nonneg);
    v.field("q_zd", q_zd, "Q: zdot", nonneg);
    v.field("q_phid", q_phid, "Q: inclination rate", nonneg);
    v.field("q_dx", q_dx, "Q: dx_b - Delta L [1/(m^2 s)]", nonneg);
    v.field("q_dxd", q_dxd, "Q: dxdot_b", nonneg);
    v.field("s_z", s_z, "S: z", nonneg);
    v.field("s_phi", s_phi, "S: inclination", nonneg);
    v.field("s_zd", s_zd, "S: zdot", nonneg);
    v.field("s_phid", s_phid, "S: inclination rate", nonneg);
    v.field("s_dx", s_dx, "S: dx_b - Delta L", nonneg);
    v.field("s_dxd", s_dxd, "S: dxdot_b", nonneg);
    v.field("r", r, "R: u [s^3/m^2]", nonneg);
  }
};

struct SolverConfig {
  int max_iterations = 3;          // CG iterations per solve (the paper: 3)
  double u_max = 6.0;              // U: |u| <= u_max [m/s^2]
  double parameter_weight = 1.0;   // w of the inner product for p [s]
  double trial_u = 1.0;            // first line-search trial changes u by at most this [m/s^2]
  double trial_p = 0.02;           // ... and p by at most this [m]
  double backtrack_factor = 0.5;   // alpha <- factor alpha per backtrack
  int max_backtracks = 12;
  double armijo = 1e-4;            // sufficient decrease constant
  double relative_tolerance = 1e-10;  // stop once |projected gradient|^2 < tol * initial
  template <class V>
  void visit(V& v) {
    v.field("max_iterations", max_iterations, "CG iterations per solve", config::Range{0, 10000});
    v.field("u_max", u_max, "bound of u [m/s^2]", config::Range{0.0, 100.0});
    v.field("parameter_weight", parameter_weight, "inner product weight of Delta L [s]",
            config::Range{1e-9, 1e9});
    v.field("trial_u", trial_u, "[m/s^2]", config::Range{1e-6, 100.0});
    v.field("trial_p", trial_p, "[m]", config::Range{1e-6, 1.0});
    v.field("backtrack_factor", backtrack_factor, "", config::Range{0.05, 0.95});
    v.field("max_backtracks", max_backtracks, "", config::Range{0, 100});
    v.field("armijo", armijo, "", config::Range{0.0, 0.5});
    v.field("relative_tolerance", relative_tolerance, "", config::Range{0.0, 1.0});
  }
};

struct SolveStats {
  double initial_cost = 0.0;  // J of the (projected) warm start
  double final_cost = 0.0;
  int iterations = 0;                  // CG iterations that improved J
  double initial_gradient_norm = 0.0;  // |projected gradient| in the CG inner product
  double final_gradient_norm = 0.0;    // at the result (computed when the loop continued)
  bool converged = false;              // stopped by the tolerance, not the iteration limit
};

class MpcSolver {
 public:
  /// Buffers for horizons of up to max_steps steps.
  MpcSolver(const ModelParameters& model, const CostWeights& weights, const SolverConfig& config,
            int max_steps);

  /// J(u, p) by forward Euler; the trajectory is kept (trajectory()).
  double cost(const Horizon& horizon, const double* u, double p);
  /// J and its exact gradient: g_u[k] = dJ/du_k (N values), g_p = dJ/dp.
  double gradient(const Horizon& horizon, const double* u, double p, double* g_u, double& g_p);
  /// Algorithm 1 from the warm start (u, p), which is projected onto the bounds first; the
  /// result replaces it. `max_iterations` < 0: the config's.
  SolveStats solve(const Horizon& horizon, double* u, double& p, int max_iterations = -1);

  /// States x_0 .. x_N of the last cost() or gradient().
  const std::vector<State>& trajectory() const { return x_; }
  /// The model inputs with u, p and x applied at grid point k of the last forward pass.
  ModelInputs applied_inputs(const Horizon& horizon, int k, double u, double p) const;

  const PredictionModel& model() const { return model_; }
  const CostWeights& weights() const { return weights_; }
  const SolverConfig& config() const { return config_; }
  /// U's |u| limit for `horizon`: its u_max (a gate), at most the config's; < 0: the config's.
  double u_bound(const Horizon& horizon) const;
  void set_weights(const CostWeights& w) { weights_ = w; }
  void set_config(const SolverConfig& c) { config_ = c; }

 private:
  template <bool kGradient>
  double forward(const Horizon& horizon, const double* u, double p);
  void project(const Horizon& horizon, double* u, double& p) const;
  double trial(const Horizon& horizon, const double* u, double p, const double* s_u, double s_p,
               double alpha, double* u_out, double& p_out);

  PredictionModel model_;
  CostWeights weights_;
  SolverConfig config_;
  int capacity_;
  std::vector<State> x_;               // N + 1
  std::vector<State> x_best_;          // N + 1: the best line-search trial's trajectory
  std::vector<ModelPartials> partials_;  // N
  std::vector<double> g_u_, pg_u_, s_u_, u_try_, u_best_;
  std::vector<double> psi_scratch_;
};

}  // namespace lola::mpc_stabilizer
