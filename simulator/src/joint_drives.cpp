#include "joint_drives.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lola/model/kinematics.hpp"

namespace lola::sim {
namespace {

constexpr double kSpeedLimitBand = 0.1;       // driving torque gone at (1 + this) x rated speed
constexpr double kEndStopDeflection = 0.01;   // full drive torque at this depth in the stop [rad]
constexpr double kEndStopDampingRatio = 0.7;  // [-]

}  // namespace

JointDrives::JointDrives(const model::Robot& robot, double coulomb_smoothing_velocity,
                         double set_point_period)
    : drives_(robot.description.drives),
      coulomb_smoothing_velocity_(coulomb_smoothing_velocity),
      set_point_period_(set_point_period),
      target_position_(robot.description.nominal_posture()),
      target_velocity_(Eigen::VectorXd::Zero(robot.model.joint_count())) {
  const model::Model& model = robot.model;
  if (static_cast<int>(drives_.size()) != model.joint_count())
    throw std::invalid_argument("robot description: one drive per joint expected");
  model::Data data(model);
  model::forward_kinematics(model, data, Eigen::Isometry3d::Identity(),
                            robot.description.nominal_posture());
  for (model::JointIndex j = 0; j < model.joint_count(); ++j) {
    const model::JointLimits& limits = model.joints()[j].limits;
    EndStop stop;
    stop.lower = limits.lower;
    stop.upper = limits.upper;
    stop.stiffness = limits.effort / kEndStopDeflection;
    const double inertia =
        model::joint_outboard_inertia(model, data, j) + drives_[j].parameters.armature;
    stop.damping = 2.0 * kEndStopDampingRatio * std::sqrt(stop.stiffness * inertia);
    stops_.push_back(stop);
  }
}

void JointDrives::set_targets(DriveMode mode, const Eigen::Ref<const Eigen::VectorXd>& position,
                              const Eigen::Ref<const Eigen::VectorXd>& velocity,
                              const Eigen::Ref<const Eigen::VectorXd>& q_measured) {
  const Eigen::Index n = target_position_.size();
  if (position.size() != n || velocity.size() != n || q_measured.size() != n)
    throw std::invalid_argument("drive set points: one value per joint expected");
  if (mode == DriveMode::kHold) {
    if (mode_ != DriveMode::kHold) {
      target_position_ = q_measured;
      target_velocity_.setZero();
    }
  } else {
    for (Eigen::Index j = 0; j < n; ++j) {
      const EndStop& stop = stops_[j];
      const double speed = drives_[j].velocity_limit;
      target_position_[j] = std::clamp(position[j], stop.lower, stop.upper);
      target_velocity_[j] = std::clamp(velocity[j], -speed, speed);
    }
  }
  mode_ = mode;
}

void JointDrives::compute(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                          double since_set_point, Eigen::VectorXd& motor, Eigen::VectorXd& joint,
                          Eigen::Array<bool, Eigen::Dynamic, 1>& at_limit) const {
  const double advance = std::min(since_set_point, set_point_period_);
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const model::JointDrive& drive = drives_[j];
    const model::DriveParameters& p = drive.parameters;
    double tau = 0.0;
    const EndStop& stop = stops_[j];
    switch (mode_) {
      case DriveMode::kPosition:
      case DriveMode::kHold: {  // (kHold's set point velocity is 0)
        const double set_point =
            std::clamp(target_position_[j] + target_velocity_[j] * advance, stop.lower, stop.upper);
        tau = p.kp * (set_point - q[j]) + p.kd * (target_velocity_[j] - qdot[j]);
        break;
      }
      case DriveMode::kDamp:
        tau = -p.kd * qdot[j];
        break;
      case DriveMode::kOff:
        break;
    }
    bool limited = std::abs(tau) > drive.torque_limit;
    tau = std::clamp(tau, -drive.torque_limit, drive.torque_limit);
    const double speed = std::abs(qdot[j]);
    if (tau * qdot[j] > 0.0 && speed > drive.velocity_limit) {
      const double band = kSpeedLimitBand * drive.velocity_limit;
      tau *= std::clamp((drive.velocity_limit + band - speed) / band, 0.0, 1.0);
      limited = true;
    }

    const double friction = -p.viscous_friction * qdot[j] -
                            p.coulomb_friction * std::tanh(qdot[j] / coulomb_smoothing_velocity_);
    double stop_torque = 0.0;
    if (q[j] < stop.lower) {
      stop_torque = std::max(0.0, stop.stiffness * (stop.lower - q[j]) - stop.damping * qdot[j]);
      limited = true;
    } else if (q[j] > stop.upper) {
      stop_torque = std::min(0.0, stop.stiffness * (stop.upper - q[j]) - stop.damping * qdot[j]);
      limited = true;
    }
    motor[j] = tau;
    joint[j] = tau + friction + stop_torque;
    at_limit[j] = limited;
  }
}

}  // namespace lola::sim
