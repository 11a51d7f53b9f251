// The simulated robot: a Bullet btMultiBody (double precision) built from the same
// lola::model::Robot the controllers load, with LOLA-like stiff position-controlled drives,
// compliant rubber soles, and the sensors of the real robot synthesized from the physics.
// No DDS here: simulator/src/node.cpp puts it on the bus as the device.
//
// One step() is one device tick (1 ms, the control period): the drives' PD law and Bullet
// run `physics_substeps` substeps of 1 ms / physics_substeps each (explicit PD at the
// substep rate; see config/lola_sim.yaml for why and tests/unit/sim for the stability test on the
// light links). Sensors are sampled at the end of the tick; a reading that needs a rate of
// change (accelerometer, FTS inertia term) or a force (contact, drive torque) is its mean over
// the tick, i.e. the momentum change or impulse of the tick divided by tick_s.
// simulator/README.md describes the physics and its choices.
//
// Inputs:  set_targets() — drive mode and joint set points, held until the next call;
//          add_push()    — an external force at a point of a link, from a tick for a duration.
// Outputs: readings()    — what the robot's sensors measure (noise and bias, seeded);
//          truth()       — the exact state, for tests and metrics only.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "lola/config/config.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::sim {

/// Ground under the robot. The robot stands at the world origin facing +x.
struct TerrainConfig {
  std::string type = "flat";          // flat | step | soft
  double step_distance = 0.6;         // step: x of the step's edge [m]
  double step_height = 0.0;           // step: height beyond the edge, + up / - down [m]
  double soft_begin = 0.3;            // soft: x where the soft patch begins [m]
  double soft_end = 1.5;              // soft: x where it ends [m]
  double soft_stiffness_scale = 0.2;  // soft: sole stiffness and damping factor on the patch [-]
  template <class V>
  void visit(V& v) {
    v.choice("type", type, {"flat", "step", "soft"}, "ground shape");
    v.field("step_distance", step_distance, "x of the step edge [m]", config::Range{0.05, 20.0});
    v.field("step_height", step_height, "+ up / - down [m]", config::Range{-0.3, 0.3});
    v.field("soft_begin", soft_begin, "x where the soft patch begins [m]",
            config::Range{-20.0, 20.0});
    v.field("soft_end", soft_end, "x where it ends [m]", config::Range{-20.0, 20.0});
    v.field("soft_stiffness_scale", soft_stiffness_scale, "[-]", config::Range{0.01, 1.0});
  }
};

/// When the robot counts as fallen (GroundTruth.fallen).
struct FallDetection {
  double height_ratio = 0.6;          // upper body below this share of its nominal height [-]
  double inclination_limit = 0.6109;  // |inclination| beyond this, about x or y [rad] (35 deg)
  template <class V>
  void visit(V& v) {
    v.field("height_ratio", height_ratio, "share of the nominal base height [-]",
            config::Range{0.1, 1.0});
    v.field("inclination_limit", inclination_limit, "[rad]", config::Range{0.05, 1.57});
  }
};

struct SimulationConfig {
  double tick_s = 0.001;     // device tick = control period [s]
  int physics_substeps = 4;  // Bullet steps (and PD evaluations) per tick [-]
  double gravity = 9.81;     // [m/s^2] along -z; 0 for momentum tests
  uint64_t seed = 1;         // sensor noise seed; same seed, same readings
  bool sensor_noise = true;  // false: readings = physics, no noise and no bias
  // Joint Coulomb friction = coulomb tanh(qdot / this): 76% of it at this speed [rad/s].
  double coulomb_smoothing_velocity = 0.05;
  TerrainConfig terrain;
  FallDetection fall;
  template <class V>
  void visit(V& v) {
    v.field("tick_s", tick_s, "control period [s]", config::Range{1e-4, 0.01});
    v.field("physics_substeps", physics_substeps, "Bullet steps per tick", config::Range{1, 100});
    v.field("gravity", gravity, "[m/s^2]", config::Range{0.0, 20.0});
    v.field("seed", seed, "sensor noise seed");
    v.field("sensor_noise", sensor_noise, "add noise and bias to the readings");
    v.field("coulomb_smoothing_velocity", coulomb_smoothing_velocity,
            "Coulomb friction = c tanh(qdot / this) [rad/s]", config::Range{1e-4, 1.0});
    v.section("terrain", terrain);
    v.section("fall", fall);
  }
};

/// How the drives act.
enum class DriveMode {
  kPosition,  // PD on the set points, torque and speed limited
  kHold,      // PD on the position held when the mode was entered, zero velocity
  kDamp,      // no stiffness: tau = -kd qdot (a safe stop)
  kOff,       // no torque at all (limp; friction only)
};

/// A 6-axis wrench in a sensor frame.
struct Wrench {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // [N]
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // [N m], about the frame origin
};

