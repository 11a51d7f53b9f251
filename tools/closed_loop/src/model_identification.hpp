// Identification and validation of the MPC's prediction model against the simulator
// (DESIGN.md section 6: "k_c, d_c, K_p, K_d and the saturation identified against the
// simulator, and the prediction validated against it").
//
// lola_closed_loop records, while a scenario with pushes runs (stabilizer off), prediction
// windows: at given ticks the horizon of each direction as the mpc_stabilizer would build it,
// its initial state from the simulator's truth (phi, phidot; z at the static compression);
// and every tick the true inclination. Afterwards each window is predicted open loop (u = 0)
// with any model parameters and compared with what the simulator did over the same 0.8 s.
//   error(window, d)     = RMS over the horizon's grid of phi_pred - phi_true
//   excursion(window, d) = max |phi_true| over the window
// Only the directions a push acted in are scored (the other one barely moves: its
// excursion is noise). validate(): every such error below 25 % of its excursion.
// fit(): per direction, a coordinate search in log space over k_c, d_c, K_p, K_d and the
// lever minimizing the mean of (error / max(excursion, 0.01 rad))^2 over the pushed windows
// and the nominal ones (undisturbed stepping: the model must not predict a fall of the plan
// itself); diverging or non-finite predictions count as failures.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lola/mpc_stabilizer/horizon_builder.hpp"
#include "lola/mpc_stabilizer/mpc_solver.hpp"

namespace lola::tools {

struct PredictionWindow {
  uint64_t start_tick = 0;  // tick of the horizon's first grid point
  double frame_yaw = 0.0;
  std::array<mpc_stabilizer::Horizon, 2> horizons;  // [sagittal, lateral]
  std::array<bool, 2> pushed{true, true};  // directions the push acted in: only those are scored
  bool nominal = false;  // undisturbed stepping: both directions fitted, not validated
  std::array<std::vector<double>, 2> u;  // CoM acceleration modification executed (empty: 0)
};

struct WindowScore {
  uint64_t start_tick = 0;
  std::array<bool, 2> pushed{true, true};
  bool nominal = false;  // undisturbed: not part of worst_ratio()
  std::array<double, 2> rms_error{0.0, 0.0};  // [rad]
  std::array<double, 2> excursion{0.0, 0.0};  // [rad]
};

class ModelIdentification {
 public:
  /// The true world inclination [about x, about y] of `tick` (call every tick, in order).
  void add_truth(uint64_t tick, const Eigen::Vector2d& inclination);
  void add_window(PredictionWindow window) { windows_.push_back(std::move(window)); }
  std::size_t window_count() const { return windows_.size(); }

  /// Scores of every window with these parameters (windows whose truth is incomplete are
  /// left out).
  std::vector<WindowScore> score(const mpc_stabilizer::ModelParameters& sagittal,
                                 const mpc_stabilizer::ModelParameters& lateral) const;
  /// Worst error / excursion over all windows and directions.
  static double worst_ratio(const std::vector<WindowScore>& scores);
  /// Fits direction d's contact and stabilization parameters from `start`.
  mpc_stabilizer::ModelParameters fit(int direction, const mpc_stabilizer::ModelParameters& start) const;

 private:
  double objective(int direction, const mpc_stabilizer::ModelParameters& p) const;
  bool window_error(const PredictionWindow& w, int d, const mpc_stabilizer::ModelParameters& p,
                    double& rms, double& excursion) const;

  uint64_t first_tick_ = 0;
  std::vector<Eigen::Vector2d> truth_;  // from first_tick_
  std::vector<PredictionWindow> windows_;
};

}  // namespace lola::tools
