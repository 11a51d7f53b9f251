// The 20 task coordinates of the whole-body IK as functions of the floating-base
// configuration (X_WB, q), their Jacobian and the task error, on top of lola_model.
//
// Task vector x (kTaskDimension = 20 rows, this order):
//   rows  0- 2  CoM position c                              [m]
//   rows  3- 5  upper-body (base) orientation R_WB           (angular rows, W axes)
//   rows  6-11  left sole:  position p_WS (6-8), orientation R_WS (9-11)
//   rows 12-17  right sole: position (12-14), orientation (15-17)
//   row  18/19  left / right toe joint angle                [rad]
// Positions are world coordinates; orientations have no coordinates of their own: their
// rows are angular velocities (W axes), and an orientation error is the rotation vector
// log(R_d R^T) in W axes, so that e = x_d - x linearizes as e ~ J dv.
//
// Jacobian J (20 x (6 + n)) maps the generalized velocity v = [v_B; w_B; qdot] of lola_model
// (base linear and angular velocity in W axes, then the joint rates) to the task velocities:
// CoM rows from model::com_jacobian, sole rows from model::frame_jacobian (linear then
// angular, at the sole origin), upper-body rows [0 I 0], toe rows unit rows.
//
// The model's structure fixes which joints serve which task: a foot's toe joint is the joint
// mounted on the sole frame's body; the leg joints are those between the base and a sole.
// All other joints (LOLA: waist, arms, head) appear in no task chain but the CoM: they are
// the redundant joints on which the IK's null-space cost acts.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::local_stabilizer_ik {

using TaskVector = Eigen::Matrix<double, kTaskDimension, 1>;
using TaskJacobian = Eigen::Matrix<double, kTaskDimension, Eigen::Dynamic>;

/// First row of each task block in the task vector (a sole's 3 position rows are followed
/// by its 3 orientation rows).
inline constexpr int kComRow = 0;
inline constexpr int kUpperBodyRow = 3;
inline constexpr int foot_row(model::Side side) {
  return 6 + 6 * side;
}
inline constexpr int toe_row(model::Side side) {
  return 18 + side;
}

/// Rotation vector of a rotation (the SO(3) logarithm) [rad]; its angle is in [0, pi].
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& rotation);
/// Rotation of a rotation vector (the SO(3) exponential).
Eigen::Quaterniond rotation_exp(const Eigen::Vector3d& rotation_vector);

class TaskKinematics {
 public:
  /// Finds the sole frames, toe joints and redundant joints of `robot`. Throws
  /// std::invalid_argument if a sole's body carries no joint or more than one (no toe
  /// joint to identify). Keeps a reference to `robot`, which must outlive it.
  explicit TaskKinematics(const model::Robot& robot);

  /// Forward kinematics and the task Jacobian at (X_WB, q). No allocation.
  void evaluate(const Eigen::Isometry3d& base_pose, const Eigen::Ref<const Eigen::VectorXd>& q);

  /// Task values at the last evaluate(): positions and orientations; velocities and the CoM
  /// acceleration are set to zero; `contact` is left as it is.
  void task_values(TaskTargets& values) const;
  /// e = target - x at the last evaluate(), task-vector layout (orientation rows:
  /// log(R_target R^T), W axes).
  void task_error(const TaskTargets& target, TaskVector& error) const;
  /// The target velocities in task-vector layout.
  static void task_velocity(const TaskTargets& target, TaskVector& velocity);

  const TaskJacobian& jacobian() const { return jacobian_; }  // at the last evaluate()
  const model::Data& data() const { return data_; }           // FK at the last evaluate()
  const model::Model& model() const { return robot_.model; }

  model::FrameIndex sole_frame(model::Side side) const { return sole_frames_[side]; }
  model::JointIndex toe_joint(model::Side side) const { return toe_joints_[side]; }
  /// Joints in no task chain but the CoM (LOLA: waist, arms, head), ascending.
  const std::vector<model::JointIndex>& redundant_joints() const { return redundant_joints_; }

 private:
  const model::Robot& robot_;
  model::Data data_;
  Eigen::VectorXd q_;  // joint angles of the last evaluate() [rad]
  std::array<model::FrameIndex, 2> sole_frames_{};
  std::array<model::JointIndex, 2> toe_joints_{};
  std::vector<model::JointIndex> redundant_joints_;
  TaskJacobian jacobian_;
};

}  // namespace lola::local_stabilizer_ik
