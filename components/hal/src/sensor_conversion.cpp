#include "lola/hal/sensor_conversion.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>

#include "lola/model/inclination.hpp"
#include "lola/model/kinematics.hpp"

namespace lola::hal {

SensorConverter::SensorConverter(const model::Robot& robot, const SensorCheckConfig& config)
    : robot_(robot), config_(config) {
  const auto& m = robot.model;
  const auto& d = robot.description;
  const model::Frame& imu = m.frames()[d.imu_frame];
  if (imu.body != model::kBaseBody)
    throw std::invalid_argument("the IMU frame '" + imu.name +
                                "' must be on the upper body (the base)");
  R_body_imu_ = imu.placement.rotation();
  // The FTS and the sole are on one foot: their relative pose is fixed. Evaluate it in the
  // nominal posture (exact whatever the posture when both frames share a body).
  model::Data data(m);
  model::forward_kinematics(m, data, Eigen::Isometry3d::Identity(), d.nominal_posture());
  for (model::Side side : model::kSides) {
    X_sole_fts_[side] =
        data.frame_poses[d.sole_frames[side]].inverse() * data.frame_poses[d.fts_frames[side]];
  }
}

bool SensorConverter::fail(const char* format, ...) {
  va_list args;
  va_start(args, format);
  std::vsnprintf(reason_.data(), reason_.size(), format, args);
  va_end(args);
  return false;
}

bool SensorConverter::convert(const DeviceSample& in, SensorSample& out) {
  const auto& joints = robot_.model.joints();
  const int n = robot_.model.joint_count();
  if (in.joint_position.size() != n || in.joint_velocity.size() != n || in.joint_torque.size() != n)
    return fail("%d joint values, the robot has %d", static_cast<int>(in.joint_position.size()), n);
  if (have_last_ && in.tick <= last_tick_)
    return fail("stale tick %llu (last %llu)", static_cast<unsigned long long>(in.tick),
                static_cast<unsigned long long>(last_tick_));
  for (int j = 0; j < n; ++j) {
    const char* name = joints[j].name.c_str();
    const auto& l = joints[j].limits;
    if (!std::isfinite(in.joint_position[j]) || !std::isfinite(in.joint_velocity[j]) ||
        !std::isfinite(in.joint_torque[j]))
      return fail("joint %s: not finite", name);
    if (in.joint_position[j] < l.lower - config_.joint_position_margin ||
        in.joint_position[j] > l.upper + config_.joint_position_margin)
      return fail("joint %s: position %.4f rad outside [%.4f, %.4f]", name, in.joint_position[j],
                  l.lower, l.upper);
    if (std::abs(in.joint_velocity[j]) > config_.joint_velocity_factor * l.velocity)
      return fail("joint %s: velocity %.3f rad/s out of range", name, in.joint_velocity[j]);
  }
  if (!in.imu_orientation_wxyz.allFinite() || !in.imu_angular_velocity.allFinite() ||
      !in.imu_linear_acceleration.allFinite())
    return fail("imu: not finite");
  if (std::abs(in.imu_orientation_wxyz.norm() - 1.0) > config_.quaternion_tolerance)
    return fail("imu: orientation is not a unit quaternion (norm %.4f)",
                in.imu_orientation_wxyz.norm());
  if (in.imu_angular_velocity.cwiseAbs().maxCoeff() > config_.max_angular_velocity)
    return fail("imu: angular velocity out of range");
  if (in.imu_linear_acceleration.cwiseAbs().maxCoeff() > config_.max_acceleration)
    return fail("imu: acceleration out of range");
  for (model::Side side : model::kSides) {
    const char* foot = side == model::kLeft ? "left" : "right";
    if (!in.fts[side].force.allFinite() || !in.fts[side].torque.allFinite())
      return fail("fts %s: not finite", foot);
    if (in.fts[side].force.cwiseAbs().maxCoeff() > config_.max_force)
      return fail("fts %s: force out of range", foot);
    if (in.fts[side].torque.cwiseAbs().maxCoeff() > config_.max_torque)
      return fail("fts %s: torque out of range", foot);
  }

  out.tick = in.tick;
  out.stamp_ns = in.stamp_ns;
  out.joint_position = in.joint_position;
  out.joint_velocity = in.joint_velocity;
  out.joint_torque = in.joint_torque;
  const Eigen::Quaterniond q_world_imu(in.imu_orientation_wxyz[0], in.imu_orientation_wxyz[1],
                                       in.imu_orientation_wxyz[2], in.imu_orientation_wxyz[3]);
  const Eigen::Matrix3d R_world_imu = q_world_imu.normalized().toRotationMatrix();
  const Eigen::Matrix3d R_world_body = R_world_imu * R_body_imu_.transpose();
  out.body_orientation = Eigen::Quaterniond(R_world_body);
  out.body_angular_velocity = R_body_imu_ * in.imu_angular_velocity;
  const Eigen::Vector3d z_body = R_world_body.col(2);
  out.inclination = model::inclination(z_body);
  out.inclination_rate = model::inclination_rate(z_body, R_world_imu * in.imu_angular_velocity);
  out.total_normal_force = 0.0;
  for (model::Side side : model::kSides) {
    const Eigen::Matrix3d& R = X_sole_fts_[side].rotation();
    const Eigen::Vector3d& p = X_sole_fts_[side].translation();
    FootWrench& w = out.sole_wrench[side];
    w.force = R * in.fts[side].force;
    w.torque = R * in.fts[side].torque + p.cross(w.force);
    const double fz = w.force.z();
    contact_[side] =
        contact_[side] ? fz > config_.contact_off_force : fz > config_.contact_on_force;
    out.contact[side] = contact_[side];
    out.total_normal_force += fz;
  }
  last_tick_ = in.tick;
  have_last_ = true;
  reason_[0] = '\0';
  return true;
}

}  // namespace lola::hal
