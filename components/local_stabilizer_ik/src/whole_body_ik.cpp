#include "lola/local_stabilizer_ik/whole_body_ik.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lola::local_stabilizer_ik {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Scales `v` down to at most `limit` in norm.
template <class Vector>
void limit_norm(Vector&& v, double limit) {
  const double norm = v.norm();
  if (norm > limit) v *= limit / norm;
}

}  // namespace

WholeBodyIk::WholeBodyIk(const model::Robot& robot, const WholeBodyIkConfig& config, double tick_s)
    : robot_(robot),
      config_(config),
      tick_s_(tick_s),
      kinematics_(robot),
      solver_(robot.model.velocity_count(), config.damping),
      comfort_posture_(robot.description.posture(config.null_space.comfort_posture).q),
      error_(TaskVector::Zero()),
      rhs_(TaskVector::Zero()),
      null_motion_(Eigen::VectorXd::Zero(robot.model.velocity_count())),
      lower_(Eigen::VectorXd::Zero(robot.model.velocity_count())),
      upper_(Eigen::VectorXd::Zero(robot.model.velocity_count())),
      step_(Eigen::VectorXd::Zero(robot.model.velocity_count())),
      correction_(Eigen::VectorXd::Zero(robot.model.velocity_count())),
      predicted_motion_(TaskVector::Zero()),
      solve_jacobian_(TaskJacobian::Zero(kTaskDimension, robot.model.velocity_count())) {
  if (!(tick_s > 0.0)) throw std::invalid_argument("WholeBodyIk: the tick must be positive");
  if (!(config.task_feedback_gain >= 0.0 && config.task_feedback_gain * tick_s <= 1.0))
    throw std::invalid_argument("WholeBodyIk: task_feedback_gain * tick must be in [0, 1], is " +
                                std::to_string(config.task_feedback_gain * tick_s));
  setpoint_.position = comfort_posture_;
  setpoint_.velocity = Eigen::VectorXd::Zero(robot.model.joint_count());
  model::Data data(robot.model);
  reset(model::stance_base_pose(robot.model, data, comfort_posture_,
                                kinematics_.sole_frame(model::kLeft),
                                kinematics_.sole_frame(model::kRight)),
        comfort_posture_);
}

Eigen::Isometry3d WholeBodyIk::base_pose() const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = base_orientation_.toRotationMatrix();
  pose.translation() = base_position_;
  return pose;
}

void WholeBodyIk::reset(const Eigen::Isometry3d& base_pose,
                        const Eigen::Ref<const Eigen::VectorXd>& q) {
  base_position_ = base_pose.translation();
  base_orientation_ = Eigen::Quaterniond(base_pose.linear()).normalized();
  base_velocity_.setZero();
  kinematics_.evaluate(this->base_pose(), q);  // checks the size of q
  setpoint_.position = q;
  setpoint_.velocity.setZero();
  kinematics_.task_values(last_targets_);
  tick_report_ = IkTickReport{};
}

void WholeBodyIk::apply_step(const Eigen::VectorXd& step, double scale) {
  base_position_ += scale * step.head<3>();
  // w_B is in W axes: the increment multiplies from the left.
  base_orientation_ = (rotation_exp(scale * step.segment<3>(3)) * base_orientation_).normalized();
  setpoint_.position += scale * step.tail(robot_.model.joint_count());
}

