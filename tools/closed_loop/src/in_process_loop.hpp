// The glue of a control loop run in one process without the bus (lola_closed_loop and the
// tests that drive the real physics and controllers the same way): a config file's section,
// the simulator's readings as the hal's device sample, the hal's sensors as the local
// stabilizer's input.
#pragma once

#include <cstdint>
#include <string>

#include "lola/config/config.hpp"
#include "lola/hal/sensor_conversion.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::tools {

/// A section of a node's YAML file, loaded into `config` with the file's checks.
template <class T>
void load_section(const std::string& file, const char* section, T& config) {
  const YAML::Node root = config::read_yaml_file(file);
  if (!root[section]) throw config::ConfigError(file, 0, section, "section missing");
  config::load_node(root[section], file, config);
}

/// The simulator's sensor readings of `tick` as the device sends them (1 ms ticks).
inline void to_device_sample(const sim::SensorReadings& r, uint64_t tick, hal::DeviceSample& s) {
  s.tick = tick;
  s.stamp_ns = static_cast<int64_t>(tick) * 1000000;
  s.joint_position = r.joint_position;
  s.joint_velocity = r.joint_velocity;
  s.joint_torque = r.joint_torque;
  s.imu_orientation_wxyz = {r.imu_orientation.w(), r.imu_orientation.x(), r.imu_orientation.y(),
                            r.imu_orientation.z()};
  s.imu_angular_velocity = r.imu_angular_velocity;
  s.imu_linear_acceleration = r.imu_linear_acceleration;
  for (int f = 0; f < 2; ++f) {
    s.fts[f].force = r.foot_wrench[f].force;
    s.fts[f].torque = r.foot_wrench[f].torque;
  }
}

/// The hal's checked sensors as the local stabilizer's input (everything valid).
inline void to_sensor_input(const hal::SensorSample& s, local_stabilizer_ik::SensorInput& in) {
  in.joint_position = s.joint_position;
  in.inclination = s.inclination;
  in.inclination_rate = s.inclination_rate;
  in.inclination_valid = true;
  in.body_orientation = s.body_orientation;
  in.body_orientation_valid = true;
  for (int f = 0; f < 2; ++f) {
    in.sole_wrench[f].force = s.sole_wrench[f].force;
    in.sole_wrench[f].torque = s.sole_wrench[f].torque;
    in.sole_wrench_valid[f] = true;
    in.contact[f] = s.contact[f];
  }
}

}  // namespace lola::tools
