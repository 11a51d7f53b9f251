#include "lola/observer/inclination_observer.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace lola::observer {

namespace mpc = lola::mpc_stabilizer;

const char* validity_name(Validity v) {
  switch (v) {
    case Validity::kValid:
      return "valid";
    case Validity::kUninitialized:
      return "uninitialized";
    case Validity::kSettling:
      return "settling";
    case Validity::kReset:
      return "reset";
    case Validity::kNonFiniteInput:
      return "non-finite input";
    case Validity::kDiverged:
      return "diverged";
    case Validity::kNoInclination:
      return "no inclination measurement";
    case Validity::kInputGap:
      return "input gap";
  }
  return "?";
}

namespace {

bool finite(const mpc::MassMotion& m) {
  return std::isfinite(m.x) && std::isfinite(m.xd) && std::isfinite(m.xdd) &&
         std::isfinite(m.zeta) && std::isfinite(m.zetad) && std::isfinite(m.zetadd);
}

bool finite(const Measurement& m, const mpc::ModelInputs& in) {
  if (m.use_inclination && !(std::isfinite(m.inclination) && std::isfinite(m.rate))) return false;
  if (m.use_force && !std::isfinite(m.normal_force)) return false;
  return finite(in.body) && finite(in.feet[0]) && finite(in.feet[1]);
}

}  // namespace

InclinationObserver::InclinationObserver(const mpc::ModelParameters& model,
                                         const FilterConfig& filter, double step_s)
    : model_(model), config_(filter), h_(step_s) {
  if (!(step_s > 0.0)) throw std::invalid_argument("InclinationObserver: step_s must be > 0");
  settle_ticks_ = static_cast<int>(std::ceil(filter.settle_s / step_s - 1e-9));
  const ProcessNoise& w = filter.process_noise;
  q_.setZero();
  q_(kZ, kZ) = w.z * w.z * h_;
  q_(kPhi, kPhi) = w.phi * w.phi * h_;
  q_(kZdot, kZdot) = w.zdot * w.zdot * h_;
  q_(kPhidot, kPhidot) = w.phidot * w.phidot * h_;
  q_(kDisturbance, kDisturbance) = w.disturbance * w.disturbance * h_;
}

State InclinationObserver::transition(const State& x, const mpc::ModelInputs& in,
                                      StateJacobian* jacobian) const {
  mpc::ModelInputs u = in;
  u.external_torque = x[kDisturbance];
  const Eigen::Vector4d s = x.head<4>();
  State next = x;
  Eigen::Vector2d qdd;
  if (jacobian) {
    mpc::ModelPartials d;
    qdd = model_.acceleration(s, u, d);
    StateJacobian& f = *jacobian;
    f.setIdentity();
    f(kZ, kZdot) = h_;
    f(kPhi, kPhidot) = h_;
    f.block<2, 4>(kZdot, 0) += h_ * d.state;
    f.block<2, 1>(kZdot, kDisturbance) = h_ * d.torque;
  } else {
    qdd = model_.acceleration(s, u);
  }
  next[kZ] += h_ * x[kZdot];
  next[kPhi] += h_ * x[kPhidot];
  next[kZdot] += h_ * qdd[0];
  next[kPhidot] += h_ * qdd[1];
  return next;
}

