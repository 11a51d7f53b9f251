// LOLA's stiff position-controlled joint drives, seen from the joint (model::DriveParameters):
// an explicit PD law evaluated at every physics substep and applied as a joint torque, with
// the drive's torque limit and speed limit, joint friction, and the mechanical end stops.
//
//   motor = clamp(kp (q_d(t) - q) + kd (qdot_d - qdot), -effort, effort)   kPosition
//           (q_d = the position held when the mode was entered, qdot_d = 0)  kHold
//           clamp(-kd qdot, -effort, effort)                                 kDamp
//           0                                                                kOff
//   set point: between two set points (one per tick) the drive advances the position set
//           point with the commanded velocity, q_d(t) = q_d + qdot_d (t - t_set), for at
//           most one tick (first-order hold, as an interpolating servo does), then holds it.
//           Without it the stiff drives' torque would saw by kp qdot_d tick_s at the set
//           point rate (85 N m at the ankle swinging at 5.7 rad/s) and shake the light links.
//   speed limit: a motor torque that drives the joint in its direction of motion fades
//           linearly from full at the rated speed to 0 at 110% of it (the motor's
//           torque-speed line near its no-load speed); braking torque is never reduced, so
//           the drive cannot accelerate a joint much past its rating but always stops it.
//   friction = -viscous qdot - coulomb tanh(qdot / v_s): Coulomb friction smoothed below
//           v_s (SimulationConfig::coulomb_smoothing_velocity) so that a joint at rest does
//           not chatter between +-coulomb from one substep to the next; acts in every mode.
//   end stop = a unilateral spring-damper beyond each joint limit: stiffness effort / 10 mrad
//           (the stop takes the drive's full torque within 10 mrad), damping ratio 0.7 on the
//           inertia the joint moves in the nominal posture; pushes out, never pulls in.
//   joint torque = motor + friction + end stop.
//
// `motor` is what the drive's current measures (SensorReadings::joint_torque).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lola/model/robot_description.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::sim {

class JointDrives {
 public:
  /// `set_point_period`: the time between set points (the tick) [s]. Throws
  /// std::invalid_argument if the description has no drive per joint.
  JointDrives(const model::Robot& robot, double coulomb_smoothing_velocity,
              double set_point_period);

  /// Mode and set points (Model joint order), clamped to the joint's range and rated speed.
  /// Entering kHold latches `q_measured` as the position to hold.
  void set_targets(DriveMode mode, const Eigen::Ref<const Eigen::VectorXd>& position,
                   const Eigen::Ref<const Eigen::VectorXd>& velocity,
                   const Eigen::Ref<const Eigen::VectorXd>& q_measured);
  DriveMode mode() const { return mode_; }

  /// Torques at the joint state (q, qdot), `since_set_point` after the last set_targets()
  /// [s]: the motor's and the total on each joint [N m]; at_limit: torque or speed limited,
  /// or on an end stop.
  void compute(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, double since_set_point,
               Eigen::VectorXd& motor, Eigen::VectorXd& joint,
               Eigen::Array<bool, Eigen::Dynamic, 1>& at_limit) const;

 private:
  struct EndStop {
    double lower = 0.0, upper = 0.0;  // [rad]
    double stiffness = 0.0;           // [N m/rad]
    double damping = 0.0;             // [N m s/rad]
  };

  std::vector<model::JointDrive> drives_;
  std::vector<EndStop> stops_;
  double coulomb_smoothing_velocity_;
  double set_point_period_;
  DriveMode mode_ = DriveMode::kHold;
  Eigen::VectorXd target_position_;
  Eigen::VectorXd target_velocity_;
};

}  // namespace lola::sim
