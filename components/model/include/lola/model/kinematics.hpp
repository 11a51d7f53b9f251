// Position-level kinematics of the floating-base tree: body and frame poses, centre of mass,
// frame and CoM Jacobians, mass below a frame. For the 1 kHz loops of the simulator, the
// observer and the IK: every function here works in a Data preallocated for its Model and
// allocates nothing (tests/unit/model checks it with a counting operator new).
//
// Configuration: base pose X_WB (the root body in the world) and joint angles q (Model joint
// order). Generalized velocity (size Model::velocity_count() = 6 + n):
//
//   v = [ v_B ; w_B ; qdot ]   v_B: linear velocity of the base frame origin, world axes [m/s]
//                              w_B: angular velocity of the base, world axes [rad/s]
//                              qdot: joint rates, Model joint order [rad/s]
//
// Note v_B, w_B are world-aligned (Bullet's base velocity, a robot's IMU rate rotated to the
// world), not Pinocchio's body-frame free-flyer velocity.
//
// Frame Jacobian J (6 x (6 + n)): [ pdot_F ; w_F ] = J v, the linear velocity of the frame
// origin then the angular velocity of the frame, both in world axes ("LOCAL_WORLD_ALIGNED").
// Column blocks: base linear [I; 0], base angular [-[p_F - p_B]x; I], joint j
// [a_j x (p_F - o_j); a_j] for each joint between the base and the frame (zero elsewhere),
// a_j the joint axis and o_j the joint origin in the world.
//
// CoM Jacobian (3 x (6 + n)): cdot = J_com v, world axes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "lola/model/model.hpp"

namespace lola::model {

/// Results of forward_kinematics() for one Model. Construct once per Model (allocates), then
/// reuse: the functions below only overwrite it. Members are written by forward_kinematics()
/// only; they are valid for the configuration of the last call.
struct Data {
  explicit Data(const Model& model);

  std::vector<Eigen::Isometry3d> body_poses;      // X_WB per body (Model::bodies() order)
  std::vector<Eigen::Isometry3d> frame_poses;     // X_WF per frame (Model::frames() order)
  std::vector<Eigen::Vector3d> joint_axes;        // a_j: unit axis in the world, per joint
  std::vector<Eigen::Vector3d> joint_origins;     // o_j: joint frame origin in the world [m]
  std::vector<Eigen::Vector3d> body_coms;         // CoM of each body in the world [m]
  std::vector<Eigen::Vector3d> subtree_coms;      // CoM of each body's subtree in the world [m]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // CoM of the whole robot in the world [m]
};

/// Mass and CoM of a set of bodies.
struct MassProperties {
  double mass = 0.0;                              // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // in the world [m]
};

/// Poses of all bodies and frames, joint axes and origins, body/subtree/total CoM, for the
/// base pose X_WB and joint angles q (size Model::joint_count(), Model joint order [rad]).
/// Pass q as an Eigen vector or Map (an expression would be evaluated into a temporary).
/// Throws std::invalid_argument if q or data does not fit the model (a programming error).
void forward_kinematics(const Model& model, Data& data, const Eigen::Isometry3d& base_pose,
                        const Eigen::Ref<const Eigen::VectorXd>& q);

/// Frame Jacobian (layout in the file comment) at the configuration of the last
/// forward_kinematics(). `jacobian` must be 6 x Model::velocity_count().
void frame_jacobian(const Model& model, const Data& data, FrameIndex frame,
                    Eigen::Ref<Eigen::MatrixXd> jacobian);

/// CoM Jacobian (3 x Model::velocity_count()) at the last forward_kinematics().
void com_jacobian(const Model& model, const Data& data, Eigen::Ref<Eigen::MatrixXd> jacobian);

/// Mass and CoM of everything the frame's body carries: that body and all its descendants
/// (for an FTS frame on the foot: the foot and the toe segment). In static equilibrium the
/// sensor of that frame reads the contact wrench below it minus this weight.
MassProperties subtree_mass_properties(const Model& model, const Data& data, FrameIndex frame);

/// Inertia about joint j's axis of all bodies it moves [kg m^2], at the last
/// forward_kinematics(): the load a stiff drive sees while the other joints hold, i.e. the
/// diagonal entry M_jj of the fixed-base joint-space mass matrix (drive armature excluded).
double joint_outboard_inertia(const Model& model, const Data& data, JointIndex joint);

/// The base pose that puts the robot in posture q on flat ground: the midpoint of the two
/// sole frames at the world origin and their mean orientation aligned with the world (for a
/// posture with both soles flat and level, e.g. the nominal one: both on z = 0). Leaves
/// `data` evaluated at the returned pose.
Eigen::Isometry3d stance_base_pose(const Model& model, Data& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& q, FrameIndex left_sole,
                                   FrameIndex right_sole);

}  // namespace lola::model
