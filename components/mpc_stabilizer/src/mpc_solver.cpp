#include "lola/mpc_stabilizer/mpc_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "prediction_model_equations.hpp"

namespace lola::mpc_stabilizer {

void Horizon::reserve(int max_steps) {
  const std::size_t n = static_cast<std::size_t>(max_steps) + 1;
  motion.reserve(n);
  reference.reserve(n);
  blend.reserve(n);
  blend_rate.reserve(n);
  blend_acceleration.reserve(n);
  follow_blend.reserve(n);
  follow_blend_rate.reserve(n);
  follow_blend_acceleration.reserve(n);
}

void Horizon::set_steps(int n) {
  if (n < 1) throw std::invalid_argument("Horizon: at least one step");
  steps = n;
  const std::size_t size = static_cast<std::size_t>(n) + 1;
  motion.resize(size);
  reference.resize(size, State::Zero());
  for (std::vector<double>* v : {&blend, &blend_rate, &blend_acceleration, &follow_blend,
                                 &follow_blend_rate, &follow_blend_acceleration})
    v->resize(size);
  clear_blends();
}

void Horizon::clear_blends() {
  for (std::vector<double>* v : {&blend, &blend_rate, &blend_acceleration, &follow_blend,
                                 &follow_blend_rate, &follow_blend_acceleration})
    std::fill(v->begin(), v->end(), 0.0);
}

MpcSolver::MpcSolver(const ModelParameters& model, const CostWeights& weights,
                     const SolverConfig& config, int max_steps)
    : model_(model), weights_(weights), config_(config), capacity_(max_steps) {
  if (max_steps < 1) throw std::invalid_argument("MpcSolver: max_steps must be >= 1");
  const std::size_t n = static_cast<std::size_t>(max_steps);
  x_.resize(n + 1);
  partials_.resize(n);
  x_best_.resize(n + 1);
  for (auto* v : {&g_u_, &pg_u_, &s_u_, &u_try_, &u_best_}) v->assign(n, 0.0);
}

ModelInputs MpcSolver::applied_inputs(const Horizon& horizon, int k, double u, double p) const {
  ModelInputs in = horizon.motion[static_cast<std::size_t>(k)];
  const State& x = x_[static_cast<std::size_t>(k)];
  in.body.x += x[4];
  in.body.xd += x[5];
  in.body.xdd += u;
  if (horizon.modified_foot >= 0) {
    const double move = p - horizon.offset_start;
    MassMotion& f = in.feet[static_cast<std::size_t>(horizon.modified_foot)];
    f.x += move * horizon.blend[static_cast<std::size_t>(k)];
    f.xd += move * horizon.blend_rate[static_cast<std::size_t>(k)];
    f.xdd += move * horizon.blend_acceleration[static_cast<std::size_t>(k)];
    MassMotion& o = in.feet[static_cast<std::size_t>(1 - horizon.modified_foot)];
    o.x += move * horizon.follow_blend[static_cast<std::size_t>(k)];
    o.xd += move * horizon.follow_blend_rate[static_cast<std::size_t>(k)];
    o.xdd += move * horizon.follow_blend_acceleration[static_cast<std::size_t>(k)];
  }
  return in;
}

template <bool kGradient>
double MpcSolver::forward(const Horizon& horizon, const double* u, double p) {
  const int n = horizon.steps;
  if (n < 1 || n > capacity_ || static_cast<int>(horizon.motion.size()) != n + 1)
    throw std::invalid_argument("MpcSolver: horizon of " + std::to_string(n) +
                                " steps (capacity " + std::to_string(capacity_) + ")");
  const double h = horizon.step_s;
  const CostWeights& w = weights_;
  const double q[6] = {w.q_z, w.q_phi, w.q_zd, w.q_phid, w.q_dx, w.q_dxd};
  x_[0] = horizon.initial;
  double j = 0.0;
  for (int k = 0; k < n; ++k) {
    const State& x = x_[static_cast<std::size_t>(k)];
    const ModelInputs in = applied_inputs(horizon, k, u[k], p);
    Eigen::Vector2d qdd;
    if constexpr (kGradient)
      qdd = model_.evaluate<true>(x.head<4>(), in, &partials_[static_cast<std::size_t>(k)], nullptr);
    else
      qdd = model_.evaluate<false>(x.head<4>(), in, nullptr, nullptr);
    State e = x;
    if (horizon.use_reference) e -= horizon.reference[static_cast<std::size_t>(k)];
    e[4] -= p;
    double l = w.r * u[k] * u[k];
    for (int i = 0; i < 6; ++i) l += q[i] * e[i] * e[i];
    j += h * l;
    State& next = x_[static_cast<std::size_t>(k) + 1];
    next[0] = x[0] + h * x[2];
    next[1] = x[1] + h * x[3];
    next[2] = x[2] + h * qdd[0];
    next[3] = x[3] + h * qdd[1];
    next[4] = x[4] + h * x[5];
    next[5] = x[5] + h * u[k];
  }
  State e = x_[static_cast<std::size_t>(n)];
  if (horizon.use_reference) e -= horizon.reference[static_cast<std::size_t>(n)];
  e[4] -= p;
  const double s[6] = {w.s_z, w.s_phi, w.s_zd, w.s_phid, w.s_dx, w.s_dxd};
  for (int i = 0; i < 6; ++i) j += s[i] * e[i] * e[i];
  return j;
}

double MpcSolver::cost(const Horizon& horizon, const double* u, double p) {
  return forward<false>(horizon, u, p);
}

double MpcSolver::gradient(const Horizon& horizon, const double* u, double p, double* g_u,
                           double& g_p) {
  const double j = forward<true>(horizon, u, p);
  const int n = horizon.steps;
  const double h = horizon.step_s;
  const CostWeights& w = weights_;
  const double q[6] = {w.q_z, w.q_phi, w.q_zd, w.q_phid, w.q_dx, w.q_dxd};
  const double s[6] = {w.s_z, w.s_phi, w.s_zd, w.s_phid, w.s_dx, w.s_dxd};
  State e = x_[static_cast<std::size_t>(n)];
  if (horizon.use_reference) e -= horizon.reference[static_cast<std::size_t>(n)];
  e[4] -= p;
  State psi;
  for (int i = 0; i < 6; ++i) psi[i] = 2.0 * s[i] * e[i];
  g_p = -psi[4];
  const int foot = horizon.modified_foot;
  for (int k = n - 1; k >= 0; --k) {
    const ModelPartials& d = partials_[static_cast<std::size_t>(k)];
    const Eigen::Vector2d psi_q(psi[2], psi[3]);  // costate of zdot, phidot
    const Eigen::Matrix<double, 2, 3>& body = d.mass[kBodyMass];
    // dJ/du_k and dJ/dp's share of step k use psi_{k+1}.
    g_u[k] = h * (2.0 * w.r * u[k] + body.col(2).dot(psi_q) + psi[5]);
    e = x_[static_cast<std::size_t>(k)];
    if (horizon.use_reference) e -= horizon.reference[static_cast<std::size_t>(k)];
    e[4] -= p;
    g_p += h * (-2.0 * q[4] * e[4]);
    if (foot >= 0) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const Eigen::Vector3d dfoot(horizon.blend[kk], horizon.blend_rate[kk],
                                  horizon.blend_acceleration[kk]);
      const Eigen::Vector3d dother(horizon.follow_blend[kk], horizon.follow_blend_rate[kk],
                                   horizon.follow_blend_acceleration[kk]);
      g_p += h * (d.mass[static_cast<std::size_t>(1 + foot)] * dfoot +
                  d.mass[static_cast<std::size_t>(2 - foot)] * dother).dot(psi_q);
    }
    // psi_k = 2 h Q e_k + (I + h f_x)^T psi_{k+1}.
    State next = psi;
    next[0] += h * d.state.col(0).dot(psi_q);
    next[1] += h * d.state.col(1).dot(psi_q);
    next[2] += h * (psi[0] + d.state.col(2).dot(psi_q));
    next[3] += h * (psi[1] + d.state.col(3).dot(psi_q));
    next[4] += h * body.col(0).dot(psi_q);
    next[5] += h * (psi[4] + body.col(1).dot(psi_q));
    for (int i = 0; i < 6; ++i) next[i] += 2.0 * h * q[i] * e[i];
    psi = next;
  }
  return j;
}

