// Upper-body inclination w.r.t. gravity: the one definition the simulator's truth, the hal's
// measurement phi_m, the observer and the stabilizers share.
//
// From the upper body's z axis in the world, z_B = R_WB e_z:
//   inclination = [atan2(-z_B.y, z_B.z), atan2(z_B.x, z_B.z)]   [about world x, about world y]
// A rotation by phi about world x alone gives [phi, 0], about world y alone [0, phi]; the yaw
// does not enter. Its rate follows from zdot_B = w x z_B (w: angular velocity, world axes).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace lola::model {

inline Eigen::Vector2d inclination(const Eigen::Vector3d& z_axis) {
  return {std::atan2(-z_axis.y(), z_axis.z()), std::atan2(z_axis.x(), z_axis.z())};
}

/// d/dt inclination(z) for zdot = w x z [rad/s]. The denominators vanish only with z
/// horizontal along y (x), where the angle about x (y) is undefined: its rate is then 0.
inline Eigen::Vector2d inclination_rate(const Eigen::Vector3d& z_axis,
                                        const Eigen::Vector3d& angular_velocity) {
  const Eigen::Vector3d zd = angular_velocity.cross(z_axis);
  const double yz = z_axis.y() * z_axis.y() + z_axis.z() * z_axis.z();
  const double xz = z_axis.x() * z_axis.x() + z_axis.z() * z_axis.z();
  return {yz > 1e-12 ? (-zd.y() * z_axis.z() + z_axis.y() * zd.z()) / yz : 0.0,
          xz > 1e-12 ? (zd.x() * z_axis.z() - z_axis.x() * zd.z()) / xz : 0.0};
}

/// The lean of `inclination` ([about x, about y]) along the horizontal unit vector `axis`
/// (world xy): positive when the top of the upper body leans towards +axis. A rotation by
/// phi about world x leans it towards -y, one about world y towards +x.
inline double lean_along(const Eigen::Vector2d& inclination, const Eigen::Vector2d& axis) {
  return axis.dot(Eigen::Vector2d(inclination[1], -inclination[0]));
}

/// The inverse for a heading frame: the inclination [about x, about y] of a lean `forward`
/// along the heading `yaw` and `left` of it [rad].
inline Eigen::Vector2d inclination_of_lean(double forward, double left, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {-(forward * s + left * c), forward * c - left * s};
}

}  // namespace lola::model
