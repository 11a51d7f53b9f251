// Helpers of the observer tests: the prediction model as the "true" robot (integrated finer
// than the observer does), a stepping-in-place motion of one direction, statistics and the
// lag of a signal behind another by cross-correlation.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "lola/mpc_stabilizer/prediction_model.hpp"
#include "lola/observer/inclination_observer.hpp"

namespace lola::observer::test {

namespace mpc = lola::mpc_stabilizer;

/// Standing or stepping in place, seen in one direction: the body point `height` m over the
/// origin swaying by `sway` m with a 1.6 s period, both feet at x = 0; with `step`, foot 1
/// lifts 5 cm from 0.3 to 0.7 s of each 1.6 s period (the contact switches).
struct Motion {
  double height = 0.9, sway = 0.01;
  bool step = true;
  mpc::ModelInputs at(double t) const {
    mpc::ModelInputs in;
    const double w = 2.0 * M_PI / 1.6;
    in.body = {sway * std::sin(w * t),
               sway * w * std::cos(w * t),
               -sway * w * w * std::sin(w * t),
               height,
               0.0,
               0.0};
    const double tc = std::fmod(t, 1.6);
    if (step && tc > 0.3 && tc < 0.7) {
      const double T = 0.4, a = M_PI * (tc - 0.3) / T;
      in.feet[1].zeta = 0.05 * std::sin(a) * std::sin(a);
      in.feet[1].zetad = 0.05 * 2.0 * std::sin(a) * std::cos(a) * M_PI / T;
      in.feet[1].zetadd = 0.05 * 2.0 * std::cos(2.0 * a) * (M_PI / T) * (M_PI / T);
    }
    return in;
  }
};

/// The model itself as the truth: explicit Euler with `substeps` per tick of `tick` s.
struct ModelTruth {
  mpc::PredictionModel model;
  double tick = 0.001;
  int substeps = 10;
  Eigen::Vector4d s = Eigen::Vector4d::Zero();  // [z, phi, zdot, phidot]
  Eigen::Vector2d qdd = Eigen::Vector2d::Zero();

  explicit ModelTruth(const mpc::ModelParameters& p) : model(p) {}
  /// Advances one tick from t with the external torque `torque`.
  void step(const Motion& motion, double t, double torque) {
    const double h = tick / substeps;
    for (int i = 0; i < substeps; ++i) {
      mpc::ModelInputs in = motion.at(t + i * h);
      in.external_torque = torque;
      qdd = model.acceleration(s, in);
      s.head<2>() += h * s.tail<2>();
      s.tail<2>() += h * qdd;
    }
  }
  /// What the two sole sensors read together (the observer's F_m model at the true state).
  double sole_forces(const InclinationObserver& o, const Motion& motion, double t,
                     double torque) const {
    State x;
    x << s, torque;
    return o.force_measurement(x, motion.at(t));
  }
};

inline double rms(const std::vector<double>& a, const std::vector<double>& b, std::size_t from = 0,
                  std::size_t to = static_cast<std::size_t>(-1)) {
  to = std::min(to, std::min(a.size(), b.size()));
  double sum = 0.0;
  for (std::size_t i = from; i < to; ++i)
    sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / static_cast<double>(to - from));
}

/// The lag [samples] of `late` behind `early` on [from, to): the shift L in
/// [-max_lag, max_lag] maximizing the normalized cross-correlation of the mean-removed
/// signals, sum late(t) early(t - L), refined by a parabola through the peak's neighbours.
inline double lag_samples(const std::vector<double>& late, const std::vector<double>& early,
                          std::size_t from, std::size_t to, int max_lag) {
  const auto mean = [&](const std::vector<double>& v, std::size_t a, std::size_t b) {
    double m = 0.0;
    for (std::size_t i = a; i < b; ++i)
      m += v[i];
    return m / static_cast<double>(b - a);
  };
  std::vector<double> r;
  for (int L = -max_lag; L <= max_lag; ++L) {
    const std::size_t a = from + static_cast<std::size_t>(max_lag),
                      b = to - static_cast<std::size_t>(max_lag);
    const double ml = mean(late, a, b);
    double me = 0.0;
    for (std::size_t i = a; i < b; ++i)
      me += early[i - static_cast<std::size_t>(L)];
    me /= static_cast<double>(b - a);
    double sxy = 0.0, sxx = 0.0, syy = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      const double x = late[i] - ml, y = early[i - static_cast<std::size_t>(L)] - me;
      sxy += x * y;
      sxx += x * x;
      syy += y * y;
    }
    r.push_back(sxy / std::sqrt(sxx * syy));
  }
  const std::size_t k = static_cast<std::size_t>(std::max_element(r.begin(), r.end()) - r.begin());
  double offset = 0.0;
  if (k > 0 && k + 1 < r.size()) {
    const double den = r[k - 1] - 2.0 * r[k] + r[k + 1];
    if (den < 0.0) offset = 0.5 * (r[k - 1] - r[k + 1]) / den;
  }
  return static_cast<double>(k) - max_lag + offset;
}

}  // namespace lola::observer::test
