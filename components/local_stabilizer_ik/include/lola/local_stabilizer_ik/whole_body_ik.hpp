// Whole-body inverse kinematics of the position-controlled biped, at every 1 kHz tick.
//
// Formulation: all 20 tasks (task_kinematics.hpp) are expressed in the world W of the plan,
// and the floating base (the upper body) is an unknown of the IK alongside the 24 joints:
// 6 + 24 = 30 unknowns, 20 task coordinates, 10 redundant DoF. The base pose X_WB is part
// of the IK's own state: the kinematic model's idea of where the upper body is if the
// joints track q_d and the feet stay where the plan puts them. It is not the measured
// upper-body pose: tilt is the local stabilizer's business (hybrid force/position control
// modifies the foot targets), not the IK's. Why this rather than tasks relative to the
// upper body: the plan is in W, the model's Jacobians are in W (no target transformation
// through an unknown base position), the support-foot constraint is just the stance-foot
// task, and the base's unactuated motion falls out of the solution.
//
// Differential IK (step(), every tick, closed-loop IK with task feedback):
//   v    = J^# (xdot_d + sat(K e)) + (I - J^+ J) z,     v = [v_B; w_B; qdot]
//   e    = x_d(t_{k-1}) - x(q_{k-1})   the tracking error of the last set point (W, rotation
//                                      vectors for orientations); sat() limits the feedback
//                                      velocity of each task block (it only acts on targets
//                                      beyond reach)
//   second-order correction: over the tick the tasks move by x(q + tick v) - x(q), which
//   differs from the linear prediction tick J v by rho = O(tick^2 |v|^2) (the curvature of
//   the kinematics); the chord step dv = -J^# rho / tick (the same decomposition, one more
//   forward kinematics) removes it, so a set point moves the tasks as the differential IK
//   intended: in particular the null-space motion leaves them in place (to ~1e-11 in the
//   tests), not only to first order (an O(tick^2 |z|^2) drift per tick otherwise).
//   qdot_d = qdot + dqdot,   q_d(k) = q_d(k-1) + tick qdot_d,
//   X_WB(k) = (p + tick v_B, exp(tick w_B) R_WB) (with the corrected base rates)
// so q_d and qdot_d are consistent by construction: qdot_d is the differential IK's
// solution and q_d its integral over the tick, not the other way round. J^# is the
// selectively damped inverse (damped_least_squares.hpp), exact far from singularities.
//
// The CoM rows (unless redundant_joints_move_com) are solved with the redundant joints'
// columns removed and their null-space rate's CoM velocity J_com,red z_red moved to the right
// side: the base and legs carry the CoM, the torso keeps its posture (no sideways sway).
//
// Redundancy (Liegeois' automatic supervisory control): z = -grad H(q) on the redundant
// joints (waist, arms, head: in no task chain but the CoM), projected onto the null space
// of the tasks, with
//   H(q) = 1/2 k_posture sum_j (q_j - q_comfort,j)^2
//        + 1/2 k_limit   sum_j [ max(0, d0 - (q_j - lower_j))^2 + max(0, d0 - (upper_j - q_j))^2 ]
// a comfort posture everywhere plus a joint-limit repulsion that acts only within d0 of a
// limit (so it does not bias the comfort posture in the middle of the range, and grows
// towards the limit). H in rad^2/s, k in 1/s: z is a joint velocity [rad/s], capped per
// joint. The legs and toes carry no cost: the foot and toe tasks fix them.
//
// Joint limits are hard: each joint's rate is bounded per tick by its position range minus
// a margin and by a fraction of its speed limit,
//   qdot_j >= max(-v_j, min(0, (lower_j + m - q_j) / tick)),
//   qdot_j <= min(v_j, max(0, (upper_j - m - q_j) / tick)),
// enforced by the clamping loop of BoundedDampedLeastSquares: a joint that would leave its
// box is held at the bound and the others are solved again for the tasks (which are then
// met in the damped least-squares sense). The gradient term keeps the redundant joints off
// their limits; the clamping is what guarantees every joint (legs included) stays inside
// [lower + m, upper - m]. (A joint that starts inside the margin, e.g. a measured posture
// after a resync, may not go further out but is not yanked back at its speed limit.)
//
// Position-level solve (solve(), for initialization): Gauss-Newton with the same damped,
// bounded inverse, dq = J^# (x_d - x(q)), full steps, from the current state to the targets
// (no null-space term: the redundant joints move as little as the tasks need).
//
// No allocation in step(), solve() or fit_base_pose(): everything is sized in the
// constructor.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "lola/config/config.hpp"
#include "lola/local_stabilizer_ik/damped_least_squares.hpp"
#include "lola/local_stabilizer_ik/task_kinematics.hpp"
#include "lola/local_stabilizer_ik/task_targets.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::local_stabilizer_ik {

