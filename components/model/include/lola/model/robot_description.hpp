// What the URDF cannot say about the robot, from config/robot/lola.yaml: the joint order of
// the bus, named postures, which frames carry the IMU, the force/torque sensors and the
// soles, the sole's size, sensor noise and bias, the sole contact model and the drive
// model. load_robot() reads it together with the URDF and checks each name against the
// Model, so a typo is refused at start-up with file, line and key, never found at run time.
//
// The parameter structs list their fields once (lola_config's visit()), with defaults that
// are LOLA's figures (config/robot/README.md gives their sources) and units in the comments.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/model/model.hpp"

namespace lola::model {

/// Index of a foot in per-foot arrays, as lola_msgs RobotConstants LEFT / RIGHT.
enum Side : int { kLeft = 0, kRight = 1 };
inline constexpr std::array<Side, 2> kSides = {kLeft, kRight};

/// A per-axis vector parameter, written {x: .., y: .., z: ..} in YAML.
struct Vector3Parameter {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  Eigen::Vector3d vector() const { return {x, y, z}; }
  template <class V>
  void visit(V& v) {
    v.field("x", x);
    v.field("y", y);
    v.field("z", z);
  }
};

/// IMU on the upper body: fused orientation, gyro rate, accelerometer specific force. Each
/// reading = true value + bias + white Gaussian noise of the given standard deviation, per
/// axis, in the IMU frame, sampled at the device rate (1 kHz).
struct ImuNoise {
  double orientation_std = 1.0e-3;       // per axis, as a small rotation vector [rad]
  double angular_velocity_std = 1.0e-3;  // [rad/s]
  Vector3Parameter angular_velocity_bias{1.0e-5, -1.0e-5, 1.0e-5};  // [rad/s]
  double linear_acceleration_std = 0.02;                            // [m/s^2]
  Vector3Parameter linear_acceleration_bias{0.01, -0.01, 0.01};     // [m/s^2]
  template <class V>
  void visit(V& v) {
    v.field("orientation_std", orientation_std, "per axis [rad]", config::Range{0.0, 0.1});
    v.field("angular_velocity_std", angular_velocity_std, "[rad/s]", config::Range{0.0, 1.0});
    v.section("angular_velocity_bias", angular_velocity_bias, "[rad/s]");
    v.field("linear_acceleration_std", linear_acceleration_std, "[m/s^2]",
            config::Range{0.0, 10.0});
    v.section("linear_acceleration_bias", linear_acceleration_bias, "[m/s^2]");
  }
};

/// 6-axis force/torque sensor of each foot: wrench in the sensor frame, per axis.
struct ForceTorqueNoise {
  double force_std = 0.5;                       // [N]
  double torque_std = 0.02;                     // [N m]
  Vector3Parameter force_bias{0.0, 0.0, 1.0};   // [N]
  Vector3Parameter torque_bias{0.0, 0.0, 0.0};  // [N m]
  template <class V>
  void visit(V& v) {
    v.field("force_std", force_std, "[N]", config::Range{0.0, 100.0});
    v.field("torque_std", torque_std, "[N m]", config::Range{0.0, 10.0});
    v.section("force_bias", force_bias, "[N]");
    v.section("torque_bias", torque_bias, "[N m]");
  }
};

/// Joint sensors: link-side angle encoder, velocity, torque estimated from motor current.
struct JointSensorNoise {
  double position_std = 2.0e-5;  // [rad]
  double velocity_std = 2.0e-3;  // [rad/s]
  double torque_std = 0.5;       // [N m]
  template <class V>
  void visit(V& v) {
    v.field("position_std", position_std, "[rad]", config::Range{0.0, 0.1});
    v.field("velocity_std", velocity_std, "[rad/s]", config::Range{0.0, 10.0});
    v.field("torque_std", torque_std, "[N m]", config::Range{0.0, 100.0});
  }
};

struct SensorNoise {
  ImuNoise imu;
  ForceTorqueNoise fts;
  JointSensorNoise joints;
  template <class V>
  void visit(V& v) {
    v.section("imu", imu);
    v.section("fts", fts);
    v.section("joints", joints);
  }
};

/// The sole rectangle of one foot, centred on the sole frame (z up, on the sole's bottom
/// surface, x forward), split by the toe joint into the heel segment (on the foot body) and
/// the toe segment in front of it. At q_toe = 0 both are flat and form one rectangle.
struct SoleGeometry {
  double length = 0.22;      // heel edge to toe tip, along x [m]
  double width = 0.10;       // along y [m]
  double toe_length = 0.06;  // toe segment, in front of the toe joint [m]
  double heel_length() const { return length - toe_length; }  // [m]
  template <class V>
  void visit(V& v) {
    v.field("length", length, "heel edge to toe tip [m]", config::Range{0.05, 0.5});
    v.field("width", width, "[m]", config::Range{0.02, 0.3});
    v.field("toe_length", toe_length, "toe segment [m]", config::Range{0.0, 0.2});
  }
};

/// Compliant contact of one sole with the ground (rubber sole), as unilateral
/// spring-dampers normal to the ground plus Coulomb friction. The figures are for the whole
/// sole of one foot; a contact model with N points gives each its share (area-weighted: a
/// quarter per corner of one rectangle).
struct SoleContact {
  double stiffness = 3.0e5;  // normal stiffness [N/m]
  double damping = 4.0e3;    // normal damping [N s/m]
  double friction = 0.9;     // Coulomb coefficient (static = kinetic) [-]
  template <class V>
  void visit(V& v) {
    v.field("stiffness", stiffness, "normal, whole sole [N/m]", config::Range{1.0e3, 1.0e8});
    v.field("damping", damping, "normal, whole sole [N s/m]", config::Range{0.0, 1.0e6});
    v.field("friction", friction, "Coulomb coefficient", config::Range{0.0, 3.0});
  }
};

/// Position-controlled drive of one joint (LOLA's cascaded servo seen from the joint):
///   tau = clamp(kp (q_d - q) + kd (qdot_d - qdot), -effort, effort)
///         - viscous_friction qdot - coulomb_friction sign(qdot)
/// with the torque and speed limits of the joint's URDF <limit> (JointDrive below), and the
/// rotor's reflected inertia `armature` added to the joint-space inertia of the joint.
struct DriveParameters {
  double kp = 0.0;                // position gain [N m/rad]
  double kd = 0.0;                // velocity gain [N m s/rad]
  double viscous_friction = 0.0;  // [N m s/rad]
  double coulomb_friction = 0.0;  // [N m]
  double armature = 0.0;          // reflected rotor inertia, J_rotor * ratio^2 [kg m^2]
  template <class V>
  void visit(V& v) {
    v.required("kp", kp, "position gain [N m/rad]", config::Range{0.0, 1.0e7});
    v.required("kd", kd, "velocity gain [N m s/rad]", config::Range{0.0, 1.0e5});
    v.required("viscous_friction", viscous_friction, "[N m s/rad]", config::Range{0.0, 1.0e3});
    v.required("coulomb_friction", coulomb_friction, "[N m]", config::Range{0.0, 1.0e3});
    v.required("armature", armature, "reflected rotor inertia [kg m^2]", config::Range{0.0, 100.0});
  }
};

/// Joints that share drive parameters (lola.yaml `drives:` entries).
struct DriveGroup {
  std::string name;
  std::vector<JointIndex> joints;
  DriveParameters parameters;
};

/// The drive of one joint, resolved: its group's parameters and the URDF limits.
struct JointDrive {
  int group = 0;  // index into RobotDescription::drive_groups
  DriveParameters parameters;
  double torque_limit = 0.0;    // the joint's URDF effort limit [N m]
  double velocity_limit = 0.0;  // the joint's URDF velocity limit [rad/s]
};

/// A named joint configuration (Model joint order) [rad].
struct Posture {
  std::string name;
  Eigen::VectorXd q;
};

struct RobotDescription {
  std::string source;             // the YAML file it was read from
  std::vector<Posture> postures;  // in file order; "nominal" is always there
  FrameIndex imu_frame = kNoIndex;
  std::array<FrameIndex, 2> fts_frames{kNoIndex, kNoIndex};   // [kLeft, kRight]
  std::array<FrameIndex, 2> sole_frames{kNoIndex, kNoIndex};  // [kLeft, kRight]
  SoleGeometry sole;
  SoleContact contact;
  SensorNoise noise;
  std::vector<DriveGroup> drive_groups;  // in file order
  std::vector<JointDrive> drives;        // one per joint, Model joint order

  /// The posture of that name; throws std::out_of_range listing the known ones.
  const Posture& posture(std::string_view name) const;
  const Eigen::VectorXd& nominal_posture() const { return posture("nominal").q; }
};

/// The immutable robot: kinematic tree and description, loaded and cross-checked together.
struct Robot {
  Model model;
  RobotDescription description;
};

/// Reads lola.yaml, then the URDF in its joint order, then checks the rest of the YAML
/// against the model. Throws ModelError ("FILE:LINE: key: problem") for a missing or
/// malformed file, any URDF problem of Model::from_urdf_file(), an unknown or duplicate
/// joint, an actuated joint missing from joint_order or from the drive groups, an unknown
/// frame, a posture outside the joint limits, and unknown keys or out-of-range values.
Robot load_robot(const std::string& urdf_path, const std::string& description_path);

}  // namespace lola::model
