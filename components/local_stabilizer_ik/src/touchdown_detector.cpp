#include "lola/local_stabilizer_ik/touchdown_detector.hpp"

#include <cmath>

namespace lola::local_stabilizer_ik {
namespace {

double heading(const Eigen::Matrix3d& rotation) {
  return std::atan2(rotation(1, 0), rotation(0, 0));
}

}  // namespace

TouchdownDetector::TouchdownDetector(const model::Robot& robot) : robot_(robot), data_(robot.model) {}

void TouchdownDetector::reset(const TaskTargets& targets) {
  for (int f = 0; f < 2; ++f) {
    in_swing_[f] = !targets.contact[f];
    ground_position_[f] = targets.feet[f].position.head<2>();
    ground_yaw_[f] = heading(targets.feet[f].orientation.toRotationMatrix());
  }
}

bool TouchdownDetector::update(const pattern::PatternSample& sample,
                               const pattern::WalkingPattern& plan, const TaskTargets& executed,
                               const SensorInput& measured, uint64_t tick) {
  bool touchdown = false;
  for (int f = 0; f < 2; ++f) {
    const bool swing = !executed.contact[f];
    if (swing) {
      if (sample.footstep >= 0 && sample.footstep < static_cast<int>(plan.footsteps.size()))
        swing_step_[f] = plan.footsteps[sample.footstep].index;
    } else if (in_swing_[f]) {
      // The sole relative to the other (stance) sole, from the measured posture.
      const int other = 1 - f;
      Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
      if (measured.body_orientation_valid) base.linear() = measured.body_orientation.normalized().toRotationMatrix();
      model::forward_kinematics(robot_.model, data_, base, measured.joint_position);
      const Eigen::Isometry3d& X_s = data_.frame_poses[robot_.description.sole_frames[other]];
      const Eigen::Isometry3d& X_n = data_.frame_poses[robot_.description.sole_frames[f]];
      const Eigen::Isometry3d relative = X_s.inverse(Eigen::Isometry) * X_n;
      // The stance sole's heading on the ground: measured, or chained from its touchdown.
      if (measured.body_orientation_valid) ground_yaw_[other] = heading(X_s.rotation());
      // The stance sole is flat on the ground: the offset and the turn in its own frame are
      // the offset and the turn on the ground, carried into the plane by its heading.
      const double stance_yaw = ground_yaw_[other];
      ground_position_[f] =
          ground_position_[other] + Eigen::Rotation2Dd(stance_yaw) * relative.translation().head<2>();
      ground_yaw_[f] = stance_yaw + heading(relative.rotation());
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
