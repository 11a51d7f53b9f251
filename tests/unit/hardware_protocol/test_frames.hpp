// Frames with every field set to a distinct, non-trivial value (negative numbers, fractions,
// large magnitudes, all bits of the integer fields in use), for the hardware_protocol tests.
#pragma once

#include <cstdint>
#include <random>

#include "lola/hardware_protocol/frames.hpp"

namespace lola::hardware_protocol::test {

/// A state frame whose every field differs from its default and from every other field.
inline StateFrame sample_state(uint32_t salt = 0) {
  StateFrame f;
  f.header.session = 0xA5C3F00Du ^ salt;
  f.header.sequence = 0xFFFFFFFEu - salt;
  f.header.tick = 0x0123456789ABCDEFull + salt;
  f.header.stamp_ns = -1234567890123456789ll + salt;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double s = static_cast<double>(j) + 0.001 * salt;
    f.joint_position[j] = -1.5 + 0.125 * s;
    f.joint_velocity[j] = 3.25e-3 * s - 0.5;
    f.joint_torque[j] = -250.0 + 21.75 * s;
    f.motor_current[j] = 1e-9 * (s + 1) - 7.0;
    f.joint_status[j] = 0x80000001u ^ (static_cast<uint32_t>(j) << 8) ^ salt;
  }
  f.imu_orientation = {0.9238795325112867, -0.3826834323650898 + 1e-6 * salt, 1e-17, -2.5e-3};
  f.imu_angular_velocity = {-0.25, 0.5, -1e-300};
  f.imu_linear_acceleration = {0.1, -9.80665, 1e300};
  f.foot_wrench[0].force = {-12.5, 3.75, 812.0625};
  f.foot_wrench[0].torque = {-0.0, 1.5e-3, -4.25};
  f.foot_wrench[1].force = {7.0, -3.0, 1.0 / 3.0};
  f.foot_wrench[1].torque = {-2.0, 0.75, 123.456};
  f.device_status = 0x10u | 0x4u | (salt << 16);
  f.commands_missed = 0xFFFFFFF0u + (salt & 0xF);
  f.command_echo_session = 0xDEADBEEFu;
  f.command_echo_sequence = 0x7FFFFFFFu + salt;
  f.command_echo_delay_ns = 987654321u;
  f.link = {1000001u, 2, 3, 4, 5, 6, 7, 0xFFFFFFFFu};
  return f;
}

/// A command frame whose every field differs from its default.
inline CommandFrame sample_command(uint32_t salt = 0) {
  CommandFrame f;
  f.header.session = 0x13579BDFu + salt;
  f.header.sequence = 0x80000000u + salt;
  f.header.tick = 0xFEDCBA9876543210ull - salt;
  f.header.stamp_ns = 987654321012345678ll - salt;
  f.state_tick = f.header.tick - 1;
  f.bus_sequence = 0xCAFEBABEu ^ salt;
  f.mode = CommandMode::kDamp;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const double s = static_cast<double>(j) + 0.001 * salt;
    f.position[j] = 0.0625 * s - 0.75;
    f.velocity[j] = -1e-4 * s * s + 0.2;
  }
  f.position[3] = -0.0;
  f.velocity[5] = 5e-324;  // a subnormal survives the trip
  return f;
}

/// A state frame of random finite values (for the robustness test's pool).
inline StateFrame random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  StateFrame f;
  f.header = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng()), rng(),
              static_cast<int64_t>(rng())};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    f.joint_position[j] = value(rng);
    f.joint_velocity[j] = value(rng);
    f.joint_torque[j] = value(rng);
    f.motor_current[j] = value(rng);
    f.joint_status[j] = static_cast<uint32_t>(rng());
  }
  for (double& v : f.imu_orientation)
    v = value(rng);
  for (double& v : f.imu_angular_velocity)
    v = value(rng);
  for (double& v : f.imu_linear_acceleration)
    v = value(rng);
  for (Wrench& w : f.foot_wrench) {
    for (double& v : w.force)
      v = value(rng);
    for (double& v : w.torque)
      v = value(rng);
  }
  f.device_status = static_cast<uint32_t>(rng());
  f.commands_missed = static_cast<uint32_t>(rng());
  f.command_echo_session = static_cast<uint32_t>(rng());
  f.command_echo_sequence = static_cast<uint32_t>(rng());
  f.command_echo_delay_ns = static_cast<uint32_t>(rng());
  f.link.commands_accepted = static_cast<uint32_t>(rng());
  f.link.commands_corrupted = static_cast<uint32_t>(rng());
  return f;
}

inline CommandFrame random_command(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-10.0, 10.0);
  CommandFrame f;
  f.header = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng()), rng(),
              static_cast<int64_t>(rng())};
  f.state_tick = rng();
  f.bus_sequence = static_cast<uint32_t>(rng());
  f.mode = static_cast<CommandMode>(rng() % 3);
  for (double& v : f.position)
    v = value(rng);
  for (double& v : f.velocity)
    v = value(rng);
  return f;
}

}  // namespace lola::hardware_protocol::test
