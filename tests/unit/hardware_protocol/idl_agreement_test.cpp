// The frames carry every field of the DDS device topics, with the same sizes and constants
// (idl/lola_msgs/msg/DeviceState.idl, JointCommand.idl, RobotConstants.idl).
#include <gtest/gtest.h>
#include <lola_msgs/msg/DeviceState.h>
#include <lola_msgs/msg/JointCommand.h>
#include <lola_msgs/msg/RobotConstants.h>

#include <type_traits>

#include "lola/hardware_protocol/frames.hpp"

namespace lola::hardware_protocol {
namespace {

namespace msg = lola_msgs::msg;
template <class T>
using Bare = std::remove_cv_t<std::remove_reference_t<T>>;
template <class Getter>
constexpr std::size_t extent() {
  return std::tuple_size<Bare<Getter>>::value;
}

static_assert(kJointCount == msg::RobotConstants_Constants::JOINT_COUNT);
static_assert(static_cast<uint8_t>(CommandMode::kPosition) ==
              msg::JointCommand_Constants::MODE_POSITION);
static_assert(static_cast<uint8_t>(CommandMode::kHold) == msg::JointCommand_Constants::MODE_HOLD);
static_assert(static_cast<uint8_t>(CommandMode::kDamp) == msg::JointCommand_Constants::MODE_DAMP);

TEST(IdlAgreement, DeviceStateFieldsHaveTheirPlace) {
  msg::DeviceState m;
  StateFrame f;
  static_assert(std::is_same_v<decltype(f.header.tick), Bare<decltype(m.tick())>>);
  static_assert(std::is_same_v<decltype(f.header.stamp_ns), Bare<decltype(m.stamp_ns())>>);
  static_assert(std::is_same_v<decltype(f.joint_position), Bare<decltype(m.joint_position())>>);
  static_assert(std::is_same_v<decltype(f.joint_velocity), Bare<decltype(m.joint_velocity())>>);
  static_assert(std::is_same_v<decltype(f.joint_torque), Bare<decltype(m.joint_torque())>>);
  static_assert(std::is_same_v<decltype(f.joint_status), Bare<decltype(m.joint_status())>>);
  static_assert(std::is_same_v<decltype(f.imu_orientation), Bare<decltype(m.imu_orientation())>>);
  static_assert(
      std::is_same_v<decltype(f.imu_angular_velocity), Bare<decltype(m.imu_angular_velocity())>>);
  static_assert(std::is_same_v<decltype(f.imu_linear_acceleration),
                               Bare<decltype(m.imu_linear_acceleration())>>);
  static_assert(extent<decltype(m.foot_wrench())>() == f.foot_wrench.size());
  static_assert(
      std::is_same_v<decltype(f.foot_wrench[0].force), Bare<decltype(m.foot_wrench()[0].force())>>);
  static_assert(std::is_same_v<decltype(f.foot_wrench[0].torque),
                               Bare<decltype(m.foot_wrench()[0].torque())>>);
  static_assert(std::is_same_v<decltype(f.device_status), Bare<decltype(m.device_status())>>);
  static_assert(std::is_same_v<decltype(f.commands_missed), Bare<decltype(m.commands_missed())>>);
  SUCCEED();
}

TEST(IdlAgreement, JointCommandFieldsHaveTheirPlace) {
  msg::JointCommand m;
  CommandFrame f;
  static_assert(std::is_same_v<decltype(f.header.tick), Bare<decltype(m.tick())>>);
  static_assert(std::is_same_v<decltype(f.header.stamp_ns), Bare<decltype(m.stamp_ns())>>);
  static_assert(std::is_same_v<decltype(f.state_tick), Bare<decltype(m.state_tick())>>);
  static_assert(std::is_same_v<decltype(f.bus_sequence), Bare<decltype(m.sequence_number())>>);
  static_assert(std::is_same_v<std::underlying_type_t<CommandMode>, Bare<decltype(m.mode())>>);
  static_assert(std::is_same_v<decltype(f.position), Bare<decltype(m.position())>>);
  static_assert(std::is_same_v<decltype(f.velocity), Bare<decltype(m.velocity())>>);
  SUCCEED();
}

}  // namespace
}  // namespace lola::hardware_protocol