double MpcSolver::u_bound(const Horizon& horizon) const {
  return horizon.u_max < 0.0 ? config_.u_max : std::min(horizon.u_max, config_.u_max);
}

void MpcSolver::project(const Horizon& horizon, double* u, double& p) const {
  const double u_max = u_bound(horizon);
  for (int k = 0; k < horizon.steps; ++k) u[k] = std::clamp(u[k], -u_max, u_max);
  p = std::clamp(p, horizon.parameter_min, horizon.parameter_max);
}

double MpcSolver::trial(const Horizon& horizon, const double* u, double p, const double* s_u,
                        double s_p, double alpha, double* u_out, double& p_out) {
  for (int k = 0; k < horizon.steps; ++k) u_out[k] = u[k] + alpha * s_u[k];
  p_out = p + alpha * s_p;
  project(horizon, u_out, p_out);
  return cost(horizon, u_out, p_out);
}

SolveStats MpcSolver::solve(const Horizon& horizon, double* u, double& p, int max_iterations) {
  const int n = horizon.steps;
  const int iterations = max_iterations < 0 ? config_.max_iterations : max_iterations;
  const double h = horizon.step_s;
  const double wp = config_.parameter_weight;
  const bool has_p = horizon.modified_foot >= 0 && horizon.parameter_max > horizon.parameter_min;
  const double u_max = u_bound(horizon);
  if (!has_p) p = std::clamp(p, horizon.parameter_min, horizon.parameter_max);
  project(horizon, u, p);
  double* g = g_u_.data();
  double* pg = pg_u_.data();
  double* s = s_u_.data();
  double g_p = 0.0;
  SolveStats stats;
  double j = gradient(horizon, u, p, g, g_p);
  if (!has_p) g_p = 0.0;
  stats.initial_cost = j;
  double s_p = 0.0, norm2_prev = 0.0, alpha_prev = 0.0, slope_prev = 0.0, alpha_used = 0.0;
  // The projected gradient in the CG metric: [g_u / h; g_p / w] with the components that
  // point out of an active bound removed.
  const auto projected = [&](double& pg_p) {
    double norm2 = 0.0;
    for (int k = 0; k < n; ++k) {
      double gk = g[k] / h;
      if ((u[k] >= u_max && gk < 0.0) || (u[k] <= -u_max && gk > 0.0)) gk = 0.0;
      pg[k] = gk;
      norm2 += h * gk * gk;
    }
    pg_p = has_p ? g_p / wp : 0.0;
    if ((p >= horizon.parameter_max && pg_p < 0.0) || (p <= horizon.parameter_min && pg_p > 0.0))
      pg_p = 0.0;
    norm2 += wp * pg_p * pg_p;
    return norm2;
  };
  double pg_p = 0.0;
  double norm2 = projected(pg_p);
  // x_ holds the trajectory of (u, p) (the gradient's prediction), or x_best_ holds it (the
  // accepted trial's, swapped there): the result's trajectory without predicting it again.
  bool x_is_iterate = true;
  const double norm2_initial = norm2;
  stats.initial_gradient_norm = std::sqrt(norm2);
  stats.final_gradient_norm = stats.initial_gradient_norm;
  for (int it = 0; it < iterations; ++it) {
    if (norm2 <= config_.relative_tolerance * norm2_initial || norm2 == 0.0) {
      stats.converged = true;
      break;
    }
    // Fletcher-Reeves direction (15), (16), projected onto the tangent cone.
    const double beta = it == 0 ? 0.0 : norm2 / norm2_prev;
    double slope = 0.0;
    for (int k = 0; k < n; ++k) {
      double d = -pg[k] + beta * s[k];
      if ((u[k] >= u_max && d > 0.0) || (u[k] <= -u_max && d < 0.0)) d = 0.0;
      s[k] = d;
      slope += g[k] * d;
    }
    s_p = has_p ? -pg_p + beta * s_p : 0.0;
    if ((p >= horizon.parameter_max && s_p > 0.0) || (p <= horizon.parameter_min && s_p < 0.0)) s_p = 0.0;
    slope += g_p * s_p;
    if (slope >= 0.0) {  // not a descent direction: restart with the steepest descent
      slope = 0.0;
      for (int k = 0; k < n; ++k) {
        s[k] = -pg[k];
        slope += g[k] * s[k];
      }
      s_p = -pg_p;
      slope += g_p * s_p;
      if (slope >= 0.0) break;
    }
    // Line search (19): a trial step scaled to trial_u / trial_p, its quadratic
    // interpolation, then backtracking; sufficient decrease against the projected step.
    double s_max = 0.0;
    for (int k = 0; k < n; ++k) s_max = std::max(s_max, std::abs(s[k]));
    double alpha = std::numeric_limits<double>::infinity();
    if (s_max > 0.0) alpha = config_.trial_u / s_max;
    if (std::abs(s_p) > 0.0) alpha = std::min(alpha, config_.trial_p / std::abs(s_p));
    if (!std::isfinite(alpha)) break;
    // After the first iteration: the last accepted step scaled by the slope ratio (the same
    // first-order change as before), which is close to the minimizer on a near-quadratic J.
    if (alpha_prev > 0.0) alpha = std::min(8.0 * alpha, alpha_prev * slope_prev / slope);
    double* best = u_best_.data();
    double p_best = p, j_best = j;
    const auto sufficient = [&](double j_new, const double* u_new, double p_new) {
      double predicted = 0.0;  // <g, x_new - x>
      for (int k = 0; k < n; ++k) predicted += g[k] * (u_new[k] - u[k]);
      predicted += g_p * (p_new - p);
      return j_new < j && j_new <= j + config_.armijo * std::min(predicted, 0.0);
    };
    double p_try = p;
    bool found = false;
    // The trial just predicted becomes the best one: its u, p, cost, step and trajectory.
    const auto accept = [&](double j_new, double a) {
      std::copy(u_try_.begin(), u_try_.begin() + n, best);
      p_best = p_try;
      j_best = j_new;
      alpha_used = a;
      found = true;
      x_.swap(x_best_);
    };
    const double j_t = trial(horizon, u, p, s, s_p, alpha, u_try_.data(), p_try);
    x_is_iterate = false;
    if (sufficient(j_t, u_try_.data(), p_try)) accept(j_t, alpha);
    const double curvature = j_t - j - slope * alpha;
    if (curvature > 0.0) {
      const double alpha_q = std::clamp(-slope * alpha * alpha / (2.0 * curvature), 0.05 * alpha, 8.0 * alpha);
      const double j_q = trial(horizon, u, p, s, s_p, alpha_q, u_try_.data(), p_try);
      if ((!found || j_q < j_best) && sufficient(j_q, u_try_.data(), p_try)) accept(j_q, alpha_q);
      if (!found) alpha = std::min(alpha, alpha_q);
    }
    for (int b = 0; !found && b < config_.max_backtracks; ++b) {
      alpha *= config_.backtrack_factor;
      const double j_b = trial(horizon, u, p, s, s_p, alpha, u_try_.data(), p_try);
      if (sufficient(j_b, u_try_.data(), p_try)) accept(j_b, alpha);
    }
    if (!found) break;  // no decrease along s: keep the last iterate
    alpha_prev = alpha_used;
    slope_prev = slope;
    std::copy(best, best + n, u);
    p = p_best;
    j = j_best;
    ++stats.iterations;
    norm2_prev = norm2;
    x_.swap(x_best_);  // the accepted trial's trajectory
    x_is_iterate = true;
    if (it + 1 < iterations) {
      j = gradient(horizon, u, p, g, g_p);
      if (!has_p) g_p = 0.0;
      norm2 = projected(pg_p);
      stats.final_gradient_norm = std::sqrt(norm2);
    }
  }
  stats.final_cost = j;
  // Leave the trajectory of the result in x_ (after a failed line search x_ holds a trial's).
  if (!x_is_iterate) cost(horizon, u, p);
  return stats;
}

}  // namespace lola::mpc_stabilizer
