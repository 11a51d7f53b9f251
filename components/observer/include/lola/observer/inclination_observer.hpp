// The observer of one direction (paper section IV-A, IV-D; DESIGN.md section 5): a discrete
// extended Kalman filter on the 2-DoF prediction model (eq. (5), lola_mpc's PredictionModel)
// with a disturbance state for model errors and external forces.
//
// State x = [z, phi, zdot, phidot, d]:
//   z [m], phi [rad], zdot [m/s], phidot [rad/s]: the prediction model's DoFs (the T frame's
//   vertical translation and inclination, prediction_model.hpp) and their rates;
//   d [N m]: a torque on phi (ModelInputs::external_torque), a random walk.
// Process (the model's explicit Euler step h, as the MPC integrates it):
//   x_{k+1} = x_k + h [zdot, phidot, zddot(x_k, u_k), phiddot(x_k, u_k), 0] + w_k
//   F_k = I + h df/dx (exact: PredictionModel's partials w.r.t. the state and tau_ext)
//   Q = diag(sigma_z^2, sigma_phi^2, sigma_zdot^2, sigma_phidot^2, sigma_d^2) h
//   (sigma_*: random-walk densities per sqrt(s), FilterConfig::process).
// Measurement y = [phi_m, phidot_m, F_m]:
//   phi_m = phi, phidot_m = phidot (the IMU's inclination and rate in this direction);
//   F_m = sum_i [lambda_i(x) - m_f (g + p_z,i'')]   (i = both feet, in contact or not)
// F_m is what the two force/torque sensors measure together: each carries the foot mass m_f
// (ModelParameters::foot_mass: the part of the foot below the sensor) and reads the ground's
// force lambda_i minus that mass's weight and inertia. p_z,i'' = zddot + b_i phiddot + alpha_z,i
// is the foot point's vertical acceleration in the model (prediction_model.cpp's notation,
// qddot from the model at x), so F_m is exact within the model and does not depend on where
// the T frame's origin is. Its Jacobian is analytic: the contact law of prediction_model.hpp
// for the active contacts,
//   d lambda_i / d[z, phi, zdot, phidot] = [-k_c, -k_c b_i - d_c (vb_i - phidot a_i), -d_c, -d_c
//   b_i]
// (a_i = -x_i sin(phi) + zeta_i cos(phi), b_i = -x_i cos(phi) - zeta_i sin(phi),
//  va_i = -xdot_i sin(phi) + zetadot_i cos(phi), vb_i = -xdot_i cos(phi) - zetadot_i sin(phi)),
// and for the inertia term the model's d qddot / d x with d b_i / d phi = -a_i,
// d alpha_z,i / d phi = -alpha_x,i, d alpha_z,i / d phidot = 2 vb_i - 2 phidot a_i.
// The three measurements have independent noise and are applied one after the other as
// scalar updates, all linearized at the predicted state (the same result as one batch EKF
// update: the nonlinear F_m goes first).
//
// Validity: invalid until initialized (from the first measurement) and for settle_s after
// it, after reset(), after a non-finite input (the sample is not used and the filter starts
// again from the next finite one) and after the covariance lost positive definiteness
// (kDiverged: it restarts too). No allocation in any call.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/mpc_stabilizer/prediction_model.hpp"