/// What the device measures at the end of a tick (the DeviceState content).
struct SensorReadings {
  uint64_t tick = 0;
  Eigen::VectorXd joint_position;  // [rad], Model joint order
  Eigen::VectorXd joint_velocity;  // [rad/s]
  // Motor torque at the joint, mean over the tick [N m] (the joint's friction acts on top
  // of it, as on the robot, where it is estimated from the motor current).
  Eigen::VectorXd joint_torque;
  // During the tick the drive was at its torque or speed limit, or the joint on its end stop.
  Eigen::Array<bool, Eigen::Dynamic, 1> joint_at_limit;
  Eigen::Quaterniond imu_orientation = Eigen::Quaterniond::Identity();  // IMU frame in world
  Eigen::Vector3d imu_angular_velocity = Eigen::Vector3d::Zero();       // IMU frame [rad/s]
  // Specific force a - g of the IMU point, mean over the tick, IMU frame [m/s^2].
  Eigen::Vector3d imu_linear_acceleration = Eigen::Vector3d::Zero();
  // FTS reading in each sensor frame [kLeft, kRight]: the wrench the foot (the sensor's body
  // and what it carries) exerts on the leg above, torque about the sensor origin. Standing,
  // force.z > 0: the contact force below minus the weight (and inertia) of the foot.
  std::array<Wrench, 2> foot_wrench;
};

/// The exact state (GroundTruth content). Forces are means over the last tick.
///
/// Inclination of the upper body: the tilt of the base frame's z axis z_B = R_WB e_z against
/// gravity, about world x and y: inclination = [atan2(-z_B.y, z_B.z), atan2(z_B.x, z_B.z)]
/// (a rotation by phi about world x alone gives [phi, 0], about world y alone [0, phi]; yaw
/// does not enter). inclination_rate is its exact time derivative at the base's angular
/// velocity (zdot_B = w_B x z_B).
struct TruthState {
  uint64_t tick = 0;
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();      // X_WB
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();   // world [m/s]
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();  // world [rad/s]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                    // world [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();           // world [m/s]
  Eigen::Vector2d inclination = Eigen::Vector2d::Zero();  // upper body [about x, about y] [rad]
  Eigen::Vector2d inclination_rate = Eigen::Vector2d::Zero();  // [rad/s]
  std::array<Eigen::Vector3d, 2> sole_position;                // sole frame origins, world [m]
  std::array<Eigen::Vector3d, 2> contact_force;   // total ground force on each foot, world [N]
  std::array<Eigen::Vector3d, 2> contact_torque;  // its moment about the sole origin, world [N m]
  Eigen::Vector3d linear_momentum = Eigen::Vector3d::Zero();  // total, world [kg m/s]
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();       // external force acting now [N]
  double kinetic_energy = 0.0;    // of all bodies, drive rotors included [J]
  bool non_foot_contact = false;  // a body other than the feet touches the ground
  bool fallen = false;            // FallDetection, or non_foot_contact
};

/// An external force on a link (sim/push).
struct Push {
  std::string link;                                 // URDF link name (a Model frame)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // application point in the link frame [m]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // world frame [N]
  uint64_t start_tick = 0;                          // first tick it acts on
  uint64_t duration_ticks = 0;                      // ticks it acts for
};

class RobotSimulation {
 public:
  /// Builds the multibody and the ground; throws std::invalid_argument naming what does not
  /// fit (e.g. no sole frames). The robot starts as after reset(nominal posture).
  RobotSimulation(const model::Robot& robot, const SimulationConfig& config);
  ~RobotSimulation();
  RobotSimulation(const RobotSimulation&) = delete;
  RobotSimulation& operator=(const RobotSimulation&) = delete;

  /// Back to tick 0: joints at q (Model joint order), zero velocity, the base placed so that
  /// both soles rest on the ground (model::stance_base_pose, lowered by the soles' static
  /// sinkage under the robot's weight), drives holding q, pushes cleared, the noise generator
  /// reseeded. Throws std::invalid_argument if q has the wrong size or is not finite.
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// The same with the base at X_WB (e.g. in the air, lying on the ground: for tests).
  void reset(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Isometry3d& base_pose);

  /// Drive mode and set points from the next substep on (sizes: Model::joint_count()).
  /// The caller (the device node) has checked them; out-of-range values are still clamped
  /// to the joint limits and rated speeds here, as a real drive's firmware does. The drives
  /// advance the position set point with the velocity set point for one tick, then hold it
  /// (simulator/README.md, Drives). Throws std::invalid_argument for a wrong size or a value
  /// that is not finite.
  void set_targets(DriveMode mode, const Eigen::Ref<const Eigen::VectorXd>& position,
                   const Eigen::Ref<const Eigen::VectorXd>& velocity);

  /// Queues a push; throws std::invalid_argument if the link is unknown or a value is not
  /// finite. Pushes add up while they overlap; a push that started in the past acts for what
  /// remains of it.
  void add_push(const Push& push);

  /// Advances one tick (all substeps); then readings() and truth() are those of tick()+1.
  /// Allocates nothing.
  void step();

  uint64_t tick() const;
  const SensorReadings& readings() const;
  const TruthState& truth() const;
  const model::Robot& robot() const;
  const SimulationConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lola::sim
