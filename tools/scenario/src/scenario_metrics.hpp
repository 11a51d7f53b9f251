// What a scenario run measured, from the simulator's truth (no DDS; unit-tested).
// Everything here is a function of the scenario and the seed (lockstep runs compare equal);
// wall-clock figures are kept apart in TimingMetrics.
#pragma once

#include <algorithm>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "scenario_config.hpp"

namespace lola::scenario {

/// The truth of one tick, as the metrics need it.
struct TruthSample {
  uint64_t tick = 0;
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();  // [about x, about y] [rad]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // world [m]
  double base_yaw = 0.0;                                  // [rad]
  bool fallen = false;
};

/// Median, 99th percentile and maximum of a set of samples (all 0 without samples).
struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
  std::size_t samples = 0;
};
/// Of `values` (sorted here) times `scale`.
template <class T>
Percentiles percentiles(std::vector<T>& values, double scale) {
  Percentiles p;
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  auto at = [&](double q) {
    return static_cast<double>(values[std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())))]) * scale;
  };
  p.p50 = at(0.5);
  p.p99 = at(0.99);
  p.max = static_cast<double>(values.back()) * scale;
  p.samples = values.size();
  return p;
}

struct TimingMetrics {
  Percentiles loop_latency_us;  // device/state k -> device/command k+1 [us]
  Percentiles mpc_cycle_us;     // device/state k written -> stabilizer output of tick k written [us] (no mpc: 0 samples)
  Percentiles mpc_solve_ms;     // the mpc_stabilizer's own solve times, both directions [ms]
  double real_time_factor = 0;  // sim time / wall time
};

class ScenarioMetrics {
 public:
  ScenarioMetrics(const ScenarioConfig& scenario, double tick_s) : scenario_(scenario), tick_s_(tick_s) {}

  /// One tick of truth; ticks must increase (a gap is counted as missed samples).
  void add(const TruthSample& s) {
    if (!first_) {
      first_ = s;
    } else if (s.tick > last_.tick + 1) {
      samples_missed_ += s.tick - last_.tick - 1;
    }
    last_ = s;
    ++ticks_;
    for (int a = 0; a < 2; ++a) {
      const double deg = std::abs(s.inclination[a]) * 180.0 / M_PI;
      max_inclination_deg_[a] = std::max(max_inclination_deg_[a], deg);
      sum_sq_inclination_deg_[a] += deg * deg;
    }
    if (s.fallen && !fall_tick_) fall_tick_ = s.tick;
  }

  /// A planned touchdown: the sole centre's distance in the plane from the planned one [m].
  void add_touchdown(double placement_error_m) {
    ++touchdowns_;
    max_placement_error_m_ = std::max(max_placement_error_m_, placement_error_m);
    sum_placement_error_m_ += placement_error_m;
  }
  double max_foot_placement_error_m() const { return max_placement_error_m_; }
  /// A step's placement error (StepPlacement) [m]; NaN (the first touchdown) is not counted.
  void add_step_placement(double error_m) {
    if (!std::isfinite(error_m)) return;
    ++steps_;
    max_step_error_m_ = std::max(max_step_error_m_, error_m);
    sum_step_error_m_ += error_m;
  }
  double max_step_placement_error_m() const { return max_step_error_m_; }
  /// Final heading minus the scenario's target, wrapped to (-180, 180] [deg].
  double final_yaw_error_deg() const {
    const double e = std::remainder(last_.base_yaw * 180.0 / M_PI - scenario_.success.final_yaw_deg, 360.0);
    return e;
  }

  bool fell() const { return fall_tick_.has_value(); }
  double elapsed_s() const { return first_ ? static_cast<double>(last_.tick - first_->tick) * tick_s_ : 0.0; }
  double distance_m() const { return first_ ? (last_.com - first_->com).head<2>().norm() : 0.0; }
  uint64_t ticks() const { return ticks_; }

  /// Empty if the success criteria hold, else the first failed one, in words.
  std::string failure() const {
    const SuccessConfig& c = scenario_.success;
    if (ticks_ == 0) return "no truth sample received";
    if (c.no_fall && fell()) return "the robot fell at t = " + number(fall_time_s()) + " s";
    for (int a = 0; a < 2; ++a)
      if (max_inclination_deg_[a] > c.max_inclination_deg)
        return std::string("max |inclination| about ") + (a == 0 ? "x" : "y") + " " + number(max_inclination_deg_[a]) +
               " deg > " + number(c.max_inclination_deg) + " deg";
    if (distance_m() < c.min_distance_m)
      return "travelled " + number(distance_m()) + " m < " + number(c.min_distance_m) + " m";
    if (std::abs(final_yaw_error_deg()) > c.final_yaw_tolerance_deg)
      return "final heading " + number(last_.base_yaw * 180.0 / M_PI) + " deg, " + number(final_yaw_error_deg()) +
             " deg from " + number(c.final_yaw_deg) + " deg";
    if (max_placement_error_m_ > c.max_foot_placement_error_m)
      return "foot placement error " + number(max_placement_error_m_) + " m > " + number(c.max_foot_placement_error_m) +
             " m";
    if (max_step_error_m_ > c.max_step_placement_error_m)
      return "step placement error " + number(max_step_error_m_) + " m > " + number(c.max_step_placement_error_m) +
             " m";
    return "";
  }

