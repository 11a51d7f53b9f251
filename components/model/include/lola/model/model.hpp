// The robot's kinematic tree and mass properties, parsed once from a URDF (urdfdom) and
// immutable afterwards: bodies, actuated joints, named frames, limits, inertias and the
// collision geometry. Per-evaluation results (poses, CoM, Jacobians) live in
// lola::model::Data (kinematics.hpp): the Model/Data split of Pinocchio, so that one Model is
// shared by every thread and every Data is preallocated once.
//
// Conventions (every header of this library uses them):
// - Units SI: m, kg, rad, s, N, N m.
// - World frame W: x forward, y left, z up, gravity along -z.
// - Floating base: the URDF's root link (LOLA: the pelvis, which carries the IMU).
// - Bodies: one per link moved by an actuated joint, plus the base. A link attached by a fixed
//   joint is not a body: its mass and collision geometry are lumped into the body it is fixed
//   to, and it becomes a frame on that body.
// - Body frame = the URDF link frame = the frame of the joint that moves it (URDF: the child
//   link's frame is the joint frame). At q = 0 the body sits at `Joint::placement` in its
//   parent; the joint rotates it by q about `Joint::axis`, axis expressed in the body frame.
// - Joint order = the order of q, of every joint array on the bus, and of the joint columns
//   of the Jacobians: the order given to load_model() (lola.yaml's joint_order), else the
//   order of the joints in the URDF document.
// - Poses are Eigen::Isometry3d X_AB: frame B expressed in frame A (p_A = X_AB * p_B).
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lola/config/config.hpp"

namespace lola::model {

using BodyIndex = int;   // index into Model::bodies(); the base is body 0
using JointIndex = int;  // index into Model::joints() = index into q
using FrameIndex = int;  // index into Model::frames()
inline constexpr BodyIndex kBaseBody = 0;
inline constexpr int kNoIndex = -1;  // the base's parent body and joint
inline constexpr int kBaseDofs = 6;  // base twist: linear then angular velocity

/// A robot file that cannot be used: missing, malformed, or physically inconsistent.
/// what() reads "FILE:LINE: ELEMENT: problem" (":LINE" when the source gives one), e.g.
/// "lola.urdf:57: link 'l_thigh': inertia is not positive definite (...)". It is a
/// ConfigError, so a process that refuses bad config files catches both the same way.
class ModelError : public config::ConfigError {
 public:
  ModelError(std::string file, int line, std::string element, const std::string& problem)
      : ConfigError(std::move(file), line, std::move(element), problem) {}
  /// The same error raised by the YAML reader (lola_config), as the model's type.
  explicit ModelError(const config::ConfigError& error) : ConfigError(error) {}
};

/// Mass properties of a rigid body, in its body frame.
struct BodyInertia {
  double mass = 0.0;                                     // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();         // centre of mass, body frame [m]
  Eigen::Matrix3d rotational = Eigen::Matrix3d::Zero();  // about the CoM, body axes [kg m^2]
};

/// Limits of an actuated joint (URDF <limit>): the mechanism's range and the drive's rating.
struct JointLimits {
  double lower = 0.0;     // [rad]
  double upper = 0.0;     // [rad]
  double velocity = 0.0;  // max |qdot| [rad/s]
  double effort = 0.0;    // max |torque| [N m]
};

/// An actuated revolute joint.
struct Joint {
  std::string name;
  BodyIndex parent = kNoIndex;  // body the joint is mounted on
  BodyIndex child = kNoIndex;   // body it moves
  // Pose of the joint frame (= the child body frame at q = 0) in the parent body frame [m].
  // Includes any fixed links between the parent body and the joint.
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit rotation axis, in the joint frame
  JointLimits limits;
};

/// Collision geometry of a body (URDF <collision>), for the simulator's contact model.
struct CollisionShape {
  enum class Type { kBox, kCylinder, kSphere };
  Type type = Type::kBox;
  // Pose of the shape in the body frame; a cylinder's axis is the shape frame's z.
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // kBox: full extents along x, y, z [m]
  double radius = 0.0;                                 // kCylinder, kSphere [m]
  double length = 0.0;                                 // kCylinder: along its axis [m]
};

/// A rigid body of the tree (the base or a link moved by one actuated joint).
struct Body {
  std::string name;             // URDF link name
  BodyIndex parent = kNoIndex;  // kNoIndex for the base
  JointIndex joint = kNoIndex;  // the joint that moves it; kNoIndex for the base
  BodyInertia inertia;          // including the fixed links lumped into it
  std::vector<CollisionShape> collisions;
  // Bodies are stored depth-first (parents before children), so the subtree of body b, b
  // included, is the index range [b, subtree_end).
  BodyIndex subtree_end = 0;
};

/// A named frame rigidly attached to a body: every URDF link (bodies and fixed links).
struct Frame {
  std::string name;  // URDF link name
  BodyIndex body = kBaseBody;
  Eigen::Isometry3d placement = Eigen::Isometry3d::Identity();  // X_BF, in the body frame [m]
};

class Model {
 public:
  /// Parses a URDF file. `joint_order` names every actuated joint exactly once and defines the
  /// order of q; empty means the joints' order in the URDF document. Supported: revolute and
  /// fixed joints, box/cylinder/sphere collision geometry; one root link (the floating base).
  /// Throws ModelError naming the file, the element and its line for a missing or malformed
  /// file, an unsupported element, a non-physical inertia (mass <= 0, inertia not positive
  /// definite or violating the triangle inequality), bad limits, or a joint order that does
  /// not list exactly the URDF's actuated joints.
  static Model from_urdf_file(const std::string& path,
                              const std::vector<std::string>& joint_order = {});
  /// The same from URDF text; `source_name` stands for the file in error messages.
  static Model from_urdf_string(const std::string& xml, const std::string& source_name,
                                const std::vector<std::string>& joint_order = {});

  const std::string& name() const { return name_; }      // the URDF <robot name>
  const std::string& source() const { return source_; }  // file (or source name) it came from

  int joint_count() const { return static_cast<int>(joints_.size()); }  // n = size of q
  int velocity_count() const { return kBaseDofs + joint_count(); }      // 6 + n = Jacobian columns
  const std::vector<Body>& bodies() const { return bodies_; }
  const std::vector<Joint>& joints() const { return joints_; }
  const std::vector<Frame>& frames() const { return frames_; }

  double total_mass() const { return total_mass_; }  // [kg]
  /// Mass of body b and all bodies it carries (its subtree) [kg].
  double subtree_mass(BodyIndex body) const { return subtree_masses_[body]; }

  /// Name lookups, for setup code (linear search): nullopt / std::out_of_range if unknown.
  std::optional<JointIndex> find_joint(std::string_view name) const;
  std::optional<FrameIndex> find_frame(std::string_view name) const;
  JointIndex joint_index(std::string_view name) const;
  FrameIndex frame_index(std::string_view name) const;

 private:
  friend class ModelBuilder;  // src/urdf_loader.cpp
  Model() = default;

  std::string name_;
  std::string source_;
  std::vector<Body> bodies_;
  std::vector<Joint> joints_;
  std::vector<Frame> frames_;
  std::vector<double> subtree_masses_;
  double total_mass_ = 0.0;
};

}  // namespace lola::model
