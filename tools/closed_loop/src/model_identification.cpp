#include "model_identification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lola::tools {

using mpc_stabilizer::Direction;
using mpc_stabilizer::ModelParameters;

void ModelIdentification::add_truth(uint64_t tick, const Eigen::Vector2d& inclination) {
  if (truth_.empty()) first_tick_ = tick;
  truth_.resize(static_cast<std::size_t>(tick - first_tick_) + 1, inclination);
  truth_.back() = inclination;
}

bool ModelIdentification::window_error(const PredictionWindow& w, int d, const ModelParameters& p,
                                       double& rms, double& excursion) const {
  const mpc_stabilizer::Horizon& h = w.horizons[static_cast<std::size_t>(d)];
  const double tick_s = 1e-3;
  const auto last = static_cast<uint64_t>(std::llround(h.steps * h.step_s / tick_s));
  if (w.start_tick < first_tick_ || w.start_tick + last >= first_tick_ + truth_.size())
    return false;
  mpc_stabilizer::MpcSolver solver(p, mpc_stabilizer::CostWeights{}, mpc_stabilizer::SolverConfig{},
                                   h.steps);
  std::vector<double> u(static_cast<std::size_t>(h.steps), 0.0);
  const std::vector<double>& applied = w.u[static_cast<std::size_t>(d)];
  for (std::size_t k = 0; k < u.size() && k < applied.size(); ++k)
    u[k] = applied[k];
  solver.cost(h, u.data(), h.offset_start);
  mpc_stabilizer::TFrame frame;
  frame.yaw = w.frame_yaw;
  const Direction dir = d == 0 ? Direction::kSagittal : Direction::kLateral;
  double sum = 0.0;
  excursion = 0.0;
  for (int k = 0; k <= h.steps; ++k) {
    const auto tick = w.start_tick + static_cast<uint64_t>(std::llround(k * h.step_s / tick_s));
    const double truth = mpc_stabilizer::direction_inclination(
        truth_[static_cast<std::size_t>(tick - first_tick_)], frame, dir);
    const double e = solver.trajectory()[static_cast<std::size_t>(k)][1] - truth;
    sum += e * e;
    excursion = std::max(excursion, std::abs(truth));
  }
  rms = std::sqrt(sum / (h.steps + 1));
  if (!std::isfinite(rms)) rms = 1e3;
  return true;
}

std::vector<WindowScore> ModelIdentification::score(const ModelParameters& sagittal,
                                                    const ModelParameters& lateral) const {
  std::vector<WindowScore> out;
  for (const PredictionWindow& w : windows_) {
    WindowScore s;
    s.start_tick = w.start_tick;
    s.pushed = w.pushed;
    s.nominal = w.nominal;
    if (!window_error(w, 0, sagittal, s.rms_error[0], s.excursion[0])) continue;
    if (!window_error(w, 1, lateral, s.rms_error[1], s.excursion[1])) continue;
    out.push_back(s);
  }
  return out;
}

double ModelIdentification::worst_ratio(const std::vector<WindowScore>& scores) {
  double worst = 0.0;
  for (const WindowScore& s : scores)
    for (int d = 0; d < 2 && !s.nominal; ++d)
      if (s.pushed[static_cast<std::size_t>(d)])
        worst = std::max(worst, s.rms_error[static_cast<std::size_t>(d)] /
                                    std::max(s.excursion[static_cast<std::size_t>(d)], 1e-6));
  return worst;
}

double ModelIdentification::objective(int direction, const ModelParameters& p) const {
  double sum = 0.0;
  int n = 0;
  for (const PredictionWindow& w : windows_) {
    double rms = 0.0, excursion = 0.0;
    if (!w.nominal && !w.pushed[static_cast<std::size_t>(direction)]) continue;
    if (!window_error(w, direction, p, rms, excursion)) continue;
    const double r = rms / std::max(excursion, 0.01);
    sum += r * r;
    ++n;
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::infinity();
}

namespace {

/// The config range of one ModelParameters field (by address), from its visit(): a fitted
/// value outside it would be written to a config that the loader then refuses (a walking fit
/// once wrote a 10.9 m lever).
struct FieldRange {
  const double* target;
  config::Range range;
  template <class T>
  void field(const char*, T& value, const char*, config::Range r) {
    if (static_cast<const void*>(&value) == static_cast<const void*>(target)) range = r;
  }
  template <class T>
  void field(const char*, T&, const char*) {}
};

config::Range range_of(ModelParameters& p, const double& member) {
  FieldRange f{&member, {}};
  p.visit(f);
  return f.range;
}

}  // namespace

ModelParameters ModelIdentification::fit(int direction, const ModelParameters& start) const {
  // The identified figures: k_c, d_c, K_p, K_d, d_edge (the masses come from the robot).
  const auto field = [](ModelParameters& p, int i) -> double& {
    switch (i) {
      case 0:
        return p.contact_stiffness;
      case 1:
        return p.contact_damping;
      case 2:
        return p.stabilization_kp;
      case 3:
        return p.stabilization_kd;
      default:
        return p.stabilization_lever;
    }
  };
  ModelParameters best = start;
  double best_j = objective(direction, best);
  for (double factor : {2.0, 1.41, 1.19, 1.09, 1.04}) {
    for (int round = 0; round < 4; ++round) {
      bool improved = false;
      for (int i = 0; i < 5; ++i) {
        for (double scale : {factor, 1.0 / factor}) {
          ModelParameters trial = best;
          double& value = field(trial, i);
          const config::Range r = range_of(trial, value);
          value = std::clamp(value * scale, r.min, r.max);
          if (value == field(best, i)) continue;  // at its bound
          const double j = objective(direction, trial);
          if (j < best_j) {
            best = trial;
            best_j = j;
            improved = true;
            break;
          }
        }
      }
      if (!improved) break;
    }
  }
  return best;
}

}  // namespace lola::tools
