#include "sensors.hpp"

namespace lola::sim {

Eigen::Vector3d specific_force(const Eigen::Matrix3d& imu_rotation,
                               const Eigen::Vector3d& acceleration,
                               const Eigen::Vector3d& gravity) {
  return imu_rotation.transpose() * (acceleration - gravity);
}

Wrench force_torque_reading(const BelowSensorBalance& below, const Eigen::Vector3d& gravity,
                            const Eigen::Isometry3d& sensor_pose) {
  const Eigen::Vector3d weight = below.mass * gravity;
  const Eigen::Vector3d force = below.external_force + weight - below.momentum_rate;
  const Eigen::Vector3d moment_at_origin =
      below.external_moment + below.com.cross(weight) - below.angular_momentum_rate;
  const Eigen::Vector3d moment_at_sensor =
      moment_at_origin - sensor_pose.translation().cross(force);
  const Eigen::Matrix3d world_to_sensor = sensor_pose.linear().transpose();
  Wrench wrench;
  wrench.force = world_to_sensor * force;
  wrench.torque = world_to_sensor * moment_at_sensor;
  return wrench;
}

SensorNoiseModel::SensorNoiseModel(const model::SensorNoise& noise, uint64_t seed, bool enabled)
    : noise_(noise), seed_(seed), enabled_(enabled), generator_(seed) {}

void SensorNoiseModel::reseed() {
  generator_.seed(seed_);
  normal_.reset();
}

void SensorNoiseModel::apply(SensorReadings& r) {
  if (!enabled_) return;
  const model::JointSensorNoise& joints = noise_.joints;
  for (Eigen::Index j = 0; j < r.joint_position.size(); ++j) {
    r.joint_position[j] += gaussian(joints.position_std);
    r.joint_velocity[j] += gaussian(joints.velocity_std);
    r.joint_torque[j] += gaussian(joints.torque_std);
  }

  const model::ImuNoise& imu = noise_.imu;
  // Orientation error: a small rotation of the IMU frame, as a rotation vector in that frame.
  const Eigen::Vector3d tilt = gaussian3(imu.orientation_std);
  const double angle = tilt.norm();
  if (angle > 0.0)
    r.imu_orientation =
        (r.imu_orientation * Eigen::Quaterniond(Eigen::AngleAxisd(angle, tilt / angle)))
            .normalized();
  r.imu_angular_velocity +=
      imu.angular_velocity_bias.vector() + gaussian3(imu.angular_velocity_std);
  r.imu_linear_acceleration +=
      imu.linear_acceleration_bias.vector() + gaussian3(imu.linear_acceleration_std);

  const model::ForceTorqueNoise& fts = noise_.fts;
  for (Wrench& wrench : r.foot_wrench) {
    wrench.force += fts.force_bias.vector() + gaussian3(fts.force_std);
    wrench.torque += fts.torque_bias.vector() + gaussian3(fts.torque_std);
  }
}

}  // namespace lola::sim