namespace lola::observer {

using State = Eigen::Matrix<double, 5, 1>;       // [z, phi, zdot, phidot, d]
using Covariance = Eigen::Matrix<double, 5, 5>;  // of State, SI units squared
using StateJacobian = Eigen::Matrix<double, 5, 5>;
using MeasurementRow = Eigen::Matrix<double, 1, 5>;

inline constexpr int kZ = 0, kPhi = 1, kZdot = 2, kPhidot = 3, kDisturbance = 4;

/// Process noise: random-walk densities, Q = sigma^2 h per step.
struct ProcessNoise {
  double z = 1.0e-4;           // [m/sqrt(s)]
  double phi = 1.0e-4;         // [rad/sqrt(s)]: lets phi_m correct the integrated rate
  double zdot = 0.05;          // [m/s/sqrt(s)]: the model's zddot error
  double phidot = 0.2;         // [rad/s/sqrt(s)]: the model's phiddot error beyond d
  double disturbance = 300.0;  // [N m/sqrt(s)]: how fast d follows a push
  template <class V>
  void visit(V& v) {
    const config::Range nonneg{0.0, 1e6};
    v.field("z", z, "[m/sqrt(s)]", nonneg);
    v.field("phi", phi, "[rad/sqrt(s)]", nonneg);
    v.field("zdot", zdot, "[m/s/sqrt(s)]", nonneg);
    v.field("phidot", phidot, "[rad/s/sqrt(s)]", nonneg);
    v.field("disturbance", disturbance, "[N m/sqrt(s)]", nonneg);
  }
};

/// Measurement noise: standard deviations per sample.
struct MeasurementNoise {
  double inclination = 1.0e-3;  // phi_m [rad]
  double rate = 1.0e-3;         // phidot_m [rad/s]
  double force = 10.0;          // F_m [N]: the sensors' noise plus the model's error
  template <class V>
  void visit(V& v) {
    v.field("inclination", inclination, "phi_m [rad]", config::Range{1e-9, 1.0});
    v.field("rate", rate, "phidot_m [rad/s]", config::Range{1e-9, 100.0});
    v.field("force", force, "sum of the sole forces [N]", config::Range{1e-6, 1e5});
  }
};

/// Standard deviations of the state at initialization (the covariance's diagonal).
struct InitialUncertainty {
  double z = 2.0e-3;          // [m]
  double phi = 1.0e-3;        // [rad]
  double zdot = 0.02;         // [m/s]
  double phidot = 1.0e-3;     // [rad/s]
  double disturbance = 20.0;  // [N m]
  template <class V>
  void visit(V& v) {
    const config::Range positive{1e-12, 1e6};
    v.field("z", z, "[m]", positive);
    v.field("phi", phi, "[rad]", positive);
    v.field("zdot", zdot, "[m/s]", positive);
    v.field("phidot", phidot, "[rad/s]", positive);
    v.field("disturbance", disturbance, "[N m]", positive);
  }
};

struct FilterConfig {
  ProcessNoise process_noise;
  MeasurementNoise measurement_noise;
  InitialUncertainty initial_std;
  double settle_s = 0.05;  // invalid for this long after an initialization [s]
  template <class V>
  void visit(V& v) {
    v.section("process_noise", process_noise, "random walks, Q = sigma^2 h");
    v.section("measurement_noise", measurement_noise, "standard deviations");
    v.section("initial_std", initial_std, "state standard deviations at initialization");
    v.field("settle_s", settle_s, "[s]", config::Range{0.0, 10.0});
  }
};

/// Why an estimate is (in)valid.
enum class Validity : uint8_t {
  kValid = 0,
  kUninitialized,   // no measurement yet
  kSettling,        // initialized less than settle_s ago
  kReset,           // reset() was called; starts again from the next measurement
  kNonFiniteInput,  // a measurement or model input was NaN/Inf: not used, starts again
  kDiverged,        // the covariance lost positive definiteness: starts again
  kNoInclination,   // the last sample had no usable IMU (predicted without phi_m, phidot_m)
  kInputGap,        // ticks missing beyond the allowed gap (BipedObserver): starts again
};
const char* validity_name(Validity v);  // "valid", "uninitialized", ...

/// One tick's measurement in this direction.
struct Measurement {
  double inclination = 0.0;     // phi_m [rad]
  double rate = 0.0;            // phidot_m [rad/s]
  double normal_force = 0.0;    // F_m: sum of both soles' vertical forces [N]
  bool use_inclination = true;  // false: the IMU is not valid this tick (phi_m and phidot_m)
  bool use_force = true;        // false: a foot sensor is not valid this tick
};

/// The same state in a T frame whose origin moved by `dx` along the direction's axis:
/// z' = z - dx sin(phi), zdot' = zdot - dx cos(phi) phidot; p through the map's Jacobian.
void shift_origin(State& x, Covariance& p, double dx);

class InclinationObserver {
 public:
  InclinationObserver(const mpc_stabilizer::ModelParameters& model, const FilterConfig& filter,
                      double step_s = 0.001);

  /// One tick: `ticks` (>= 1) Euler steps from the last tick with the inputs stored then,
  /// then the update with this tick's measurement and model inputs `in` (its external_torque
  /// is ignored: d is the state's). The first call, and the first after a reset or an
  /// invalid input, initializes instead. Returns validity().
  Validity step(const Measurement& m, const mpc_stabilizer::ModelInputs& in, int ticks = 1);

  /// The halves of step(), for a caller that transforms the state between them
  /// (BipedObserver: the T frame moves). predict() does nothing before initialization.
  void predict(int ticks = 1);
  Validity update(const Measurement& m, const mpc_stabilizer::ModelInputs& in);

  /// State from one measurement: phi = phi_m, phidot = phidot_m (0 without the IMU), z such
  /// that the model's contact forces give F_m at rest (zdot = 0), d = 0; P from initial_std.
  void initialize(const Measurement& m, const mpc_stabilizer::ModelInputs& in);
  /// Forgets the state: invalid with `reason` until the next measurement initializes it.
  void reset(Validity reason = Validity::kReset);

  /// The T frame's origin moved by `dx` along this direction's axis: the free function
  /// shift_origin() on the state (nothing before initialization).
  void shift_origin(double dx);
  /// Overwrites the state and covariance (the caller keeps them consistent).
  void set_state(const State& x, const Covariance& p) {
    x_ = x;
    p_ = p;
  }

  bool initialized() const { return initialized_; }
  bool valid() const { return validity_ == Validity::kValid; }
  Validity validity() const { return validity_; }
  const State& state() const { return x_; }
  const Covariance& covariance() const { return p_; }
  /// Innovations of the last update [phi_m, phidot_m, F_m] (0 where not used).
  const Eigen::Vector3d& innovation() const { return innovation_; }
  const mpc_stabilizer::PredictionModel& model() const { return model_; }
  const FilterConfig& config() const { return config_; }

  /// The model pieces, public for the tests: the Euler step of x with inputs `in` and its
  /// Jacobian (if `jacobian`), and the force measurement h_F(x) and its row.
  State transition(const State& x, const mpc_stabilizer::ModelInputs& in,
                   StateJacobian* jacobian = nullptr) const;
  double force_measurement(const State& x, const mpc_stabilizer::ModelInputs& in,
                           MeasurementRow* row = nullptr) const;

 private:
  void scalar_update(const MeasurementRow& h, double innovation, double variance);
  bool covariance_ok() const;

  mpc_stabilizer::PredictionModel model_;
  FilterConfig config_;
  double h_;
  int settle_ticks_;
  Covariance q_;  // per step
  State x_ = State::Zero();
  Covariance p_ = Covariance::Zero();
  mpc_stabilizer::ModelInputs inputs_;  // of the last tick, for the next prediction
  Eigen::Vector3d innovation_ = Eigen::Vector3d::Zero();
  bool initialized_ = false;
  int ticks_since_init_ = 0;
  Validity validity_ = Validity::kUninitialized;
};

}  // namespace lola::observer
