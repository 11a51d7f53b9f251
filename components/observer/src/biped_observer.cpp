#include "lola/observer/biped_observer.hpp"

#include <cmath>

namespace lola::observer {

namespace mpc = lola::mpc_stabilizer;

namespace {
constexpr std::array<mpc::Direction, 2> kDirections = {mpc::Direction::kSagittal,
                                                       mpc::Direction::kLateral};
}  // namespace

mpc::ModelParameters DirectionModels::defaults(double lever) {
  mpc::ModelParameters p;
  p.body_mass = 56.8;           // M - 2 m_f of config/robot (robot_parameters.hpp)
  p.foot_mass = 1.6;            // below each FTS
  p.body_inertia = 5.0;         // replaced from the robot model by default
  p.contact_stiffness = 3.0e5;  // config/robot/lola.yaml contact: per foot
  p.contact_damping = 4.0e3;
  p.contact_rest_length = 0.0;
  p.stabilization_kp = 825.0;  // the local stabilizer's inclination gains
  p.stabilization_kd = 250.0;
  p.stabilization_lever = lever;
  p.gravity = 9.81;
  return p;
}

BipedObserver::BipedObserver(const ObserverConfig& config)
    : config_(config),
      filters_{InclinationObserver(config.model.sagittal, config.filter, config.tick_s),
               InclinationObserver(config.model.lateral, config.filter, config.tick_s)} {
  const mpc::ModelParameters* p[2] = {&config.model.sagittal, &config.model.lateral};
  for (int d = 0; d < 2; ++d) {
    masses_[static_cast<std::size_t>(d)].total = p[d]->body_mass + 2.0 * p[d]->foot_mass;
    masses_[static_cast<std::size_t>(d)].foot = p[d]->foot_mass;
  }
}

mpc::TFrame BipedObserver::frame_of(const pattern::PatternSample& plan) {
  mpc::TFrame f;
  f.origin = plan.com_position.head<2>();
  f.yaw = 0.5 * (plan.feet[0].yaw + plan.feet[1].yaw);
  return f;
}

void BipedObserver::reset(Validity reason) {
  for (InclinationObserver& f : filters_)
    f.reset(reason);
  have_last_ = false;
  estimate_.valid = false;
  estimate_.validity = {reason, reason};
}

void change_frame(std::array<State, 2>& x, std::array<Covariance, 2>& p, const mpc::TFrame& from,
                  const mpc::TFrame& to) {
  const double dyaw = to.yaw - from.yaw;
  if (dyaw != 0.0) {
    const double c = std::cos(dyaw), s = std::sin(dyaw);
    Eigen::Matrix<double, 10, 10> t = Eigen::Matrix<double, 10, 10>::Identity();
    for (int j : {kPhi, kPhidot, kDisturbance}) {
      t(j, j) = c;
      t(j, 5 + j) = s;
      t(5 + j, j) = -s;
      t(5 + j, 5 + j) = c;
    }
    Eigen::Matrix<double, 10, 1> xj;
    xj << x[0], x[1];
    Eigen::Matrix<double, 10, 10> pj = Eigen::Matrix<double, 10, 10>::Zero();
    pj.topLeftCorner<5, 5>() = p[0];
    pj.bottomRightCorner<5, 5>() = p[1];
    const Eigen::Matrix<double, 10, 1> xn = t * xj;
    const Eigen::Matrix<double, 10, 10> pn = t * pj * t.transpose();
    x[0] = xn.head<5>();
    x[1] = xn.tail<5>();
    p[0] = pn.topLeftCorner<5, 5>();
    p[1] = pn.bottomRightCorner<5, 5>();
  }
  const Eigen::Vector2d shift = to.origin - from.origin;
  for (mpc::Direction d : kDirections) {
    const std::size_t i = static_cast<std::size_t>(mpc::direction_index(d));
    shift_origin(x[i], p[i], to.axis(d).dot(shift));
  }
}

void BipedObserver::to_new_frame(const mpc::TFrame& from, const mpc::TFrame& to) {
  if (filters_[0].initialized() && filters_[1].initialized()) {
    std::array<State, 2> x{filters_[0].state(), filters_[1].state()};
    std::array<Covariance, 2> p{filters_[0].covariance(), filters_[1].covariance()};
    change_frame(x, p, from, to);
    for (std::size_t i = 0; i < 2; ++i)
      filters_[i].set_state(x[i], p[i]);
    return;
  }
  // One filter alone (the other restarts): only its origin shift.
  const Eigen::Vector2d shift = to.origin - from.origin;
  for (mpc::Direction d : kDirections)
    filters_[static_cast<std::size_t>(mpc::direction_index(d))].shift_origin(to.axis(d).dot(shift));
}

const Estimate& BipedObserver::step(const SensorInput& sensors, const pattern::PatternSample& plan,
                                    const std::array<Eigen::Vector3d, 2>& foot_offsets) {
  int ticks = 1;
  if (have_last_) {
    if (sensors.tick == last_tick_) return estimate_;  // a redelivery
    if (sensors.tick < last_tick_ ||
        sensors.tick - last_tick_ > static_cast<uint64_t>(config_.max_gap_ticks)) {
      ++restarts_;
      reset(sensors.tick < last_tick_ ? Validity::kReset : Validity::kInputGap);
    } else {
      ticks = static_cast<int>(sensors.tick - last_tick_);
    }
  }
  const mpc::TFrame frame = frame_of(plan);
  Measurement m[2];
  const double force = sensors.sole_force[0] + sensors.sole_force[1];
  for (mpc::Direction d : kDirections) {
    const std::size_t i = static_cast<std::size_t>(mpc::direction_index(d));
    inputs_[i] = mpc::model_inputs(plan, frame, d, masses_[i], foot_offsets);
    m[i].inclination = mpc::direction_inclination(sensors.inclination, frame, d);
    m[i].rate = mpc::direction_inclination(sensors.inclination_rate, frame, d);
    m[i].normal_force = force;
    m[i].use_inclination = sensors.imu_valid;
    m[i].use_force = sensors.sole_force_valid[0] && sensors.sole_force_valid[1];
  }
  const bool frame_finite = frame.origin.allFinite() && std::isfinite(frame.yaw);
  if (frame_finite) {
    for (InclinationObserver& f : filters_)
      f.predict(ticks);
    if (have_last_) to_new_frame(frame_, frame);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if (!frame_finite)
      filters_[i].reset(Validity::kNonFiniteInput);
    else
      filters_[i].update(m[i], inputs_[i]);  // initializes a filter that is not
    estimate_.validity[i] = filters_[i].validity();
    estimate_.state[i] = filters_[i].state();
    estimate_.covariance[i] = filters_[i].covariance();
  }
  estimate_.tick = sensors.tick;
  estimate_.frame = frame;
  estimate_.valid = filters_[0].valid() && filters_[1].valid();
  frame_ = frame;
  last_tick_ = sensors.tick;
  have_last_ = frame_finite;
  return estimate_;
}

}  // namespace lola::observer
