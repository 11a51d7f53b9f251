// Horizons for the MPC tests: a LOLA-like robot stepping in place, seen in one direction.
#pragma once

#include <cmath>

#include "lola/mpc_stabilizer/mpc_solver.hpp"

namespace lola::mpc_stabilizer::test {

inline ModelParameters test_model() {
  ModelParameters p;  // the defaults: 54 kg body, two 3 kg feet, k_c 1e5 N/m
  return p;
}

/// Quintic blend 0 -> 1 over [t_begin, t_end] at time t: value, rate, acceleration.
inline void quintic_blend(double t, double t_begin, double t_end, double& s, double& sd, double& sdd) {
  if (t <= t_begin) { s = sd = sdd = 0.0; return; }
  if (t >= t_end) { s = 1.0; sd = sdd = 0.0; return; }
  const double T = t_end - t_begin, x = (t - t_begin) / T;
  s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
  sd = 30.0 * x * x * (1.0 - x) * (1.0 - x) / T;
  sdd = 60.0 * x * (1.0 - 3.0 * x + 2.0 * x * x) / (T * T);
}

/// Stepping in place, one direction: the body 0.9 m over the origin (its point swaying by
/// `sway` m with the step), foot 0 in stance at x0, foot 1 swinging (5 cm high) from
/// `liftoff` to `touchdown` [s] of plan time and modified; the horizon starts at plan time
/// t0. Without `step`, foot 1 stays in stance (no contact switch in the horizon).
struct StepInPlace {
  double x0 = 0.0, x1 = 0.0;  // feet positions [m] (lateral: +-0.1)
  double liftoff = 0.1, touchdown = 0.6;
  double sway = 0.0;
  bool step = true;
  // Foot 0's following step, re-anchored at the moved foot 1: it swings from follow_liftoff
  // to follow_touchdown and lands moved by as much (Horizon::follow_blend).
  bool follow = false;
  double follow_liftoff = 0.8, follow_touchdown = 1.3;
  Horizon make(double t0, int n, const State& initial) const {
    Horizon h;
    h.step_s = 0.003;
    h.reserve(n);
    h.set_steps(n);
    for (int k = 0; k <= n; ++k) {
      const double t = t0 + k * h.step_s;
      ModelInputs& in = h.motion[static_cast<std::size_t>(k)];
      const double w = 2.0 * M_PI / 1.6;
      in.body = {sway * std::sin(w * t), sway * w * std::cos(w * t), -sway * w * w * std::sin(w * t), 0.9, 0.0, 0.0};
      in.feet[0] = {x0, 0.0, 0.0, 0.0, 0.0, 0.0};
      in.feet[1] = {x1, 0.0, 0.0, 0.0, 0.0, 0.0};
      // 5 cm high sin^2 swing of a foot from t_lift to t_land.
      const auto swing = [t](double t_lift, double t_land, MassMotion& foot) {
        if (t <= t_lift || t >= t_land) return;
        const double T = t_land - t_lift, a = M_PI * (t - t_lift) / T;
        foot.zeta = 0.05 * std::sin(a) * std::sin(a);
        foot.zetad = 0.05 * 2.0 * std::sin(a) * std::cos(a) * M_PI / T;
        foot.zetadd = 0.05 * 2.0 * std::cos(2.0 * a) * (M_PI / T) * (M_PI / T);
      };
      if (step) swing(liftoff, touchdown, in.feet[1]);
      if (follow) swing(follow_liftoff, follow_touchdown, in.feet[0]);
      double s, sd, sdd;
      if (follow) {
        quintic_blend(t, std::max(t0, follow_liftoff), follow_touchdown, s, sd, sdd);
        h.follow_blend[static_cast<std::size_t>(k)] = s;
        h.follow_blend_rate[static_cast<std::size_t>(k)] = sd;
        h.follow_blend_acceleration[static_cast<std::size_t>(k)] = sdd;
      }
      quintic_blend(t, std::max(t0, liftoff), touchdown, s, sd, sdd);
      if (!step) { s = 1.0; sd = sdd = 0.0; }
      h.blend[static_cast<std::size_t>(k)] = s;
      h.blend_rate[static_cast<std::size_t>(k)] = sd;
      h.blend_acceleration[static_cast<std::size_t>(k)] = sdd;
    }
    h.modified_foot = step ? 1 : -1;
    h.touchdown_step = step ? static_cast<int>(std::lround((touchdown - t0) / h.step_s)) : -1;
    h.initial = initial;
    h.parameter_min = -0.15;
    h.parameter_max = 0.15;
    return h;
  }
};

/// The static vertical compression of the model standing on both feet [m].
inline double static_z(const ModelParameters& p) {
  return -(p.body_mass + 2 * p.foot_mass) * p.gravity / (2.0 * p.contact_stiffness);
}

}  // namespace lola::mpc_stabilizer::test