  double fall_time_s() const {
    return fall_tick_ && first_ ? static_cast<double>(*fall_tick_ - first_->tick) * tick_s_ : 0.0;
  }

  /// metrics.json (keys of the issue "Walking in closed loop"), `timing` apart.
  std::string to_json(const TimingMetrics& timing, uint64_t missed_ticks) const {
    std::string j = "{\n";
    j += "  \"fell\": " + std::string(fell() ? "true" : "false") + ",\n";
    j += "  \"fall_time_s\": " + (fell() ? number(fall_time_s()) : std::string("null")) + ",\n";
    j += "  \"max_abs_inclination_deg\": {\"x\": " + number(max_inclination_deg_[0]) +
         ", \"y\": " + number(max_inclination_deg_[1]) + "},\n";
    j += "  \"rms_inclination_deg\": {\"x\": " + number(rms(0)) + ", \"y\": " + number(rms(1)) + "},\n";
    j += "  \"distance_m\": " + number(distance_m()) + ",\n";
    j += "  \"final_yaw_deg\": " + number(last_.base_yaw * 180.0 / M_PI) + ",\n";
    j += "  \"foot_placement_error_m\": {\"max\": " + number(max_placement_error_m_) + ", \"mean\": " +
         number(touchdowns_ ? sum_placement_error_m_ / static_cast<double>(touchdowns_) : 0.0) +
         ", \"touchdowns\": " + std::to_string(touchdowns_) + "},\n";
    j += "  \"step_placement_error_m\": {\"max\": " + number(max_step_error_m_) + ", \"mean\": " +
         number(steps_ ? sum_step_error_m_ / static_cast<double>(steps_) : 0.0) +
         ", \"steps\": " + std::to_string(steps_) + "},\n";
    j += "  \"duration_s\": " + number(elapsed_s()) + ",\n";
    j += "  \"ticks\": " + std::to_string(ticks_) + ",\n";
    j += "  \"samples_missed\": " + std::to_string(samples_missed_) + ",\n";
    j += "  \"missed_ticks\": " + std::to_string(missed_ticks) + ",\n";
    j += "  \"pushes\": [";
    for (std::size_t i = 0; i < scenario_.pushes.size(); ++i) {
      const PushConfig& p = scenario_.pushes[i];
      const Eigen::Vector3d f(p.force_N[0], p.force_N[1], p.force_N[2]);
      j += std::string(i ? ", " : "") + "{\"start_s\": " + number(p.start_s) + ", \"duration_s\": " +
           number(p.duration_s) + ", \"force_N\": [" + number(f.x()) + ", " + number(f.y()) + ", " + number(f.z()) +
           "], \"link\": \"" + p.link + "\", \"impulse_Ns\": " + number(f.norm() * p.duration_s) + "}";
    }
    j += "],\n";
    const std::string why = failure();
    j += "  \"success\": " + std::string(why.empty() ? "true" : "false") + ",\n";
    j += "  \"failure\": " + (why.empty() ? std::string("null") : "\"" + why + "\"") + ",\n";
    auto block = [&](const char* name, const Percentiles& p) {
      return "\"" + std::string(name) + "\": {\"p50\": " + number(p.p50) + ", \"p99\": " + number(p.p99) +
             ", \"max\": " + number(p.max) + ", \"samples\": " + std::to_string(p.samples) + "}";
    };
    j += "  \"timing\": {" + block("loop_latency_us", timing.loop_latency_us) + ", " +
         block("mpc_cycle_us", timing.mpc_cycle_us) + ", " + block("mpc_solve_ms", timing.mpc_solve_ms) +
         ", \"real_time_factor\": " + number(timing.real_time_factor) + "}\n";
    j += "}\n";
    return j;
  }

 private:
  double rms(int a) const { return ticks_ ? std::sqrt(sum_sq_inclination_deg_[a] / static_cast<double>(ticks_)) : 0.0; }
  static std::string number(double x) {
    if (!std::isfinite(x)) return "null";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", x);
    return buffer;
  }

  const ScenarioConfig& scenario_;
  double tick_s_;
  std::optional<TruthSample> first_;
  TruthSample last_;
  uint64_t ticks_ = 0;
  uint64_t samples_missed_ = 0;
  std::optional<uint64_t> fall_tick_;
  double max_inclination_deg_[2] = {0, 0};
  double sum_sq_inclination_deg_[2] = {0, 0};
  uint64_t touchdowns_ = 0;
  double max_placement_error_m_ = 0.0;
  double sum_placement_error_m_ = 0.0;
  uint64_t steps_ = 0;
  double max_step_error_m_ = 0.0;
  double sum_step_error_m_ = 0.0;
};

}  // namespace lola::scenario