double InclinationObserver::force_measurement(const State& x, const mpc::ModelInputs& in,
                                              MeasurementRow* row) const {
  const mpc::ModelParameters& p = model_.parameters();
  mpc::ModelInputs u = in;
  u.external_torque = x[kDisturbance];
  const Eigen::Vector4d s = x.head<4>();
  mpc::ContactState contacts;
  mpc::ModelPartials d;
  const Eigen::Vector2d qdd = model_.acceleration(s, u, d, &contacts);
  const double c = std::cos(x[kPhi]), sn = std::sin(x[kPhi]), w = x[kPhidot];
  const double k = p.contact_stiffness, dc = p.contact_damping, mf = p.foot_mass;
  double force = 0.0;
  if (row) row->setZero();
  for (int i = 0; i < 2; ++i) {
    const mpc::MassMotion& f = in.feet[static_cast<std::size_t>(i)];
    const double a = -f.x * sn + f.zeta * c, b = -f.x * c - f.zeta * sn;
    const double va = -f.xd * sn + f.zetad * c, vb = -f.xd * c - f.zetad * sn;
    const double ax = f.xdd * c + f.zetadd * sn + 2.0 * w * va + w * w * b;
    const double az = -f.xdd * sn + f.zetadd * c + 2.0 * w * vb - w * w * a;
    // The foot mass's vertical acceleration p_z'' = zddot + b phiddot + alpha_z.
    force -= mf * (p.gravity + qdd[0] + b * qdd[1] + az);
    if (row) {
      row->head<4>() -= mf * (d.state.row(0) + b * d.state.row(1));
      (*row)(kDisturbance) -= mf * (d.torque[0] + b * d.torque[1]);
      (*row)(kPhi) -= mf * (-a * qdd[1] - ax);  // d b / d phi = -a, d alpha_z / d phi = -alpha_x
      (*row)(kPhidot) -= mf * (2.0 * vb - 2.0 * w * a);  // d alpha_z / d phidot
    }
    if (!contacts.active[static_cast<std::size_t>(i)]) continue;
    force += contacts.force[static_cast<std::size_t>(i)];
    if (row) {
      (*row)(kZ) += -k;
      (*row)(kPhi) += -k * b - dc * (vb - w * a);
      (*row)(kZdot) += -dc;
      (*row)(kPhidot) += -dc * b;
    }
  }
  return force;
}

void InclinationObserver::initialize(const Measurement& m, const mpc::ModelInputs& in) {
  if (!m.use_inclination) {  // phi is not observable without the IMU: wait for it
    initialized_ = false;
    validity_ = Validity::kNoInclination;
    return;
  }
  const mpc::ModelParameters& p = model_.parameters();
  const double phi = m.inclination, w = m.rate;
  const double c = std::cos(phi), sn = std::sin(phi);
  // The contact forces at rest (zdot = 0) are sum_i max(0, -k (z - z_i*)) with z_i* the height
  // where foot i's force vanishes: piecewise linear in z, solved in closed form for the force
  // the sensors' reading implies (their masses at their planned accelerations, zddot = 0).
  double root[2];
  for (int i = 0; i < 2; ++i) {
    const mpc::MassMotion& f = in.feet[static_cast<std::size_t>(i)];
    const double a = -f.x * sn + f.zeta * c, b = -f.x * c - f.zeta * sn;
    const double va = -f.xd * sn + f.zetad * c;
    root[i] = p.contact_rest_length - a - p.contact_damping * (va + w * b) / p.contact_stiffness;
  }
  const double hi = std::max(root[0], root[1]), lo = std::min(root[0], root[1]);
  double target = 0.0;
  if (m.use_force) {  // the feet at rest in the frame: p_z'' = alpha_z (zddot = phiddot = 0)
    target = m.normal_force;
    for (const mpc::MassMotion& f : in.feet) {
      const double a = -f.x * sn + f.zeta * c, vb = -f.xd * c - f.zetad * sn;
      const double az = -f.xdd * sn + f.zetadd * c + 2.0 * w * vb - w * w * a;
      target += p.foot_mass * (p.gravity + az);
    }
  } else {
    target = model_.total_mass() * (p.gravity + in.body.zetadd);  // carried, on average
  }
  const double k = p.contact_stiffness;
  double z = hi;
  if (target > k * (hi - lo))
    z = 0.5 * (hi + lo - target / k);
  else if (target > 0.0)
    z = hi - target / k;
  x_ << z, phi, 0.0, w, 0.0;
  const InitialUncertainty& s = config_.initial_std;
  p_.setZero();
  p_(kZ, kZ) = s.z * s.z;
  p_(kPhi, kPhi) = s.phi * s.phi;
  p_(kZdot, kZdot) = s.zdot * s.zdot;
  p_(kPhidot, kPhidot) = s.phidot * s.phidot;
  p_(kDisturbance, kDisturbance) = s.disturbance * s.disturbance;
  inputs_ = in;
  innovation_.setZero();
  initialized_ = true;
  ticks_since_init_ = 0;
  validity_ = settle_ticks_ > 0 ? Validity::kSettling : Validity::kValid;
}

