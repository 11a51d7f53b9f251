#include "lola/local_stabilizer_ik/pattern_targets.hpp"

namespace lola::local_stabilizer_ik {

Eigen::Quaterniond rpy_to_quaternion(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d rpy_rates_to_angular_velocity(const Eigen::Vector3d& rpy,
                                              const Eigen::Vector3d& rpy_rate) {
  // w = rate_yaw e_z + Rz(yaw) (rate_pitch e_y + Ry(pitch) rate_roll e_x).
  const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
  const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
  const Eigen::Vector3d roll_axis(cy * cp, sy * cp, -sp);  // Rz Ry e_x
  const Eigen::Vector3d pitch_axis(-sy, cy, 0.0);          // Rz e_y
  return rpy_rate.x() * roll_axis + rpy_rate.y() * pitch_axis +
         rpy_rate.z() * Eigen::Vector3d::UnitZ();
}

void to_task_targets(const pattern::PatternSample& sample, TaskTargets& targets) {
  targets.com_position = sample.com_position;
  targets.com_velocity = sample.com_velocity;
  targets.com_acceleration = sample.com_acceleration;
  targets.upper_body_orientation = rpy_to_quaternion(sample.body_rpy);
  targets.upper_body_angular_velocity =
      rpy_rates_to_angular_velocity(sample.body_rpy, sample.body_rpy_rate);
  for (int side = 0; side < 2; ++side) {
    const pattern::FootSample& in = sample.feet[side];
    FootTarget& out = targets.feet[side];
    out.position = in.position;
    out.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(in.yaw, Eigen::Vector3d::UnitZ()));
    out.linear_velocity = in.velocity;
    out.angular_velocity = Eigen::Vector3d(0.0, 0.0, in.yaw_rate);
    targets.toe_angle[side] = in.toe_angle;
    targets.toe_rate[side] = in.toe_rate;
    targets.contact[side] = in.contact == pattern::Contact::kStance;
  }
}

}  // namespace lola::local_stabilizer_ik
