#include "lola/hardware_bridge/translators.hpp"

namespace lola::hardware_bridge {

namespace hp = lola::hardware_protocol;

void to_frame(const lola_msgs::msg::DeviceState& m, hp::StateFrame& f) {
  f.header.tick = m.tick();
  f.header.stamp_ns = m.stamp_ns();
  f.joint_position = m.joint_position();
  f.joint_velocity = m.joint_velocity();
  f.joint_torque = m.joint_torque();
  f.joint_status = m.joint_status();
  f.imu_orientation = m.imu_orientation();
  f.imu_angular_velocity = m.imu_angular_velocity();
  f.imu_linear_acceleration = m.imu_linear_acceleration();
  for (std::size_t foot = 0; foot < 2; ++foot) {
    f.foot_wrench[foot].force = m.foot_wrench()[foot].force();
    f.foot_wrench[foot].torque = m.foot_wrench()[foot].torque();
  }
  f.device_status = m.device_status();
  f.commands_missed = m.commands_missed();
}

void to_message(const hp::StateFrame& f, lola_msgs::msg::DeviceState& m) {
  m.tick(f.header.tick);
  m.stamp_ns(f.header.stamp_ns);
  m.joint_position() = f.joint_position;
  m.joint_velocity() = f.joint_velocity;
  m.joint_torque() = f.joint_torque;
  m.joint_status() = f.joint_status;
  m.imu_orientation() = f.imu_orientation;
  m.imu_angular_velocity() = f.imu_angular_velocity;
  m.imu_linear_acceleration() = f.imu_linear_acceleration;
  for (std::size_t foot = 0; foot < 2; ++foot) {
    m.foot_wrench()[foot].force() = f.foot_wrench[foot].force;
    m.foot_wrench()[foot].torque() = f.foot_wrench[foot].torque;
  }
  m.device_status(f.device_status);
  m.commands_missed(f.commands_missed);
}

void to_frame(const lola_msgs::msg::JointCommand& m, hp::CommandFrame& f) {
  f.header.tick = m.tick();
  f.header.stamp_ns = m.stamp_ns();
  f.state_tick = m.state_tick();
  f.bus_sequence = m.sequence_number();
  f.mode = static_cast<hp::CommandMode>(m.mode());
  f.position = m.position();
  f.velocity = m.velocity();
}

void to_message(const hp::CommandFrame& f, lola_msgs::msg::JointCommand& m) {
  m.tick(f.header.tick);
  m.stamp_ns(f.header.stamp_ns);
  m.state_tick(f.state_tick);
  m.sequence_number(f.bus_sequence);
  m.mode(static_cast<uint8_t>(f.mode));
  m.position() = f.position;
  m.velocity() = f.velocity;
}

}  // namespace lola::hardware_bridge
