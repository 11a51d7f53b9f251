// The robot as a Bullet btMultiBody (double precision), built from lola::model::Model.
//
// Bullet's Featherstone implementation puts each body's frame (its "link frame" L) at the
// body's centre of mass with the axes along its principal axes, and takes a diagonal inertia.
// The URDF body frame B (the joint frame) is generally neither, so the builder diagonalizes
// each inertia tensor, I_B = R diag(lambda) R^T, and keeps X_BL = (R, com) per body; every
// conversion between the model and Bullet goes through it. The joint axis is re-expressed in
// the child's link frame, the pivot offsets are CoM-to-joint vectors in the link frames.
//
// Drive armature (rotor inertia reflected through the gear, J_rotor * ratio^2): btMultiBody
// has none, so it is added to the child body's rotational inertia about the joint axis before
// diagonalizing. That adds exactly `armature` to the joint's diagonal of the mass matrix, which
// is what sets the drive's bandwidth and the explicit integrator's stability; it also adds
// armature * (a . w_child)^2 / 2 instead of armature * (a . w_child - a . w_parent)^2 / 2
// (rotor rotating with the stator) to the kinetic energy, an error of the order of the
// armature against the robot's whole-body inertia (< 1%).
//
// Only the multibody is used: no collision world, no Bullet constraints or contacts. The
// simulation computes every force (drives, soles, pushes, gravity) itself and steps the
// multibody with semi-implicit Euler, exactly as btMultiBodyDynamicsWorld does for a body
// without constraints (velocities from the articulated-body accelerations, then positions).
// Bullet's defaults that would falsify the physics are overridden: linear and angular damping
// 0 (default 0.04), no velocity clamp (default 100 rad/s and m/s), no sleeping, gyroscopic
// term on, self-collision off. The impulse clamp (setMaxAppliedImpulse) only limits Bullet's
// constraint solver, which is not used.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "link_state.hpp"
#include "lola/model/model.hpp"

namespace lola::sim {

class Multibody {
 public:
  /// `armature`: reflected rotor inertia per joint (Model joint order) [kg m^2]. `gravity`:
  /// acceleration of gravity, world [m/s^2]. Throws std::invalid_argument for a body without
  /// mass or a non-positive principal inertia.
  Multibody(const model::Model& model, const Eigen::VectorXd& armature,
            const Eigen::Vector3d& gravity);
  ~Multibody();
  Multibody(const Multibody&) = delete;
  Multibody& operator=(const Multibody&) = delete;

  /// Places the base at X_WB (the model's base body frame) and the joints at q, all at rest.
  void set_state(const Eigen::Isometry3d& base_pose, const Eigen::Ref<const Eigen::VectorXd>& q);

  /// Joint angles and rates, Model joint order [rad], [rad/s].
  void read_joints(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qdot) const;
  /// X_WB of the model's base body.
  Eigen::Isometry3d base_pose() const;

  /// Per model body (Model::bodies() order), for the current state.
  const std::vector<LinkState>& links() const { return links_; }
  /// X_BL: the link frame (CoM, principal axes) in the model's body frame.
  const Eigen::Isometry3d& body_to_link(model::BodyIndex body) const { return body_to_link_[body]; }
  double mass(model::BodyIndex body) const { return masses_[body]; }
  /// Rotational inertia of the body (armature included) about its CoM, world axes [kg m^2].
  Eigen::Matrix3d world_inertia(model::BodyIndex body) const;

  /// Linear momentum and angular momentum about the world origin of the bodies
  /// [first, end) [kg m/s], [kg m^2/s], armature included.
  void momentum(model::BodyIndex first, model::BodyIndex end, Eigen::Vector3d& linear,
                Eigen::Vector3d& angular) const;
  /// The angular momentum the armature folded into `body` adds, world [kg m^2/s]: the
  /// rotor of the joint that moves the body, which physically turns in the parent.
  Eigen::Vector3d armature_momentum(model::BodyIndex body) const;
  double kinetic_energy() const;  // [J]

  /// Forces for the next step() only (world axes; torque about the body's CoM).
  void add_wrench(model::BodyIndex body, const BodyWrench& wrench);
  void add_joint_torque(model::JointIndex joint, double torque);  // [N m]

  /// One semi-implicit Euler step of h [s] with gravity and the forces added since the last
  /// step; then links() describe the new state.
  void step(double h);

 private:
  void update_links();

  std::unique_ptr<btMultiBody> multibody_;
  std::vector<Eigen::Isometry3d> body_to_link_;
  std::vector<Eigen::Vector3d> principal_inertia_;  // diag(lambda) per body
  std::vector<double> masses_;
  std::vector<double> armatures_;               // of the joint moving each body [kg m^2]
  std::vector<Eigen::Vector3d> armature_axes_;  // that joint's axis, link frame
  std::vector<int> joint_link_;                 // Bullet link index of each model joint
  Eigen::Vector3d gravity_;
  std::vector<LinkState> links_;
  // Bullet's scratch space, sized once so that step() allocates nothing.
  btAlignedObjectArray<btScalar> scratch_r_;
  btAlignedObjectArray<btVector3> scratch_v_;
  btAlignedObjectArray<btMatrix3x3> scratch_m_;
  btAlignedObjectArray<btQuaternion> world_to_local_;
  btAlignedObjectArray<btVector3> local_origin_;
  btAlignedObjectArray<btVector3> local_angular_velocity_;
  btAlignedObjectArray<btVector3> local_linear_velocity_;
};

}  // namespace lola::sim