/// The null-space cost H(q) on the redundant joints (module comment).
struct NullSpaceConfig {
  std::string comfort_posture = "nominal";  // a posture of lola.yaml: q_comfort
  double posture_gain = 2.0;                // k_posture [1/s]
  double limit_avoidance_gain = 10.0;       // k_limit [1/s]
  double limit_avoidance_zone = 0.1;        // d0: repulsion within this of a limit [rad]
  // |z_j| is capped here (per joint, so z stays a descent direction of the separable H): far
  // from the comfort posture the gradient alone would swing an arm at its speed limit.
  double max_rate = 0.5;  // [rad/s]
  template <class V>
  void visit(V& v) {
    v.field("comfort_posture", comfort_posture, "a posture of the robot description");
    v.field("posture_gain", posture_gain, "k_posture [1/s]", config::Range{0.0, 100.0});
    v.field("limit_avoidance_gain", limit_avoidance_gain, "k_limit [1/s]",
            config::Range{0.0, 1000.0});
    v.field("limit_avoidance_zone", limit_avoidance_zone, "d0 [rad]", config::Range{0.0, 1.0});
    v.field("max_rate", max_rate, "cap of |z_j| [rad/s]", config::Range{0.0, 10.0});
  }
};

struct WholeBodyIkConfig {
  // K: the tracking error of the last set point decays by (1 - K tick) per tick; 0 < K tick
  // <= 1 (1: dead-beat).
  double task_feedback_gain = 200.0;  // K [1/s]
  // The feedback velocity K e of each task block is limited to these magnitudes: in normal
  // tracking it is ~1e-4 and they do not act; for a target beyond reach they keep a growing
  // error from demanding ever faster motion of the joints that are not yet at a bound.
  double max_feedback_linear_velocity = 0.1;   // CoM, sole positions [m/s]
  double max_feedback_angular_velocity = 0.5;  // orientations, toe angles [rad/s]
  double joint_limit_margin = 0.02;   // m: set points stay this far inside each range [rad]
  double velocity_limit_scale = 0.9;  // set-point speeds up to this x the URDF limit [-]
  // false: the CoM task is realized by the base and the legs alone; the redundant joints
  // (waist, arms, head) follow their null-space posture and the legs compensate their
  // effect on the CoM. true: they serve the CoM task too, and the torso sways sideways
  // with every weight shift: its angular momentum makes the robot's ZMP differ from the
  // planned (LIPM) one by centimetres (measured with tools/closed_loop).
  bool redundant_joints_move_com = false;
  DampingConfig damping;
  NullSpaceConfig null_space;
  template <class V>
  void visit(V& v) {
    v.field("task_feedback_gain", task_feedback_gain, "K [1/s], K * tick <= 1",
            config::Range{0.0, 1.0e4});
    v.field("max_feedback_linear_velocity", max_feedback_linear_velocity, "|K e| [m/s]",
            config::Range{0.0, 10.0});
    v.field("max_feedback_angular_velocity", max_feedback_angular_velocity, "|K e| [rad/s]",
            config::Range{0.0, 10.0});
    v.field("joint_limit_margin", joint_limit_margin, "[rad]", config::Range{0.0, 0.2});
    v.field("velocity_limit_scale", velocity_limit_scale, "x URDF speed limit",
            config::Range{0.05, 1.0});
    v.field("redundant_joints_move_com", redundant_joints_move_com,
            "waist, arms and head serve the CoM task");
    v.section("damping", damping, "damped least squares near singularities");
    v.section("null_space", null_space, "redundancy resolution (Liegeois)");
  }
};

/// What the last step() did.
struct IkTickReport {
  // max_i |e_i| of the last set point against its target, e as in the module comment
  // ([m] for positions, [rad] for orientations and toes).
  double tracking_error = 0.0;
  DampedLeastSquaresReport solver;
};

/// What solve() did.
struct IkSolveReport {
  int iterations = 0;      // Gauss-Newton steps taken
  double residual = 0.0;   // max_i |x_d - x(q)|_i at the end [m or rad]
  bool converged = false;  // residual <= tolerance
};

