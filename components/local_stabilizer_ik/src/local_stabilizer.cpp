#include "lola/local_stabilizer_ik/local_stabilizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lola/local_stabilizer_ik/task_kinematics.hpp"
#include "lola/model/inclination.hpp"

namespace lola::local_stabilizer_ik {
namespace {

constexpr double kGravity = 9.81;  // [m/s^2], W -z
// The ideal ZMP divides by g + cddot_z; a plan with the CoM falling faster than this
// fraction of g has no meaningful ZMP, and the denominator is held there.
constexpr double kMinVerticalAccelerationFactor = 0.1;

Eigen::Vector2d clamp_symmetric(const Eigen::Vector2d& value, const Eigen::Vector2d& limit) {
  return value.cwiseMax(-limit).cwiseMin(limit);
}

}  // namespace

LocalStabilizer::LocalStabilizer(const model::Robot& robot, const LocalStabilizerConfig& config,
                                 double tick_s)
    : config_(config),
      tick_s_(tick_s),
      total_mass_(robot.model.total_mass()),
      data_(robot.model),
      robot_(robot) {
  if (!(tick_s > 0.0)) throw std::invalid_argument("LocalStabilizer: the tick must be positive");
  const model::SoleGeometry& sole = robot.description.sole;
  sole_half_extent_ =
      Eigen::Vector2d(0.5 * sole.length - config.cop_margin, 0.5 * sole.width - config.cop_margin)
          .cwiseMax(0.0);
  reset();
}

void LocalStabilizer::reset() {
  for (model::Side side : model::kSides) {
    rotation_[side].setZero();
    rotation_rate_[side].setZero();
  }
  for (model::Side side : model::kSides) {
    placement_[side].setZero();
    placement_rate_[side].setZero();
  }
  height_ = 0.0;
  height_rate_ = 0.0;
  fade_ramp_ = 0.0;
  state_ = LocalStabilizerState{};
}

void LocalStabilizer::distribute(const TaskTargets& targets, const SensorInput& sensors) {
  LocalStabilizerState& s = state_;
  for (model::Side side : model::kSides) {
    s.torque_controlled[side] =
        targets.contact[side] && sensors.contact[side] && sensors.sole_wrench_valid[side] &&
        sensors.sole_wrench[side].force.allFinite() && sensors.sole_wrench[side].torque.allFinite();
    s.desired_torque[side].setZero();
    s.desired_normal_force[side] = 0.0;
  }
  s.force_distribution_controlled =
      s.torque_controlled[model::kLeft] && s.torque_controlled[model::kRight];
  const bool left = targets.contact[model::kLeft];
  const bool right = targets.contact[model::kRight];
  if (!left && !right) {  // no planned stance: nothing to distribute
    s.ideal_zmp = s.desired_cop = targets.com_position.head<2>();
    return;
  }

  // 1. Ideal ZMP of the planned CoM motion over the stance soles' mean height.
  const double vertical =
      std::max(kGravity + targets.com_acceleration.z(), kMinVerticalAccelerationFactor * kGravity);
  double ground = 0.0;
  for (model::Side side : model::kSides)
    if (targets.contact[side]) ground += targets.feet[side].position.z();
  ground /= (left && right) ? 2.0 : 1.0;
  const double height = targets.com_position.z() - ground;
  s.ideal_zmp =
      targets.com_position.head<2>() - (height / vertical) * targets.com_acceleration.head<2>();

  // 2. The restoring torque moves the desired CoP: dT = (dy F, -dx F) about the ideal ZMP.
  const double normal_force = total_mass_ * vertical;
  s.desired_cop =
      s.ideal_zmp +
      Eigen::Vector2d(-s.torque_modification.y(), s.torque_modification.x()) / normal_force;

  // 3. Per-foot CoP and normal force.
  std::array<Eigen::Vector2d, 2> cop{s.desired_cop, s.desired_cop};
  double measured_total = 0.0;
  for (model::Side side : model::kSides)
    if (s.torque_controlled[side])
      measured_total += std::max(sensors.sole_wrench[side].force.z(), 0.0);
  if (left && right) {
    const Eigen::Vector2d p_l = targets.feet[model::kLeft].position.head<2>();
    const Eigen::Vector2d p_r = targets.feet[model::kRight].position.head<2>();
    const Eigen::Vector2d d = p_l - p_r;
    const double alpha = d.squaredNorm() > 1e-12
                             ? std::clamp((s.desired_cop - p_r).dot(d) / d.squaredNorm(), 0.0, 1.0)
                             : 0.5;
    const Eigen::Vector2d residual = s.desired_cop - (p_r + alpha * d);
    cop[model::kLeft] = p_l + residual;
    cop[model::kRight] = p_r + residual;
    s.desired_normal_force[model::kLeft] = alpha * measured_total;
    s.desired_normal_force[model::kRight] = (1.0 - alpha) * measured_total;
  } else {
    s.desired_normal_force[left ? model::kLeft : model::kRight] = measured_total;
  }
  for (model::Side side : model::kSides) {
    if (!targets.contact[side]) continue;
    const FootTarget& foot = targets.feet[side];
    // The CoP offset from the sole centre in sole axes (the sole is level to first order).
    const Eigen::Vector3d offset_W(cop[side].x() - foot.position.x(),
                                   cop[side].y() - foot.position.y(), 0.0);
    const Eigen::Vector2d offset = clamp_symmetric(
        (foot.orientation.normalized().conjugate() * offset_W).head<2>(), sole_half_extent_);
    const double f =
        s.torque_controlled[side] ? std::max(sensors.sole_wrench[side].force.z(), 0.0) : 0.0;
    s.desired_torque[side] = Eigen::Vector2d(offset.y() * f, -offset.x() * f);
  }
}

const LocalStabilizerState& LocalStabilizer::step(const TaskTargets& targets,
                                                  const SensorInput& sensors, bool enabled) {
  const LocalStabilizerConfig& c = config_;
  LocalStabilizerState& s = state_;

  // 6. Fade: a linear ramp shaped by the C1 smoothstep 3r^2 - 2r^3.
  double ramp_rate = 0.0;  // d(ramp)/dt [1/s]
  const double ramp_target = enabled ? 1.0 : 0.0;
  if (fade_ramp_ != ramp_target) {
    if (c.fade_time <= 0.0) {
      fade_ramp_ = ramp_target;
    } else {
      ramp_rate = (enabled ? 1.0 : -1.0) / c.fade_time;
      fade_ramp_ = std::clamp(fade_ramp_ + ramp_rate * tick_s_, 0.0, 1.0);
    }
  }
  const double r = fade_ramp_;
  s.fade = r * r * (3.0 - 2.0 * r);
  const double fade_rate = 6.0 * r * (1.0 - r) * ramp_rate;

  // 2. Inclination error against the planned upper-body orientation.
  s.torque_modification.setZero();
  const bool inclination_ok = sensors.inclination_valid && sensors.inclination.allFinite() &&
                              sensors.inclination_rate.allFinite();
  if (inclination_ok) {
    const Eigen::Vector3d z_planned =
        targets.upper_body_orientation.normalized() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector2d error = sensors.inclination - model::inclination(z_planned);
    const Eigen::Vector2d rate_error =
        sensors.inclination_rate -
        model::inclination_rate(z_planned, targets.upper_body_angular_velocity);
    const Eigen::Vector2d pd = c.inclination_stiffness.vector().cwiseProduct(error) +
                               c.inclination_damping.vector().cwiseProduct(rate_error);
    s.torque_modification = -clamp_symmetric(pd, c.max_torque_modification.vector());
  }
  distribute(targets, sensors);

  // 4. Foot torque admittance with leak, rate and range saturation.
  const Eigen::Vector2d damping = c.foot_torque_damping.vector();
  for (model::Side side : model::kSides) {
    Eigen::Vector2d rate = -rotation_[side] / c.foot_rotation_time_constant;
    if (s.torque_controlled[side]) {
      const Eigen::Vector2d measured = sensors.sole_wrench[side].torque.head<2>();
      rate += (measured - s.desired_torque[side]).cwiseQuotient(damping);
    }
    rate = clamp_symmetric(rate, c.max_foot_rotation_rate.vector());
    const Eigen::Vector2d next =
        clamp_symmetric(rotation_[side] + tick_s_ * rate, c.max_foot_rotation.vector());
    rotation_rate_[side] = (next - rotation_[side]) / tick_s_;
    rotation_[side] = next;
  }

  // 5b. Swing foot placement feedback.
  s.swing_relative.setZero();
  for (model::Side side : model::kSides) {
    const model::Side other = side == model::kLeft ? model::kRight : model::kLeft;
    Eigen::Vector3d rate = Eigen::Vector3d::Zero();
    const bool swinging = !targets.contact[side] && targets.contact[other];
    if (swinging && c.placement_feedback && inclination_ok &&
        sensors.joint_position.size() == robot_.model.joint_count() &&
        sensors.joint_position.allFinite()) {
      // The measured upper body: the plan's heading, tilted by the measured inclination
      // (rotation about W y by phi_y, then W x by phi_x: the definition of
      // lola/model/inclination.hpp to first order, exact for a single axis).
      const Eigen::Vector3d x_planned =
          targets.upper_body_orientation.normalized() * Eigen::Vector3d::UnitX();
      const double yaw = std::atan2(x_planned.y(), x_planned.x());
      Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
      base.linear() = (Eigen::AngleAxisd(sensors.inclination.x(), Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(sensors.inclination.y(), Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))
                          .toRotationMatrix();
      model::forward_kinematics(robot_.model, data_, base, sensors.joint_position);
      s.swing_relative =
          data_.frame_poses[robot_.description.sole_frames[side]].translation() -
          data_.frame_poses[robot_.description.sole_frames[other]].translation();
      const Eigen::Vector3d wanted =
          targets.feet[side].position - targets.feet[other].position;
      rate = (wanted - s.swing_relative) / c.placement_time_constant;
    } else {
      rate = -placement_[side] / c.placement_fade_time;  // fades out (about 3 fade times)
    }
    const Eigen::Vector3d next = (placement_[side] + tick_s_ * rate)
                                     .cwiseMax(-c.max_placement_correction)
                                     .cwiseMin(c.max_placement_correction);
    placement_rate_[side] = (next - placement_[side]) / tick_s_;
    placement_[side] = next;
  }

  // 5. Height difference from the normal force distribution (double support).
  double height_rate = -height_ / c.height_time_constant;
  if (s.force_distribution_controlled) {
    const double measured =
        sensors.sole_wrench[model::kLeft].force.z() - sensors.sole_wrench[model::kRight].force.z();
    const double desired =
        s.desired_normal_force[model::kLeft] - s.desired_normal_force[model::kRight];
    height_rate += (measured - desired) / c.force_difference_damping;
  }
  height_rate = std::clamp(height_rate, -c.max_height_rate, c.max_height_rate);
  const double next_height = std::clamp(height_ + tick_s_ * height_rate, -c.max_height_difference,
                                        c.max_height_difference);
  height_rate_ = (next_height - height_) / tick_s_;
  height_ = next_height;

  // Output: s x state, with d/dt (s x) = s xdot + sdot x.
  for (model::Side side : model::kSides) {
    const double sign = side == model::kLeft ? 0.5 : -0.5;
    FootModification& foot = s.feet[side];
    foot.rotation = s.fade * rotation_[side];
    foot.rotation_rate = s.fade * rotation_rate_[side] + fade_rate * rotation_[side];
    foot.placement = s.fade * placement_[side];
    foot.placement_rate = s.fade * placement_rate_[side] + fade_rate * placement_[side];
    foot.height = sign * s.fade * height_;
    foot.height_rate = sign * (s.fade * height_rate_ + fade_rate * height_);
  }
  return s;
}

void LocalStabilizer::apply(TaskTargets& targets) const {
  for (model::Side side : model::kSides) {
    const FootModification& m = state_.feet[side];
    FootTarget& foot = targets.feet[side];
    const Eigen::Quaterniond R_WS = foot.orientation.normalized();
    foot.orientation =
        (R_WS * rotation_exp(Eigen::Vector3d(m.rotation.x(), m.rotation.y(), 0.0))).normalized();
    foot.angular_velocity += R_WS * Eigen::Vector3d(m.rotation_rate.x(), m.rotation_rate.y(), 0.0);
    foot.position.z() += m.height;
    foot.linear_velocity.z() += m.height_rate;
    foot.position += m.placement;
    foot.linear_velocity += m.placement_rate;
  }
}

}  // namespace lola::local_stabilizer_ik
