#include "multibody.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lola::sim {
namespace {

btVector3 bt_vector(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Eigen::Vector3d eigen_vector(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

btQuaternion bt_rotation(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q(rotation);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
Eigen::Matrix3d eigen_rotation(const btQuaternion& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
}

/// Link frame of a body: I = R diag(lambda) R^T with R a rotation (det +1).
struct PrincipalFrame {
  Eigen::Isometry3d body_to_link = Eigen::Isometry3d::Identity();
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();
};

PrincipalFrame principal_frame(const model::Body& body, const Eigen::Matrix3d& rotational) {
  if (!(body.inertia.mass > 0.0))
    throw std::invalid_argument("body '" + body.name + "' has no mass; Bullet needs one");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(rotational);
  if (solver.info() != Eigen::Success || !(solver.eigenvalues().minCoeff() > 0.0))
    throw std::invalid_argument("body '" + body.name +
                                "': rotational inertia is not positive definite");
  Eigen::Matrix3d axes = solver.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  PrincipalFrame frame;
  frame.body_to_link.linear() = axes;
  frame.body_to_link.translation() = body.inertia.com;
  frame.inertia = solver.eigenvalues();
  return frame;
}

}  // namespace

Multibody::Multibody(const model::Model& model, const Eigen::VectorXd& armature,
                     const Eigen::Vector3d& gravity)
    : gravity_(gravity) {
  const std::vector<model::Body>& bodies = model.bodies();
  const std::vector<model::Joint>& joints = model.joints();
  if (armature.size() != model.joint_count())
    throw std::invalid_argument("armature: one value per joint expected");
  const int link_count = static_cast<int>(bodies.size()) - 1;

  for (const model::Body& body : bodies) {
    Eigen::Matrix3d rotational = body.inertia.rotational;
    double body_armature = 0.0;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    if (body.joint != model::kNoIndex) {
      body_armature = armature[body.joint];
      axis = joints[body.joint].axis;  // body frame = joint frame
      rotational += body_armature * axis * axis.transpose();
    }
    const PrincipalFrame frame = principal_frame(body, rotational);
    armatures_.push_back(body_armature);
    armature_axes_.push_back(frame.body_to_link.linear().transpose() * axis);
    body_to_link_.push_back(frame.body_to_link);
    principal_inertia_.push_back(frame.inertia);
    masses_.push_back(body.inertia.mass);
  }

  multibody_ = std::make_unique<btMultiBody>(link_count, masses_[model::kBaseBody],
                                             bt_vector(principal_inertia_[model::kBaseBody]),
                                             /*fixedBase=*/false, /*canSleep=*/false);
  joint_link_.assign(joints.size(), -1);
  for (model::BodyIndex b = 1; b <= link_count; ++b) {
    const model::Body& body = bodies[b];
    const model::Joint& joint = joints[body.joint];
    const Eigen::Isometry3d& parent_link = body_to_link_[body.parent];  // X_Bp,Lp
    const Eigen::Isometry3d& child_link = body_to_link_[b];             // X_Bc,Lc
    // R_Lp,Lc at q = 0; Bullet wants its inverse, which maps parent-link to child-link axes.
    const Eigen::Matrix3d parent_to_child =
        parent_link.linear().transpose() * joint.placement.linear() * child_link.linear();
    const Eigen::Vector3d axis = child_link.linear().transpose() * joint.axis;
    // Parent CoM -> joint origin in the parent link frame; joint origin (the child body
    // frame's origin) -> child CoM in the child link frame.
    const Eigen::Vector3d parent_com_to_pivot =
        parent_link.linear().transpose() *
        (joint.placement.translation() - parent_link.translation());
    const Eigen::Vector3d pivot_to_child_com =
        child_link.linear().transpose() * child_link.translation();
    multibody_->setupRevolute(b - 1, masses_[b], bt_vector(principal_inertia_[b]), body.parent - 1,
                              bt_rotation(parent_to_child.transpose()), bt_vector(axis),
                              bt_vector(parent_com_to_pivot), bt_vector(pivot_to_child_com),
                              /*disableParentCollision=*/true);
    joint_link_[body.joint] = b - 1;
  }
  multibody_->finalizeMultiDof();
  multibody_->setLinearDamping(0.0);
  multibody_->setAngularDamping(0.0);
  multibody_->setUseGyroTerm(true);
  // No clamp: an unstable simulation must show as one, not hide behind 100 rad/s.
  multibody_->setMaxCoordinateVelocity(1.0e6);
  multibody_->setHasSelfCollision(false);  // no colliders are attached; off if any ever are
  multibody_->setCanSleep(false);

  links_.resize(bodies.size());
  world_to_local_.resize(link_count + 1);
  local_origin_.resize(link_count + 1);
  local_angular_velocity_.resize(link_count + 1);
  local_linear_velocity_.resize(link_count + 1);
  // Sizes Bullet's scratch arrays (a zero step changes no velocity).
  multibody_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0.0, scratch_r_, scratch_v_,
                                                                   scratch_m_, false, false, false);
  multibody_->clearForcesAndTorques();
  set_state(Eigen::Isometry3d::Identity(), Eigen::VectorXd::Zero(model.joint_count()));
}

Multibody::~Multibody() = default;

void Multibody::set_state(const Eigen::Isometry3d& base_pose,
                          const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Eigen::Isometry3d base_link = base_pose * body_to_link_[model::kBaseBody];
  btTransform transform;
  transform.setOrigin(bt_vector(base_link.translation()));
  transform.setRotation(bt_rotation(base_link.linear()));
  multibody_->setBaseWorldTransform(transform);
  multibody_->setBaseVel(btVector3(0, 0, 0));
  multibody_->setBaseOmega(btVector3(0, 0, 0));
  for (std::size_t j = 0; j < joint_link_.size(); ++j) {
    multibody_->setJointPos(joint_link_[j], q[static_cast<Eigen::Index>(j)]);
    multibody_->setJointVel(joint_link_[j], 0.0);
  }
  multibody_->clearForcesAndTorques();
  update_links();
}

void Multibody::read_joints(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qdot) const {
  for (std::size_t j = 0; j < joint_link_.size(); ++j) {
    q[static_cast<Eigen::Index>(j)] = multibody_->getJointPos(joint_link_[j]);
    qdot[static_cast<Eigen::Index>(j)] = multibody_->getJointVel(joint_link_[j]);
  }
}

Eigen::Isometry3d Multibody::base_pose() const {
  Eigen::Isometry3d base_link = Eigen::Isometry3d::Identity();
  base_link.linear() = links_[model::kBaseBody].rotation;
  base_link.translation() = links_[model::kBaseBody].com;
  return base_link * body_to_link_[model::kBaseBody].inverse(Eigen::Isometry);
}

Eigen::Matrix3d Multibody::world_inertia(model::BodyIndex body) const {
  const Eigen::Matrix3d& r = links_[body].rotation;
  return r * principal_inertia_[body].asDiagonal() * r.transpose();
}

void Multibody::momentum(model::BodyIndex first, model::BodyIndex end, Eigen::Vector3d& linear,
                         Eigen::Vector3d& angular) const {
  linear.setZero();
  angular.setZero();
  for (model::BodyIndex b = first; b < end; ++b) {
    const LinkState& link = links_[b];
    const Eigen::Vector3d p = masses_[b] * link.com_velocity;
    linear += p;
    angular += world_inertia(b) * link.angular_velocity + link.com.cross(p);
  }
}

Eigen::Vector3d Multibody::armature_momentum(model::BodyIndex body) const {
  const LinkState& link = links_[body];
  const Eigen::Vector3d axis = link.rotation * armature_axes_[body];
  return armatures_[body] * axis.dot(link.angular_velocity) * axis;
}

double Multibody::kinetic_energy() const {
  double energy = 0.0;
  for (std::size_t b = 0; b < links_.size(); ++b) {
    const LinkState& link = links_[b];
    const Eigen::Vector3d w_link = link.rotation.transpose() * link.angular_velocity;
    energy += 0.5 * (masses_[b] * link.com_velocity.squaredNorm() +
                     w_link.dot(principal_inertia_[b].cwiseProduct(w_link)));
  }
  return energy;
}

void Multibody::add_wrench(model::BodyIndex body, const BodyWrench& wrench) {
  if (body == model::kBaseBody) {
    multibody_->addBaseForce(bt_vector(wrench.force));
    multibody_->addBaseTorque(bt_vector(wrench.torque));
  } else {
    multibody_->addLinkForce(body - 1, bt_vector(wrench.force));
    multibody_->addLinkTorque(body - 1, bt_vector(wrench.torque));
  }
}

void Multibody::add_joint_torque(model::JointIndex joint, double torque) {
  multibody_->addJointTorque(joint_link_[joint], torque);
}

void Multibody::step(double h) {
  multibody_->addBaseForce(bt_vector(masses_[model::kBaseBody] * gravity_));
  for (int link = 0; link < multibody_->getNumLinks(); ++link)
    multibody_->addLinkForce(link, bt_vector(masses_[link + 1] * gravity_));
  // v += h qddot(q, v, forces), as btMultiBodyDynamicsWorld's solveExternalForces does.
  multibody_->computeAccelerationsArticulatedBodyAlgorithmMultiDof(h, scratch_r_, scratch_v_,
                                                                   scratch_m_, false, false, false);
  multibody_->clearForcesAndTorques();
  multibody_->stepPositionsMultiDof(h);  // q += h v with the new v
  update_links();
}

void Multibody::update_links() {
  multibody_->forwardKinematics(world_to_local_, local_origin_);
  multibody_->compTreeLinkVelocities(&local_angular_velocity_[0], &local_linear_velocity_[0]);
  for (std::size_t b = 0; b < links_.size(); ++b) {
    LinkState& link = links_[b];
    link.rotation = eigen_rotation(world_to_local_[static_cast<int>(b)].inverse());
    link.com = eigen_vector(local_origin_[static_cast<int>(b)]);
    link.angular_velocity =
        link.rotation * eigen_vector(local_angular_velocity_[static_cast<int>(b)]);
    link.com_velocity = link.rotation * eigen_vector(local_linear_velocity_[static_cast<int>(b)]);
  }
}

}  // namespace lola::sim