Eigen::Isometry3d WholeBodyIk::fit_base_pose(const Eigen::Ref<const Eigen::VectorXd>& q,
                                             const TaskTargets& targets) {
  const bool any_contact = targets.contact[model::kLeft] || targets.contact[model::kRight];
  std::array<bool, 2> fitted{};
  for (model::Side side : model::kSides)
    fitted[side] = !any_contact || targets.contact[side];

  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.linear() = targets.upper_body_orientation.normalized().toRotationMatrix();
  // Start with the fitted soles' mean position on their targets' mean, then Gauss-Newton.
  kinematics_.evaluate(base, q);
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (model::Side side : model::kSides) {
    if (!fitted[side]) continue;
    offset += targets.feet[side].position -
              kinematics_.data().frame_poses[kinematics_.sole_frame(side)].translation();
  }
  base.translation() = offset / (fitted[model::kLeft] && fitted[model::kRight] ? 2.0 : 1.0);

  constexpr int kMaxIterations = 20;
  constexpr double kStepTolerance = 1e-12;
  Eigen::Matrix<double, 12, 6> J = Eigen::Matrix<double, 12, 6>::Zero();
  Eigen::Matrix<double, 12, 1> e = Eigen::Matrix<double, 12, 1>::Zero();
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    kinematics_.evaluate(base, q);
    kinematics_.task_error(targets, error_);
    for (model::Side side : model::kSides) {
      const int row = 6 * side;
      if (fitted[side]) {
        J.middleRows<6>(row) = kinematics_.jacobian().block<6, 6>(foot_row(side), 0);
        e.segment<6>(row) = error_.segment<6>(foot_row(side));
      } else {
        J.middleRows<6>(row).setZero();
        e.segment<6>(row).setZero();
      }
    }
    const Eigen::Matrix<double, 6, 1> delta = (J.transpose() * J).ldlt().solve(J.transpose() * e);
    base.translation() += delta.head<3>();
    base.linear() = (rotation_exp(delta.tail<3>()) * Eigen::Quaterniond(base.linear()))
                        .normalized()
                        .toRotationMatrix();
    if (delta.norm() < kStepTolerance) break;
  }
  return base;
}

IkSolveReport WholeBodyIk::solve(const TaskTargets& targets, int max_iterations, double tolerance) {
  const int n = robot_.model.joint_count();
  const double margin = config_.joint_limit_margin;
  IkSolveReport report;
  lower_.head<6>().setConstant(-kInfinity);
  upper_.head<6>().setConstant(kInfinity);
  null_motion_.setZero();
  for (;;) {
    kinematics_.evaluate(base_pose(), setpoint_.position);
    kinematics_.task_error(targets, error_);
    report.residual = error_.cwiseAbs().maxCoeff();
    if (report.residual <= tolerance || report.iterations >= max_iterations) break;
    for (int j = 0; j < n; ++j) {
      const model::JointLimits& limits = robot_.model.joints()[j].limits;
      lower_[model::kBaseDofs + j] = limits.lower + margin - setpoint_.position[j];
      upper_[model::kBaseDofs + j] = limits.upper - margin - setpoint_.position[j];
    }
    solver_.solve(kinematics_.jacobian(), error_, null_motion_, lower_, upper_, step_);
    apply_step(step_, 1.0);
    ++report.iterations;
  }
  report.converged = report.residual <= tolerance;
  setpoint_.velocity.setZero();
  base_velocity_.setZero();
  last_targets_ = targets;
  return report;
}

void WholeBodyIk::null_space_motion(double weight) {
  const NullSpaceConfig& c = config_.null_space;
  const double zone = c.limit_avoidance_zone;
  null_motion_.setZero();
  for (model::JointIndex j : kinematics_.redundant_joints()) {
    const model::JointLimits& limits = robot_.model.joints()[j].limits;
    const double q = setpoint_.position[j];
    double z = -c.posture_gain * (q - comfort_posture_[j]);
    z += c.limit_avoidance_gain * std::max(0.0, zone - (q - limits.lower));
    z -= c.limit_avoidance_gain * std::max(0.0, zone - (limits.upper - q));
    null_motion_[model::kBaseDofs + j] = weight * std::clamp(z, -c.max_rate, c.max_rate);
  }
}

