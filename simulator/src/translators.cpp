#include "translators.hpp"

#include <algorithm>

namespace lola::sim {
namespace {
template <class Array>
void copy(const Eigen::VectorXd& v, Array& a) {
  std::copy(v.data(),
            v.data() + std::min<std::size_t>(a.size(), static_cast<std::size_t>(v.size())),
            a.begin());
}
template <class Array>
void copy3(const Eigen::Vector3d& v, Array& a, std::size_t offset = 0) {
  for (int i = 0; i < 3; ++i)
    a[offset + i] = v[i];
}
}  // namespace

void to_message(const SensorReadings& r, int64_t stamp_ns, uint32_t status,
                uint32_t commands_missed, lola_msgs::msg::DeviceState& m) {
  m.tick(r.tick);
  m.stamp_ns(stamp_ns);
  copy(r.joint_position, m.joint_position());
  copy(r.joint_velocity, m.joint_velocity());
  copy(r.joint_torque, m.joint_torque());
  for (std::size_t j = 0; j < m.joint_status().size(); ++j)
    m.joint_status()[j] =
        (static_cast<Eigen::Index>(j) < r.joint_at_limit.size() && r.joint_at_limit[j])
            ? lola_msgs::msg::DeviceState_Constants::STATUS_LIMIT
            : lola_msgs::msg::DeviceState_Constants::STATUS_OK;
  m.imu_orientation() = {r.imu_orientation.w(), r.imu_orientation.x(), r.imu_orientation.y(),
                         r.imu_orientation.z()};
  copy3(r.imu_angular_velocity, m.imu_angular_velocity());
  copy3(r.imu_linear_acceleration, m.imu_linear_acceleration());
  for (int foot = 0; foot < 2; ++foot) {
    copy3(r.foot_wrench[foot].force, m.foot_wrench()[foot].force());
    copy3(r.foot_wrench[foot].torque, m.foot_wrench()[foot].torque());
  }
  m.device_status(status);
  m.commands_missed(commands_missed);
}

void to_message(const TruthState& t, int64_t stamp_ns, lola_msgs::msg::GroundTruth& m) {
  m.tick(t.tick);
  m.stamp_ns(stamp_ns);
  copy3(t.base_pose.translation(), m.base_position());
  const Eigen::Quaterniond q(t.base_pose.rotation());
  m.base_orientation() = {q.w(), q.x(), q.y(), q.z()};
  copy3(t.base_linear_velocity, m.base_linear_velocity());
  copy3(t.base_angular_velocity, m.base_angular_velocity());
  copy3(t.com, m.com_position());
  copy3(t.com_velocity, m.com_velocity());
  m.inclination() = {t.inclination[0], t.inclination[1]};
  m.inclination_rate() = {t.inclination_rate[0], t.inclination_rate[1]};
  for (int foot = 0; foot < 2; ++foot) {
    copy3(t.sole_position[foot], m.foot_position(), 3 * foot);
    copy3(t.contact_force[foot], m.contact_force(), 3 * foot);
  }
  copy3(t.push_force, m.push_force());
  m.fallen(t.fallen);
}

}  // namespace lola::sim