void InclinationObserver::reset(Validity reason) {
  initialized_ = false;
  validity_ = reason;
  ticks_since_init_ = 0;
  innovation_.setZero();
}

Validity InclinationObserver::step(const Measurement& m, const mpc::ModelInputs& in, int ticks) {
  if (!finite(m, in)) {
    reset(Validity::kNonFiniteInput);
    return validity_;
  }
  if (!initialized_) {
    initialize(m, in);
    return validity_;
  }
  predict(ticks);
  return update(m, in);
}

void InclinationObserver::predict(int ticks) {
  if (!initialized_) return;
  StateJacobian f;
  for (int k = 0; k < ticks; ++k) {
    x_ = transition(x_, inputs_, &f);
    p_ = f * p_ * f.transpose() + q_;
  }
  ticks_since_init_ += ticks;
}

void InclinationObserver::scalar_update(const MeasurementRow& h, double innovation,
                                        double variance) {
  const Eigen::Matrix<double, 5, 1> ph = p_ * h.transpose();
  const double s = h.dot(ph) + variance;
  const Eigen::Matrix<double, 5, 1> gain = ph / s;
  x_ += gain * innovation;
  p_ -= gain * ph.transpose();
  p_ = 0.5 * (p_ + p_.transpose()).eval();
}

Validity InclinationObserver::update(const Measurement& m, const mpc::ModelInputs& in) {
  if (!finite(m, in)) {
    reset(Validity::kNonFiniteInput);
    return validity_;
  }
  if (!initialized_) {
    initialize(m, in);
    return validity_;
  }
  const MeasurementNoise& r = config_.measurement_noise;
  innovation_.setZero();
  // The nonlinear force first, at the predicted state; the linear ones after it.
  if (m.use_force) {
    MeasurementRow row;
    const double predicted = force_measurement(x_, in, &row);
    innovation_[2] = m.normal_force - predicted;
    scalar_update(row, innovation_[2], r.force * r.force);
  }
  if (m.use_inclination) {
    MeasurementRow row = MeasurementRow::Zero();
    row(kPhi) = 1.0;
    innovation_[0] = m.inclination - x_[kPhi];
    scalar_update(row, innovation_[0], r.inclination * r.inclination);
    row(kPhi) = 0.0;
    row(kPhidot) = 1.0;
    innovation_[1] = m.rate - x_[kPhidot];
    scalar_update(row, innovation_[1], r.rate * r.rate);
  }
  inputs_ = in;
  if (!x_.allFinite() || !covariance_ok()) {
    reset(Validity::kDiverged);
    return validity_;
  }
  if (!m.use_inclination)
    validity_ = Validity::kNoInclination;
  else
    validity_ = ticks_since_init_ >= settle_ticks_ ? Validity::kValid : Validity::kSettling;
  return validity_;
}

bool InclinationObserver::covariance_ok() const {
  if (!p_.allFinite()) return false;
  Eigen::LLT<Covariance> llt(p_);
  return llt.info() == Eigen::Success;
}

void shift_origin(State& x, Covariance& p, double dx) {
  if (dx == 0.0) return;
  const double c = std::cos(x[kPhi]), s = std::sin(x[kPhi]), w = x[kPhidot];
  StateJacobian j = StateJacobian::Identity();
  j(kZ, kPhi) = -dx * c;
  j(kZdot, kPhi) = dx * s * w;
  j(kZdot, kPhidot) = -dx * c;
  x[kZ] -= dx * s;
  x[kZdot] -= dx * c * w;
  p = j * p * j.transpose();
}

void InclinationObserver::shift_origin(double dx) {
  if (initialized_) observer::shift_origin(x_, p_, dx);
}

}  // namespace lola::observer
