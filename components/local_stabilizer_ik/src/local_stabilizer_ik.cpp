#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"

#include <stdexcept>

namespace lola::local_stabilizer_ik {
namespace {

/// Adds w * offset (and its rates) to a position target.
void blend_vector(const Eigen::Vector3d& offset, double w, double w_dot, Eigen::Vector3d& position,
                  Eigen::Vector3d& velocity) {
  position += w * offset;
  velocity += w_dot * offset;
}

/// R <- exp(w o) R and its angular velocity: the offset rotates about the fixed axis of o, so
/// d/dt exp(w o) = (w_dot o)^ exp(w o) and omega = w_dot o + exp(w o) omega_target.
void blend_rotation(const Eigen::Vector3d& offset, double w, double w_dot,
                    Eigen::Quaterniond& orientation, Eigen::Vector3d& angular_velocity) {
  const Eigen::Quaterniond rotation = rotation_exp(w * offset);
  orientation = (rotation * orientation.normalized()).normalized();
  angular_velocity = w_dot * offset + rotation * angular_velocity;
}

}  // namespace

LocalStabilizerIk::LocalStabilizerIk(const model::Robot& robot,
                                     const LocalStabilizerIkConfig& config)
    : config_(config),
      ik_(robot, config.ik, config.tick_s),
      stabilizer_(robot, config.stabilizer, config.tick_s),
      stabilization_enabled_(config.local_stabilization) {}

void LocalStabilizerIk::resynchronize(const SensorInput& sensors, const TaskTargets& targets) {
  if (!all_finite(targets) || !sensors.joint_position.allFinite())
    throw std::invalid_argument("LocalStabilizerIk::resynchronize: non-finite targets or posture");
  ik_.reset(ik_.fit_base_pose(sensors.joint_position, targets), sensors.joint_position);
  // reset() evaluated the measured posture: x(q_m) = targets (+) offset, offset = -(x_d - x).
  ik_.kinematics().task_error(targets, resync_offset_);
  resync_offset_ = -resync_offset_;
  resync_elapsed_ = 0.0;
  resync_weight_ = 1.0;
  stabilizer_.reset();
  synchronized_ = true;
}

void LocalStabilizerIk::blend(const TaskTargets& targets) {
  executed_ = targets;
  const double duration = config_.resync_blend_time;
  resync_elapsed_ += config_.tick_s;
  if (resync_elapsed_ >= duration) {
    resync_weight_ = 0.0;
    return;
  }
  // w = 1 - b(u), b the quintic 10u^3 - 15u^4 + 6u^5 (zero slope and curvature at 0 and 1).
  const double u = resync_elapsed_ / duration;
  const double b = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double b_dot = 30.0 * u * u * (1.0 - u) * (1.0 - u) / duration;
  const double b_ddot = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
  const double w = 1.0 - b;
  const double w_dot = -b_dot;
  resync_weight_ = w;

  const TaskVector& o = resync_offset_;
  blend_vector(o.segment<3>(kComRow), w, w_dot, executed_.com_position, executed_.com_velocity);
  executed_.com_acceleration -= b_ddot * o.segment<3>(kComRow);
  blend_rotation(o.segment<3>(kUpperBodyRow), w, w_dot, executed_.upper_body_orientation,
                 executed_.upper_body_angular_velocity);
  for (model::Side side : model::kSides) {
    FootTarget& foot = executed_.feet[side];
    blend_vector(o.segment<3>(foot_row(side)), w, w_dot, foot.position, foot.linear_velocity);
    blend_rotation(o.segment<3>(foot_row(side) + 3), w, w_dot, foot.orientation,
                   foot.angular_velocity);
    executed_.toe_angle[side] += w * o[toe_row(side)];
    executed_.toe_rate[side] += w_dot * o[toe_row(side)];
  }
}

const JointSetpoint& LocalStabilizerIk::step(const TaskTargets& targets,
                                             const SensorInput& sensors) {
  if (!synchronized_)
    throw std::logic_error("LocalStabilizerIk::step() before the first resynchronize()");
  // Checked before anything integrates it (the stabilizer's and the IK's states).
  if (!all_finite(targets))
    throw std::invalid_argument("LocalStabilizerIk::step: non-finite target");
  blend(targets);
  stabilizer_.step(executed_, sensors, stabilization_enabled_);
  stabilizer_.apply(executed_);
  // The null-space motion ramps in with the blend: the redundant joints start from rest.
  return ik_.step(executed_, 1.0 - resync_weight_);
}

}  // namespace lola::local_stabilizer_ik