class WholeBodyIk {
 public:
  /// `tick_s`: the period of step() [s]. Starts in the comfort posture standing (soles on
  /// z = 0, model::stance_base_pose). Throws std::invalid_argument for a config out of range
  /// (K * tick > 1) and std::out_of_range for an unknown comfort posture. Keeps a reference
  /// to `robot`, which must outlive it.
  WholeBodyIk(const model::Robot& robot, const WholeBodyIkConfig& config, double tick_s);

  /// Sets the state to (X_WB, q) at rest: the next step() starts from there, and its
  /// tracking error is measured against the task values of this configuration.
  void reset(const Eigen::Isometry3d& base_pose, const Eigen::Ref<const Eigen::VectorXd>& q);

  /// The base pose that puts the feet of posture q (joints held) best onto the targets of the
  /// feet in planned contact (both feet if neither is): Gauss-Newton on the 6 base
  /// coordinates, from the base orientation of the targets. For resynchronizing to a
  /// measured posture. Does not change the state.
  Eigen::Isometry3d fit_base_pose(const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const TaskTargets& targets);

  /// Position-level solve from the current state to `targets` (velocities ignored): at most
  /// `max_iterations` Gauss-Newton steps, until max |x_d - x(q)| <= tolerance. Leaves the
  /// state there at rest (setpoint velocity zero). Throws std::invalid_argument for a
  /// non-finite target.
  IkSolveReport solve(const TaskTargets& targets, int max_iterations = 10, double tolerance = 1e-6);

  /// One tick of the differential IK towards `targets` (positions and velocities at the
  /// time of the set point): returns q_d, qdot_d. `null_space_weight` in [0, 1] scales the
  /// null-space motion z: ramped in after a reset, the redundant joints start from rest
  /// instead of at the rate the cost's gradient has there. Throws std::invalid_argument,
  /// the state unchanged, for a non-finite target. No allocation.
  const JointSetpoint& step(const TaskTargets& targets, double null_space_weight = 1.0);

  const JointSetpoint& setpoint() const { return setpoint_; }  // of the last step()/reset()
  const Eigen::VectorXd& q() const { return setpoint_.position; }
  Eigen::Isometry3d base_pose() const;
  /// [v_B; w_B] of the last step(), W axes [m/s, rad/s].
  const Eigen::Matrix<double, 6, 1>& base_velocity() const { return base_velocity_; }
  const IkTickReport& tick_report() const { return tick_report_; }
  /// The task kinematics; after step() they hold the configuration before the second-order
  /// correction (q_d(k-1) + tick qdot), after solve() the final one.
  const TaskKinematics& kinematics() const { return kinematics_; }
  const WholeBodyIkConfig& config() const { return config_; }
  double tick_s() const { return tick_s_; }

 private:
  // The parts of step(), in order.
  void task_space_velocity(const TaskTargets& targets);  // rhs = xdot_d + sat(K e)
  void null_space_motion(double weight);                 // z = -grad H, capped, weighted
  void rate_bounds();                                    // joint rate box of this tick
  void integrate_with_second_order_correction();         // q_d, X_WB and the final rates
  /// State += scale * step (base rotation by exp(scale w_B) from the left).
  void apply_step(const Eigen::VectorXd& step, double scale);

  const model::Robot& robot_;
  WholeBodyIkConfig config_;
  double tick_s_;
  TaskKinematics kinematics_;
  BoundedDampedLeastSquares solver_;
  Eigen::VectorXd comfort_posture_;  // q_comfort [rad]

  // State: the base pose of the IK's model and the last set point.
  Eigen::Vector3d base_position_ = Eigen::Vector3d::Zero();               // p_WB [m]
  Eigen::Quaterniond base_orientation_ = Eigen::Quaterniond::Identity();  // R_WB
  Eigen::Matrix<double, 6, 1> base_velocity_ = Eigen::Matrix<double, 6, 1>::Zero();
  JointSetpoint setpoint_;
  TaskTargets last_targets_;  // the targets of the last set point

  // Per-step work arrays (sized once).
  TaskVector error_;
  TaskVector rhs_;
  Eigen::VectorXd null_motion_;  // z (6 + n)
  Eigen::VectorXd lower_;        // step bounds (6 + n)
  Eigen::VectorXd upper_;
  Eigen::VectorXd step_;         // v, or dq in solve()
  Eigen::VectorXd correction_;   // second-order correction of the set point (6 + n)
  TaskVector predicted_motion_;  // tick J v
  TaskJacobian solve_jacobian_;  // J with the redundant joints' CoM columns removed (config)
  TaskTargets start_values_;     // x(q) at the start of the step
  IkTickReport tick_report_;
};

}  // namespace lola::local_stabilizer_ik
