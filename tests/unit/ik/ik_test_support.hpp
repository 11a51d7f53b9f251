// Shared helpers of the IK and local stabilizer tests: the LOLA robot, reachable targets from
// forward kinematics, random postures within the limits, smooth trajectories.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <string>

#include "lola/local_stabilizer_ik/task_kinematics.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::local_stabilizer_ik::testing {

/// The robot of config/robot, loaded once per test executable.
inline const model::Robot& lola_robot() {
  static const model::Robot robot = model::load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                                                      std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  return robot;
}

/// The nominal posture standing on z = 0 (soles level, their midpoint at the origin).
inline Eigen::Isometry3d nominal_stance(const model::Robot& robot) {
  model::Data data(robot.model);
  return model::stance_base_pose(robot.model, data, robot.description.nominal_posture(),
                                 robot.description.sole_frames[model::kLeft],
                                 robot.description.sole_frames[model::kRight]);
}

/// Task values (zero velocities) of the configuration (X_WB, q): reachable by construction.
inline TaskTargets targets_of(const model::Robot& robot, const Eigen::Isometry3d& base,
                              const Eigen::VectorXd& q) {
  TaskKinematics kinematics(robot);
  kinematics.evaluate(base, q);
  TaskTargets targets;
  kinematics.task_values(targets);
  return targets;
}

/// Max |x_d - x(q)| over the 20 task coordinates at (X_WB, q).
inline double task_error_norm(TaskKinematics& kinematics, const Eigen::Isometry3d& base,
                              const Eigen::VectorXd& q, const TaskTargets& targets) {
  kinematics.evaluate(base, q);
  TaskVector error;
  kinematics.task_error(targets, error);
  return error.cwiseAbs().maxCoeff();
}

/// The nominal posture with every joint moved by up to +-spread [rad], kept `inset` inside
/// its limits.
inline Eigen::VectorXd random_posture(const model::Robot& robot, std::mt19937_64& random,
                                      double spread, double inset) {
  std::uniform_real_distribution<double> offset(-spread, spread);
  Eigen::VectorXd q = robot.description.nominal_posture();
  for (int j = 0; j < robot.model.joint_count(); ++j) {
    const model::JointLimits& limits = robot.model.joints()[j].limits;
    q[j] = std::clamp(q[j] + offset(random), limits.lower + inset, limits.upper - inset);
  }
  return q;
}

/// Quintic rest-to-rest blend from 0 to 1 over [0, duration]: value, rate, acceleration.
struct Quintic {
  double value = 0.0;
  double rate = 0.0;
  double acceleration = 0.0;
};
inline Quintic quintic(double t, double duration) {
  const double u = std::clamp(t / duration, 0.0, 1.0);
  return {u * u * u * (10.0 + u * (-15.0 + 6.0 * u)),
          30.0 * u * u * (1.0 - u) * (1.0 - u) / duration,
          60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration)};
}

/// True if every joint of q is within its limits less `margin`.
inline bool within_limits(const model::Robot& robot, const Eigen::VectorXd& q, double margin) {
  for (int j = 0; j < robot.model.joint_count(); ++j) {
    const model::JointLimits& limits = robot.model.joints()[j].limits;
    if (!(q[j] >= limits.lower + margin && q[j] <= limits.upper - margin)) return false;
  }
  return true;
}

}  // namespace lola::local_stabilizer_ik::testing
