// The undisturbed gait's state per step phase, learned online, for one direction: what the
// prediction model's state [z, phi, zdot, phidot] is at each phase of a step when nothing
// pushes the robot.
//
// Why: the robot does not follow the model's idea of an undisturbed step. Stepping in place it
// leans ~0.8 deg towards its stance foot in every single support, and the identified lateral
// model is unstable in single support, so from that state the model predicts a growing lean
// for the unmodified plan, which the paper's cost (error = the state itself) answers without
// any push. PredictiveStabilizer uses the table's state at the horizon start to predict the
// undisturbed gait and takes that prediction as the cost's reference: only the deviation from
// it is an error, and a robot in a learned, undisturbed phase is left alone. A phase not
// learned yet (the first steps) has no reference. Off by default: it did not improve the push
// envelope (components/mpc_stabilizer/README.md, "The gait before the push").
//
// Phase: the modified step's side (0 left, 1 right) and its time to touchdown at the horizon
// start, in bins of bin_s up to max_phase_s. A bin's first sample is taken as it is; later ones
// are averaged in with learning_rate. A sample is learned only when its lean deviation from
// the bin, |dphi + rate_time_s dphidot|, is below learn_below_rad (from 0 for a bin never
// learned): a push is not learned as the gait. A drift slower than that is (at learning_rate
// per visit), and is then not seen as an error.
// No allocation after construction.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "lola/config/config.hpp"

namespace lola::mpc_stabilizer {

struct NominalGaitConfig {
  // none | sagittal | lateral | both: the directions whose cost takes the nominal gait's
  // prediction as its reference.
  std::string directions = "none";
  double bin_s = 0.02;         // phase resolution [s] (one solve period)
  double max_phase_s = 1.2;    // longest time to touchdown kept [s] (step time + double support)
  double learning_rate = 0.2;  // weight of a new sample [-]
  double learn_below_rad = 0.035;  // a sample's lean deviation must be below this [rad] (2 deg)
  double rate_time_s = 0.1;        // lean = |dphi + rate_time_s dphidot| [s]
  template <class V>
  void visit(V& v) {
    v.choice("directions", directions, {"none", "sagittal", "lateral", "both"},
             "directions whose cost is the deviation from the nominal gait");
    v.field("bin_s", bin_s, "phase resolution [s]", config::Range{1e-3, 1.0});
    v.field("max_phase_s", max_phase_s, "longest time to touchdown kept [s]",
            config::Range{0.01, 10.0});
    v.field("learning_rate", learning_rate, "weight of a new sample", config::Range{1e-3, 1.0});
    v.field("learn_below_rad", learn_below_rad, "learned below this lean deviation [rad]",
            config::Range{0.0, 1.0});
    v.field("rate_time_s", rate_time_s, "lean = |dphi + this * dphidot| [s]",
            config::Range{0.0, 2.0});
  }
};

class NominalGait {
 public:
  using Vector4d = Eigen::Matrix<double, 4, 1>;
  /// Throws std::invalid_argument for bins that do not fit (max_phase_s / bin_s > 10000).
  explicit NominalGait(const NominalGaitConfig& config);

  /// The learned state at (side, time to touchdown); false if that bin was never learned or
  /// the phase is out of range.
  bool lookup(int side, double time_to_touchdown_s, Vector4d& state) const;
  /// Learns `state` at that phase (module comment). Returns whether it was taken.
  bool learn(int side, double time_to_touchdown_s, const Vector4d& state);
  /// Forgets everything learned.
  void clear();
  int bins() const { return bins_; }

 private:
  int index(int side, double time_to_touchdown_s) const;  // -1: out of range

  NominalGaitConfig config_;
  int bins_;
  std::vector<Vector4d> mean_;  // [side * bins_ + bin]
  std::vector<uint8_t> learned_;
};

}  // namespace lola::mpc_stabilizer
