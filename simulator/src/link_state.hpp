// The state of one rigid body of the simulated robot, in the world frame, as the physics core
// passes it between the multibody (which owns it) and the force models (contacts, pushes,
// sensors). Shared vocabulary without Bullet types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lola::sim {

/// One body at one instant. Its "link frame" L is Bullet's body frame: origin at the centre of
/// mass, axes along the principal axes of inertia (multibody.hpp explains why).
struct LinkState {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();               // L origin, world [m]
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();      // R_WL
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // world [rad/s]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();      // world [m/s]

  /// World position of a point given in the link frame [m].
  Eigen::Vector3d point(const Eigen::Vector3d& p_link) const { return com + rotation * p_link; }
  /// World velocity of the body's material point at world position p [m/s].
  Eigen::Vector3d velocity_at(const Eigen::Vector3d& p) const {
    return com_velocity + angular_velocity.cross(p - com);
  }
};

/// A force at a world point, as the force and its moment about the body's CoM (what Bullet's
/// addLinkForce/addLinkTorque take), world axes.
struct BodyWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // about the CoM [N m]

  void add_force_at(const LinkState& link, const Eigen::Vector3d& f, const Eigen::Vector3d& p) {
    force += f;
    torque += (p - link.com).cross(f);
  }
};

}  // namespace lola::sim
