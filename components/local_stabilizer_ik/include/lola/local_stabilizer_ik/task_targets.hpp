// The plain inputs and outputs of the local stabilizer and the whole-body IK, one set per
// 1 kHz tick. No DDS and no pattern library here: the node fills TaskTargets from the
// evaluated walking pattern w_mod(t) = w_id(t) + Delta w(t) (paper eq. (23)) and SensorInput
// from the hal's `sensors` (or the observer's estimate), and sends JointSetpoint on
// control/joint_command.
//
// Frames and units (those of lola_model):
// - W: the world frame of the plan, x forward, y left, z up, gravity along -z. Every
//   position, orientation, linear and angular velocity of TaskTargets is expressed in W.
// - Sole frame S_i of foot i (lola.yaml frames.sole): origin at the centre of the sole
//   rectangle on its bottom surface, x forward, z up out of the sole. The foot pose task is
//   the pose X_WS of that frame.
// - Upper body: the floating base of the model (the URDF root, LOLA's pelvis with the IMU).
// - Per-foot arrays are indexed by lola::model::Side (kLeft = 0, kRight = 1), as the bus.
// - SI units: m, rad, s, N, N m.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace lola::local_stabilizer_ik {

/// Number of task coordinates of the whole-body IK: CoM (3), upper-body orientation (3),
/// left foot pose (6), right foot pose (6), toe angles (2).
inline constexpr int kTaskDimension = 20;

/// Desired motion of one sole frame, in W.
struct FootTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // sole frame origin p_WS [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // R_WS (unit quaternion)
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // d/dt p_WS [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // w_WS, W axes [rad/s]
};

/// The task-space set point of one tick: the ideal or modified walking pattern w(t).
struct TaskTargets {
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();  // c [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  // cdot [m/s]
  // cddot [m/s^2]: not an IK task; the local stabilizer derives the ideal ZMP, hence the
  // ideal foot torques and force distribution, from it (a LIPM-based planner has it).
  Eigen::Vector3d com_acceleration = Eigen::Vector3d::Zero();
  Eigen::Quaterniond upper_body_orientation = Eigen::Quaterniond::Identity();  // R_WB
  Eigen::Vector3d upper_body_angular_velocity = Eigen::Vector3d::Zero();       // w_WB [rad/s]
  std::array<FootTarget, 2> feet;                                              // [kLeft, kRight]
  std::array<double, 2> toe_angle{0.0, 0.0};  // toe joint angle [rad] (negative = toe up)
  std::array<double, 2> toe_rate{0.0, 0.0};   // [rad/s]
  // Planned contact per foot: true while the plan has the sole on the ground (stance).
  std::array<bool, 2> contact{true, true};
};

/// True if every number of `targets` is finite (the IK refuses anything else).
inline bool all_finite(const TaskTargets& targets) {
  bool finite = targets.com_position.allFinite() && targets.com_velocity.allFinite() &&
                targets.com_acceleration.allFinite() &&
                targets.upper_body_orientation.coeffs().allFinite() &&
                targets.upper_body_angular_velocity.allFinite();
  for (int side = 0; side < 2; ++side) {
    const FootTarget& foot = targets.feet[side];
    finite = finite && foot.position.allFinite() && foot.orientation.coeffs().allFinite() &&
             foot.linear_velocity.allFinite() && foot.angular_velocity.allFinite() &&
             std::isfinite(targets.toe_angle[side]) && std::isfinite(targets.toe_rate[side]);
  }
  return finite;
}

/// A measured contact wrench of one foot, in its sole frame S (origin at the sole centre):
/// the wrench the parts below the force/torque sensor exert on the robot above it, i.e.
/// the ground reaction minus the weight and inertia of the foot below the sensor (the hal's
/// SensorState.foot_wrench). Standing, force.z() > 0, and a centre of pressure at (x, y) in
/// S gives torque = (y f_z, -x f_z, .).
struct FootWrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // [N], S axes
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // [N m], S axes, about the S origin
};

/// The measurements of one tick.
struct SensorInput {
  // Measured joint angles q [rad], Model joint order (size Model::joint_count(); the node
  // sizes it once). Read by LocalStabilizerIk::resynchronize() only: the IK integrates its
  // own set points, it does not servo the measured posture.
  Eigen::VectorXd joint_position;
  // Upper-body inclination phi_m w.r.t. gravity and its rate (lola/model/inclination.hpp):
  // [about W x (lateral, roll), about W y (sagittal, pitch)] [rad], [rad/s]. The observer's
  // estimate when it is fresh, else the hal's measurement.
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();
  Eigen::Vector2d inclination_rate = Eigen::Vector2d::Zero();
  bool inclination_valid = false;
  // Upper-body (IMU) orientation w.r.t. the gravity-aligned world, the hal's imu_orientation:
  // its heading tells a stance foot's yaw on the ground (TouchdownDetector).
  Eigen::Quaterniond body_orientation = Eigen::Quaterniond::Identity();
  bool body_orientation_valid = false;
  std::array<FootWrench, 2> sole_wrench;  // [kLeft, kRight]
  std::array<bool, 2> sole_wrench_valid{false, false};
  std::array<bool, 2> contact{false, false};  // measured contact flags (hal, with hysteresis)
};

/// Joint set points of one tick, Model joint order: q_d and qdot_d, with q_d(k) =
/// q_d(k-1) + tick * qdot_d(k) exactly (qdot_d comes from the differential IK; it is not
/// a finite difference of q_d).
struct JointSetpoint {
  Eigen::VectorXd position;  // q_d [rad]
  Eigen::VectorXd velocity;  // qdot_d [rad/s]
};

}  // namespace lola::local_stabilizer_ik
