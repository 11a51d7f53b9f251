// Both directions' observers for the robot (the observer process's algorithm, no DDS): per
// sensor tick it takes the hal's inclination, rate and sole forces, the walking pattern
// sampled at that tick and the executed foot offsets, and gives the sagittal and lateral
// estimates [z, phi, zdot, phidot, d] with their covariances.
//
// T frame of an estimate (the frame the MPC's horizon starts in, DESIGN.md section 6):
//   origin  on the ground (z = 0) under the planned CoM at that tick (w_id, without the
//           stabilizer's CoM modification);
//   heading yaw = the mean of both feet's planned yaws at that tick (the stance foot's
//           heading while walking straight or stepping in place; continuous while turning,
//           where the stance foot's heading would jump at each touchdown);
//   sagittal = along the heading, lateral = to its left (mpc_stabilizer::TFrame).
// phi of a direction is the world inclination's component along that axis
// (mpc_stabilizer::direction_inclination): sagittal phi > 0 leans the upper body forward
// (= inclination about world y at yaw 0), lateral phi > 0 leans it to the left (= minus the
// inclination about world x at yaw 0). d > 0 pushes phi positive.
//
// Between ticks the frame moves with the plan: after the prediction each direction's state
// is carried into the new frame (the origin's shift along its axis, InclinationObserver::
// shift_origin; a heading change rotates the (phi, phidot, d) pairs of the two directions
// into each other, their covariances with them; the cross-covariance between the directions,
// which the two filters do not keep, is dropped).
//
// The plan is assumed to keep the upper body upright (the planner plans roll = pitch = 0):
// phi is then both the model's T-frame inclination and the absolute upper-body inclination.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/mpc_stabilizer/horizon_builder.hpp"
#include "lola/observer/inclination_observer.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::observer {

/// The prediction model's parameters per direction (config `model:`).
struct DirectionModels {
  mpc_stabilizer::ModelParameters sagittal = defaults(0.11);
  mpc_stabilizer::ModelParameters lateral = defaults(0.05);
  template <class V>
  void visit(V& v) {
    v.section("sagittal", sagittal, "x: along the heading");
    v.section("lateral", lateral, "y: to the left");
  }
  /// The LOLA-like robot's figures (config/robot, the local stabilizer's gains) with the
  /// given stabilization lever (half the sole's length or width).
  static mpc_stabilizer::ModelParameters defaults(double lever);
};

struct ObserverConfig {
  double tick_s = 0.001;  // sensor tick = EKF step [s]
  // The masses and the upper body inertia from the robot model (robot_parameters.hpp) over
  // the body_mass, foot_mass and body_inertia of `model`.
  bool mass_properties_from_robot = true;
  DirectionModels model;
  FilterConfig filter;
  // More ticks missing than this between two samples: restart instead of predicting across.
  int max_gap_ticks = 20;
  template <class V>
  void visit(V& v) {
    v.field("tick_s", tick_s, "sensor tick = EKF step [s]", config::Range{1e-4, 0.01});
    v.field("mass_properties_from_robot", mass_properties_from_robot,
            "masses and inertia from the robot model instead of model.*");
    v.section("model", model, "prediction model per direction (lola_mpc ModelParameters)");
    v.section("filter", filter, "EKF noise and initialization");
    v.field("max_gap_ticks", max_gap_ticks, "[ticks]", config::Range{1, 10000});
  }
};

/// One sensor tick (SensorState content).
struct SensorInput {
  uint64_t tick = 0;
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();       // phi_m [about x, about y] [rad]
  Eigen::Vector2d inclination_rate = Eigen::Vector2d::Zero();  // [rad/s]
  bool imu_valid = true;
  std::array<double, 2> sole_force{0.0, 0.0};  // vertical force of each sole [N] [left, right]
  std::array<bool, 2> sole_force_valid{true, true};
};

/// Both directions at one tick. Index 0 sagittal, 1 lateral (mpc_stabilizer::Direction).
struct Estimate {
  uint64_t tick = 0;
  bool valid = false;  // both directions valid
  std::array<Validity, 2> validity{Validity::kUninitialized, Validity::kUninitialized};
  mpc_stabilizer::TFrame frame;
  std::array<State, 2> state{State::Zero(), State::Zero()};
  std::array<Covariance, 2> covariance{Covariance::Zero(), Covariance::Zero()};
  /// The first direction's reason that is not kValid, else kValid.
  Validity reason() const { return validity[0] != Validity::kValid ? validity[0] : validity[1]; }
};

/// The estimate's states re-expressed in another T frame `to` (e.g. the MPC's, whose heading
/// is the next step's stance foot): the (phi, phidot, d) pairs rotated by the heading change
/// (v_sag' = c v_sag + s v_lat, v_lat' = -s v_sag + c v_lat, c, s of to.yaw - from.yaw), then
/// each direction's origin shift (shift_origin()), covariances through the same maps, the
/// cross-covariance between the directions taken as 0.
void change_frame(std::array<State, 2>& x, std::array<Covariance, 2>& p,
                  const mpc_stabilizer::TFrame& from, const mpc_stabilizer::TFrame& to);
inline Estimate in_frame(Estimate e, const mpc_stabilizer::TFrame& to) {
  change_frame(e.state, e.covariance, e.frame, to);
  e.frame = to;
  return e;
}

class BipedObserver {
 public:
  explicit BipedObserver(const ObserverConfig& config);

  /// One sensor tick with the plan sampled at sensors.tick and each sole's executed offset
  /// (world [m], [left, right]). A repeated tick returns the last estimate unchanged; a tick
  /// that goes back (a device restart) or a gap beyond max_gap_ticks restarts both filters.
  /// No allocation.
  const Estimate& step(const SensorInput& sensors, const pattern::PatternSample& plan,
                       const std::array<Eigen::Vector3d, 2>& foot_offsets);
  /// Both filters start again from the next sample.
  void reset(Validity reason = Validity::kReset);

  const Estimate& estimate() const { return estimate_; }
  const InclinationObserver& direction(mpc_stabilizer::Direction d) const {
    return filters_[static_cast<std::size_t>(mpc_stabilizer::direction_index(d))];
  }
  const mpc_stabilizer::ModelInputs& inputs(mpc_stabilizer::Direction d) const {
    return inputs_[static_cast<std::size_t>(mpc_stabilizer::direction_index(d))];
  }
  const ObserverConfig& config() const { return config_; }
  int64_t restarts() const { return restarts_; }  // resets by a tick gap, a tick going back

  /// The T frame of the estimate at a plan sample (header comment).
  static mpc_stabilizer::TFrame frame_of(const pattern::PatternSample& plan);

 private:
  void to_new_frame(const mpc_stabilizer::TFrame& from, const mpc_stabilizer::TFrame& to);

  ObserverConfig config_;
  std::array<InclinationObserver, 2> filters_;
  std::array<mpc_stabilizer::MassSplit, 2> masses_;
  std::array<mpc_stabilizer::ModelInputs, 2> inputs_;
  mpc_stabilizer::TFrame frame_;  // of the last tick
  Estimate estimate_;
  uint64_t last_tick_ = 0;
  bool have_last_ = false;
  int64_t restarts_ = 0;
};

}  // namespace lola::observer
