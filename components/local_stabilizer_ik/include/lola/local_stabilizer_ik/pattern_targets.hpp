// The walking pattern's sample w(t) (lola_pattern) as the IK's task targets: the one
// translation between the planner's parameterization and the IK's. Both live in the world
// frame W of the plan, so positions and linear motion carry over; what changes is
// - the upper body: roll-pitch-yaw (R_WB = Rz(yaw) Ry(pitch) Rx(roll)) and their Euler rates
//   -> quaternion and angular velocity w_WB (W axes);
// - a foot: sole centre and heading (the sole flat on the ground plane) -> pose of the sole
//   frame, and the yaw rate -> angular velocity about W z;
// - contact: Contact::kStance -> true.
// No allocation.
#pragma once

#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::local_stabilizer_ik {

/// R_WB of roll-pitch-yaw angles (rotation about x by roll, then y by pitch, then z by yaw,
/// all about fixed world axes).
Eigen::Quaterniond rpy_to_quaternion(const Eigen::Vector3d& rpy);
/// Angular velocity w_WB (W axes) [rad/s] of roll-pitch-yaw angles and their rates.
Eigen::Vector3d rpy_rates_to_angular_velocity(const Eigen::Vector3d& rpy,
                                              const Eigen::Vector3d& rpy_rate);

/// Fills every member of `targets` from `sample`.
void to_task_targets(const pattern::PatternSample& sample, TaskTargets& targets);

}  // namespace lola::local_stabilizer_ik
