#include "lola/local_stabilizer_ik/touchdown_detector.hpp"

#include <cmath>

namespace lola::local_stabilizer_ik {
namespace {

double heading(const Eigen::Matrix3d& rotation) {
  return std::atan2(rotation(1, 0), rotation(0, 0));
}

}  // namespace

TouchdownDetector::TouchdownDetector(const model::Robot& robot, double load_threshold_n,
                                     double drag_threshold_m)
    : robot_(robot),
      data_(robot.model),
      load_threshold_n_(load_threshold_n),
      drag_threshold_m_(drag_threshold_m) {}

void TouchdownDetector::odometry(int f, const SensorInput& measured, Eigen::Vector2d& position,
                                 double& yaw) {
  // The sole relative to the other (stance) sole, from the measured posture.
  const int other = 1 - f;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  if (measured.body_orientation_valid)
    base.linear() = measured.body_orientation.normalized().toRotationMatrix();
  model::forward_kinematics(robot_.model, data_, base, measured.joint_position);
  const Eigen::Isometry3d& X_s = data_.frame_poses[robot_.description.sole_frames[other]];
  const Eigen::Isometry3d& X_n = data_.frame_poses[robot_.description.sole_frames[f]];
  const Eigen::Isometry3d relative = X_s.inverse(Eigen::Isometry) * X_n;
  // The stance sole's heading on the ground: measured, or chained from its touchdown.
  if (measured.body_orientation_valid) ground_yaw_[other] = heading(X_s.rotation());
  // The stance sole is flat on the ground: the offset and the turn in its own frame are
  // the offset and the turn on the ground, carried into the plane by its heading.
  const double stance_yaw = ground_yaw_[other];
  position =
      ground_position_[other] + Eigen::Rotation2Dd(stance_yaw) * relative.translation().head<2>();
  yaw = stance_yaw + heading(relative.rotation());
}

void TouchdownDetector::reset(const TaskTargets& targets) {
  for (int f = 0; f < 2; ++f) {
    in_swing_[f] = !targets.contact[f];
    ground_position_[f] = targets.feet[f].position.head<2>();
    ground_yaw_[f] = heading(targets.feet[f].orientation.toRotationMatrix());
    landed_[f] = false;
  }
}

bool TouchdownDetector::update(const pattern::PatternSample& sample,
                               const pattern::WalkingPattern& plan, const TaskTargets& executed,
                               const SensorInput& measured, uint64_t tick) {
  bool touchdown = false;
  for (int f = 0; f < 2; ++f) {
    const bool swing = !executed.contact[f];
    if (swing) {
      if (!in_swing_[f]) landed_[f] = false;
      bool landing = false;  // in the second half of the planned swing (not its liftoff)
      if (sample.footstep >= 0 && sample.footstep < static_cast<int>(plan.footsteps.size())) {
        const pattern::Footstep& step = plan.footsteps[static_cast<std::size_t>(sample.footstep)];
        swing_step_[f] = step.index;
        landing = plan.time_of(tick) >= 0.5 * (step.t_liftoff_s + step.t_touchdown_s);
      }
      // It carries the robot now (at least the threshold, and more than the stance foot): from
      // here on it is the foot that stands still, and the other one may be dragged.
      const int o = 1 - f;
      const auto loaded = [&](int side) {
        return measured.sole_wrench_valid[side] &&
               measured.sole_wrench[side].force.z() >= load_threshold_n_;
      };
      const bool carries = loaded(f) && measured.sole_wrench_valid[o] &&
                           measured.sole_wrench[f].force.z() >= measured.sole_wrench[o].force.z();
      if (!landed_[f] && landing && carries) {
        odometry(f, measured, landed_position_[f], landed_yaw_[f]);
        landed_[f] = true;
        stance_unloaded_[f] = false;
      }
      // After that the stance foot let go of the ground: it may have been dragged since.
      if (landed_[f] && !loaded(o)) stance_unloaded_[f] = true;
    } else if (in_swing_[f]) {
      Eigen::Vector2d position;
      double yaw = 0.0;
      odometry(f, measured, position, yaw);
      // A stance foot that let go of the ground and moved by more than the two readings
      // differ without a drag: it was dragged, the reading at the take-over counts.
      const bool dragged = landed_[f] && stance_unloaded_[f] &&
                           (position - landed_position_[f]).norm() > drag_threshold_m_;
      ground_position_[f] = dragged ? landed_position_[f] : position;
      ground_yaw_[f] = dragged ? landed_yaw_[f] : yaw;
      last_.side = f;
      last_.step_index = swing_step_[f];
      last_.tick = tick;
      last_.position = Eigen::Vector3d(ground_position_[f].x(), ground_position_[f].y(),
                                       executed.feet[f].position.z());
      last_.yaw = ground_yaw_[f];
      ++count_;
      touchdown = true;
    }
    in_swing_[f] = swing;
  }
  return touchdown;
}

}  // namespace lola::local_stabilizer_ik
