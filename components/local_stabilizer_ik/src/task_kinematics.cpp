#include "lola/local_stabilizer_ik/task_kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lola::local_stabilizer_ik {

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the shorter of the two arcs: angle <= pi
  const double sin_half = q.vec().norm();
  // Near the identity angle / sin(angle / 2) -> 2; the series keeps full precision there.
  if (sin_half < 1e-8) return 2.0 * q.vec();
  return (2.0 * std::atan2(sin_half, q.w()) / sin_half) * q.vec();
}

Eigen::Quaterniond rotation_exp(const Eigen::Vector3d& rotation_vector) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-8) {
    return Eigen::Quaterniond(1.0, 0.5 * rotation_vector.x(), 0.5 * rotation_vector.y(),
                              0.5 * rotation_vector.z())
        .normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle));
}

TaskKinematics::TaskKinematics(const model::Robot& robot)
    : robot_(robot),
      data_(robot.model),
      q_(Eigen::VectorXd::Zero(robot.model.joint_count())),
      jacobian_(TaskJacobian::Zero(kTaskDimension, robot.model.velocity_count())) {
  const model::Model& m = robot.model;
  std::vector<bool> in_task_chain(m.joint_count(), false);
  for (model::Side side : model::kSides) {
    sole_frames_[side] = robot.description.sole_frames[side];
    const model::BodyIndex foot = m.frames()[sole_frames_[side]].body;
    // The toe joint: the one joint mounted on the sole's body (the heel segment).
    int toe_count = 0;
    for (model::JointIndex j = 0; j < m.joint_count(); ++j) {
      if (m.joints()[j].parent == foot) {
        toe_joints_[side] = j;
        ++toe_count;
      }
    }
    if (toe_count != 1) {
      throw std::invalid_argument("body '" + m.bodies()[foot].name + "' of sole frame '" +
                                  m.frames()[sole_frames_[side]].name + "' carries " +
                                  std::to_string(toe_count) +
                                  " joints; the IK needs exactly one toe joint there");
    }
    in_task_chain[toe_joints_[side]] = true;
    for (model::BodyIndex b = foot; b != model::kBaseBody; b = m.bodies()[b].parent)
      in_task_chain[m.bodies()[b].joint] = true;
  }
  for (model::JointIndex j = 0; j < m.joint_count(); ++j)
    if (!in_task_chain[j]) redundant_joints_.push_back(j);
}

void TaskKinematics::evaluate(const Eigen::Isometry3d& base_pose,
                              const Eigen::Ref<const Eigen::VectorXd>& q) {
  const model::Model& m = robot_.model;
  model::forward_kinematics(m, data_, base_pose, q);  // checks the size of q
  q_ = q;
  // Each block is written in place: model's Jacobians take an Eigen::Ref to the rows.
  model::com_jacobian(m, data_, jacobian_.middleRows<3>(kComRow));
  jacobian_.middleRows<3>(kUpperBodyRow).setZero();
  jacobian_.block<3, 3>(kUpperBodyRow, 3).setIdentity();  // w_B itself
  for (model::Side side : model::kSides) {
    model::frame_jacobian(m, data_, sole_frames_[side], jacobian_.middleRows<6>(foot_row(side)));
    jacobian_.row(toe_row(side)).setZero();
    jacobian_(toe_row(side), model::kBaseDofs + toe_joints_[side]) = 1.0;
  }
}

void TaskKinematics::task_values(TaskTargets& values) const {
  values.com_position = data_.com;
  values.com_velocity.setZero();
  values.com_acceleration.setZero();
  values.upper_body_orientation = Eigen::Quaterniond(data_.body_poses[model::kBaseBody].linear());
  values.upper_body_angular_velocity.setZero();
  for (model::Side side : model::kSides) {
    const Eigen::Isometry3d& X_WS = data_.frame_poses[sole_frames_[side]];
    FootTarget& foot = values.feet[side];
    foot.position = X_WS.translation();
    foot.orientation = Eigen::Quaterniond(X_WS.linear());
    foot.linear_velocity.setZero();
    foot.angular_velocity.setZero();
    values.toe_angle[side] = q_[toe_joints_[side]];
    values.toe_rate[side] = 0.0;
  }
}

void TaskKinematics::task_error(const TaskTargets& target, TaskVector& error) const {
  const Eigen::Matrix3d& R_WB = data_.body_poses[model::kBaseBody].linear();
  error.segment<3>(kComRow) = target.com_position - data_.com;
  error.segment<3>(kUpperBodyRow) =
      rotation_log(target.upper_body_orientation.toRotationMatrix() * R_WB.transpose());
  for (model::Side side : model::kSides) {
    const Eigen::Isometry3d& X_WS = data_.frame_poses[sole_frames_[side]];
    const FootTarget& foot = target.feet[side];
    error.segment<3>(foot_row(side)) = foot.position - X_WS.translation();
    error.segment<3>(foot_row(side) + 3) =
        rotation_log(foot.orientation.toRotationMatrix() * X_WS.linear().transpose());
  }
  for (model::Side side : model::kSides)
    error[toe_row(side)] = target.toe_angle[side] - q_[toe_joints_[side]];
}

void TaskKinematics::task_velocity(const TaskTargets& target, TaskVector& velocity) {
  velocity.segment<3>(kComRow) = target.com_velocity;
  velocity.segment<3>(kUpperBodyRow) = target.upper_body_angular_velocity;
  for (model::Side side : model::kSides) {
    velocity.segment<3>(foot_row(side)) = target.feet[side].linear_velocity;
    velocity.segment<3>(foot_row(side) + 3) = target.feet[side].angular_velocity;
    velocity[toe_row(side)] = target.toe_rate[side];
  }
}

}  // namespace lola::local_stabilizer_ik