void WholeBodyIk::task_space_velocity(const TaskTargets& targets) {
  kinematics_.task_error(last_targets_, error_);
  tick_report_.tracking_error = error_.cwiseAbs().maxCoeff();
  error_ *= config_.task_feedback_gain;  // now the feedback velocity K e
  const double linear = config_.max_feedback_linear_velocity;
  const double angular = config_.max_feedback_angular_velocity;
  limit_norm(error_.segment<3>(kComRow), linear);
  limit_norm(error_.segment<3>(kUpperBodyRow), angular);
  for (model::Side side : model::kSides) {
    limit_norm(error_.segment<3>(foot_row(side)), linear);
    limit_norm(error_.segment<3>(foot_row(side) + 3), angular);
    error_[toe_row(side)] = std::clamp(error_[toe_row(side)], -angular, angular);
  }
  TaskKinematics::task_velocity(targets, rhs_);
  rhs_ += error_;
}

void WholeBodyIk::rate_bounds() {
  const double margin = config_.joint_limit_margin;
  lower_.head<6>().setConstant(-kInfinity);  // the floating base is free
  upper_.head<6>().setConstant(kInfinity);
  for (int j = 0; j < robot_.model.joint_count(); ++j) {
    const model::JointLimits& limits = robot_.model.joints()[j].limits;
    const double speed = config_.velocity_limit_scale * limits.velocity;
    const double q = setpoint_.position[j];
    // A joint inside the margin (a measured posture after a resync) may not go further out,
    // but is not pushed back either: the tasks and the null-space term bring it in smoothly.
    lower_[model::kBaseDofs + j] = std::clamp((limits.lower + margin - q) / tick_s_, -speed, 0.0);
    upper_[model::kBaseDofs + j] = std::clamp((limits.upper - margin - q) / tick_s_, 0.0, speed);
  }
}

void WholeBodyIk::integrate_with_second_order_correction() {
  // Over the tick the tasks move by x(q + tick v) - x(q), not exactly by the linear
  // prediction tick J v. The chord step -J^# rho (the same decomposition) removes the
  // residual rho, so the set point moves the tasks as the differential IK intended: the
  // null-space motion leaves them in place, not only to first order.
  kinematics_.task_values(start_values_);
  predicted_motion_.noalias() = tick_s_ * (kinematics_.jacobian() * step_);
  apply_step(step_, tick_s_);
  kinematics_.evaluate(base_pose(), setpoint_.position);
  kinematics_.task_error(start_values_, error_);  // x(q) - x(q + tick v): -(actual motion)
  rhs_ = error_ + predicted_motion_;              // -rho
  solver_.apply_damped_inverse(rhs_, correction_);
  for (int j = 0; j < robot_.model.joint_count(); ++j) {  // the corrected rate keeps the bounds
    const int c = model::kBaseDofs + j;
    correction_[c] = std::clamp(correction_[c], (lower_[c] - step_[c]) * tick_s_,
                                (upper_[c] - step_[c]) * tick_s_);
  }
  apply_step(correction_, 1.0);
  step_ += correction_ / tick_s_;
}

const JointSetpoint& WholeBodyIk::step(const TaskTargets& targets, double null_space_weight) {
  if (!all_finite(targets)) throw std::invalid_argument("WholeBodyIk::step: non-finite target");
  kinematics_.evaluate(base_pose(), setpoint_.position);
  task_space_velocity(targets);
  null_space_motion(null_space_weight);
  rate_bounds();
  solve_jacobian_ = kinematics_.jacobian();
  if (!config_.redundant_joints_move_com) {
    for (model::JointIndex j : kinematics_.redundant_joints()) {
      const int c = model::kBaseDofs + j;
      rhs_.segment<3>(kComRow) -= solve_jacobian_.block<3, 1>(kComRow, c) * null_motion_[c];
      solve_jacobian_.block<3, 1>(kComRow, c).setZero();
    }
  }
  tick_report_.solver = solver_.solve(solve_jacobian_, rhs_, null_motion_, lower_, upper_, step_);
  integrate_with_second_order_correction();
  base_velocity_ = step_.head<6>();
  setpoint_.velocity = step_.tail(robot_.model.joint_count());
  last_targets_ = targets;
  return setpoint_;
}

}  // namespace lola::local_stabilizer_ik
