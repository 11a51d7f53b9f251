#include "lola/device/sensor_state_check.hpp"

#include <cmath>
#include <cstdio>

namespace lola::device {
namespace {

template <class Array>
bool all_finite(const Array& a) {
  for (double v : a)
    if (!std::isfinite(v)) return false;
  return true;
}

template <class Array>
bool all_within(const Array& a, double bound) {
  for (double v : a)
    if (!(std::abs(v) <= bound)) return false;
  return true;
}

}  // namespace

const char* sensor_state_problem(const lola_msgs::msg::SensorState& m) {
  if (!all_finite(m.joint_position()) || !all_finite(m.joint_velocity()) ||
      !all_finite(m.joint_torque()))
    return "a joint value is not finite";
  if (!all_finite(m.inclination()) || !all_finite(m.inclination_rate()) ||
      !all_finite(m.imu_orientation()) || !all_finite(m.imu_angular_velocity()))
    return "an IMU value is not finite";
  for (const auto& w : m.foot_wrench())
    if (!all_finite(w.force()) || !all_finite(w.torque())) return "a foot wrench is not finite";
  if (!std::isfinite(m.total_normal_force())) return "the total normal force is not finite";
  if (!all_within(m.inclination(), M_PI / 2)) return "inclination beyond pi/2";
  if (!all_within(m.inclination_rate(), 50.0)) return "inclination rate beyond 50 rad/s";
  if (!all_within(m.joint_position(), 2 * M_PI)) return "a joint position beyond 2 pi";
  if (!all_within(m.joint_velocity(), 100.0)) return "a joint velocity beyond 100 rad/s";
  double norm2 = 0.0;
  for (double v : m.imu_orientation())
    norm2 += v * v;
  const bool imu_valid = (m.valid() & lola_msgs::msg::SensorState_Constants::VALID_IMU) != 0;
  if (imu_valid && std::abs(std::sqrt(norm2) - 1.0) > 0.01)
    return "the IMU orientation is not a unit quaternion";
  if (m.total_normal_force() < -1e3 || m.total_normal_force() > 1e5)
    return "total normal force outside [-1e3, 1e5] N";
  return nullptr;
}

const SensorsIntake::Result& SensorsIntake::offer(const lola_msgs::msg::SensorState& m) {
  result_ = Result{};
  if (const char* problem = sensor_state_problem(m)) {
    result_.tick = TickSequence::Verdict::kStray;
    result_.refused_by = &invalid_;
    result_.reason = problem;
    return result_;
  }
  result_.tick = ticks_.offer(m.tick());
  if (result_.tick == TickSequence::Verdict::kStray) {
    std::snprintf(stray_reason_.data(), stray_reason_.size(), "the last tick is %llu",
                  static_cast<unsigned long long>(ticks_.last()));
    result_.refused_by = &stray_;
    result_.reason = stray_reason_.data();
  }
  return result_;
}

}  // namespace lola::device
