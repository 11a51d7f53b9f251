// The hal's input side: checks one raw device sample and turns it into calibrated sensor
// values (lola_msgs SensorState content). A sample is used only if every check passes:
//   - fresh: its tick is newer than the last accepted one;
//   - finite: every value;
//   - in range: joint positions within the limits + margin, joint velocities within
//     factor x limit, |gyro|, |accelerometer|, |force|, |torque| below physical bounds, the
//     orientation a unit quaternion (within a tolerance).
// Conversion: inclination phi_m and its rate from the IMU orientation (lola/model/inclination.hpp),
// angular rate in the upper-body frame, each FTS wrench moved to its sole frame (origin at the
// sole centre, z up), contact flags from the sole's vertical force with hysteresis.
// No DDS, no allocation per sample.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::hal {

struct SensorCheckConfig {
  double joint_position_margin = 0.1;  // accepted beyond a joint's range [rad]
  double joint_velocity_factor = 2.0;  // accepted up to this x the speed limit [-]
  double max_angular_velocity = 35.0;  // gyro range [rad/s]
  double max_acceleration = 160.0;     // accelerometer range [m/s^2] (16 g)
  double max_force = 6000.0;           // FTS force range per axis [N] (10 x the weight)
  double max_torque = 600.0;           // FTS torque range per axis [N m]
  double quaternion_tolerance = 0.01;  // | |q| - 1 | accepted [-]
  double contact_on_force = 60.0;      // sole normal force that makes contact [N] (10% of m g)
  double contact_off_force = 30.0;     // ... and that ends it (hysteresis) [N]
  template <class V>
  void visit(V& v) {
    v.field("joint_position_margin", joint_position_margin, "[rad]", config::Range{0.0, 1.0});
    v.field("joint_velocity_factor", joint_velocity_factor, "x speed limit",
            config::Range{1.0, 10.0});
    v.field("max_angular_velocity", max_angular_velocity, "[rad/s]", config::Range{1.0, 1000.0});
    v.field("max_acceleration", max_acceleration, "[m/s^2]", config::Range{10.0, 10000.0});
    v.field("max_force", max_force, "[N]", config::Range{100.0, 1e6});
    v.field("max_torque", max_torque, "[N m]", config::Range{10.0, 1e5});
    v.field("quaternion_tolerance", quaternion_tolerance, "[-]", config::Range{1e-6, 0.5});
    v.field("contact_on_force", contact_on_force, "[N]", config::Range{0.0, 5000.0});
    v.field("contact_off_force", contact_off_force, "[N], <= contact_on_force",
            config::Range{0.0, 5000.0});
  }
};

struct FootWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // [N m]
};

/// A raw device sample (DeviceState content), Model joint order.
struct DeviceSample {
  uint64_t tick = 0;
  int64_t stamp_ns = 0;
  Eigen::VectorXd joint_position, joint_velocity, joint_torque;
  Eigen::Vector4d imu_orientation_wxyz = Eigen::Vector4d(1, 0, 0, 0);  // IMU frame in world
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();      // IMU frame [rad/s]
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();   // IMU frame [m/s^2]
  std::array<FootWrench, 2> fts;                                       // sensor frames
};

/// Calibrated sensor values (SensorState content).
struct SensorSample {
  uint64_t tick = 0;
  int64_t stamp_ns = 0;
  Eigen::VectorXd joint_position, joint_velocity, joint_torque;
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();       // phi_m [about x, about y] [rad]
  Eigen::Vector2d inclination_rate = Eigen::Vector2d::Zero();  // [rad/s]
  Eigen::Quaterniond body_orientation = Eigen::Quaterniond::Identity();  // upper body in world
  Eigen::Vector3d body_angular_velocity = Eigen::Vector3d::Zero();       // upper body frame [rad/s]
  std::array<FootWrench, 2> sole_wrench;  // in each sole frame [kLeft, kRight]
  std::array<bool, 2> contact{false, false};
  double total_normal_force = 0.0;  // [N]
};

class SensorConverter {
 public:
  SensorConverter(const model::Robot& robot, const SensorCheckConfig& config);

  /// Checks `in`; on success fills `out` and returns true. On failure returns false, `out`
  /// untouched, and reason() names the first problem.
  bool convert(const DeviceSample& in, SensorSample& out);
  const char* reason() const { return reason_.data(); }
  /// Back to "no sample seen" (a device restart resets its tick).
  void reset() { have_last_ = false; }

 private:
  bool fail(const char* format, ...);

  const model::Robot& robot_;
  SensorCheckConfig config_;
  Eigen::Matrix3d R_body_imu_;                   // IMU frame orientation in the upper body
  std::array<Eigen::Isometry3d, 2> X_sole_fts_;  // FTS frame in the sole frame (same foot body)
  std::array<bool, 2> contact_{false, false};
  uint64_t last_tick_ = 0;
  bool have_last_ = false;
  std::array<char, 160> reason_{};
};

}  // namespace lola::hal
