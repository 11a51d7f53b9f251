// WholeBodyIk on the LOLA model: position-level convergence to random reachable targets,
// differential tracking with consistent q_d / qdot_d, hard joint limits, redundancy
// resolution in the null space, damping near the stretched-knee singularity.
#include "lola/local_stabilizer_ik/whole_body_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ik_test_support.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using testing::lola_robot;
using testing::nominal_stance;
using testing::targets_of;

constexpr double kTick = 0.001;  // [s]

TEST(WholeBodyIk, StartsInTheComfortPostureStanding) {
  const model::Robot& robot = lola_robot();
  WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);
  EXPECT_TRUE(ik.q().isApprox(robot.description.nominal_posture(), 0.0));
  EXPECT_TRUE(ik.base_pose().isApprox(nominal_stance(robot), 1e-12));
  EXPECT_TRUE(ik.setpoint().velocity.isZero(0.0));
}

TEST(WholeBodyIk, RedundantJointsAreWaistArmsAndHead) {
  const model::Robot& robot = lola_robot();
  TaskKinematics kinematics(robot);
  std::vector<std::string> names;
  for (model::JointIndex j : kinematics.redundant_joints())
    names.push_back(robot.model.joints()[j].name);
  const std::vector<std::string> expected = {
      "waist_yaw",        "waist_roll",      "l_shoulder_pitch", "l_shoulder_roll", "l_elbow",
      "r_shoulder_pitch", "r_shoulder_roll", "r_elbow",          "head_pan",        "head_tilt"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(robot.model.joints()[kinematics.toe_joint(model::kLeft)].name, "l_toe");
  EXPECT_EQ(robot.model.joints()[kinematics.toe_joint(model::kRight)].name, "r_toe");
}

TEST(WholeBodyIk, TaskJacobianMatchesFiniteDifferences) {
  const model::Robot& robot = lola_robot();
  std::mt19937_64 random(7);
  const Eigen::VectorXd q = testing::random_posture(robot, random, 0.3, 0.05);
  const Eigen::Isometry3d base = nominal_stance(robot);
  TaskKinematics kinematics(robot);
  kinematics.evaluate(base, q);
  const TaskJacobian J = kinematics.jacobian();
  TaskTargets at_q;
  kinematics.task_values(at_q);
  constexpr double h = 1e-6;
  const int nv = robot.model.velocity_count();
  for (int c = 0; c < nv; ++c) {
    // Perturb one generalized coordinate by h (base rotation in W axes, from the left).
    Eigen::Isometry3d b = base;
    Eigen::VectorXd qp = q;
    if (c < 3) {
      b.translation()[c] += h;
    } else if (c < 6) {
      b.linear() =
          (rotation_exp(h * Eigen::Vector3d::Unit(c - 3)) * Eigen::Quaterniond(base.linear()))
              .toRotationMatrix();
    } else {
      qp[c - 6] += h;
    }
    kinematics.evaluate(b, qp);
    TaskVector difference;
    kinematics.task_error(at_q, difference);  // at_q - x(perturbed) = -J e_c h
    const TaskVector derivative = -difference / h;
    EXPECT_LT((derivative - J.col(c)).cwiseAbs().maxCoeff(), 1e-5) << "column " << c;
  }
}

TEST(WholeBodyIk, RandomReachableTargetsAreReachedWithinTenIterations) {
  const model::Robot& robot = lola_robot();
  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> shift(-0.05, 0.05);
  std::uniform_real_distribution<double> tilt(-0.1, 0.1);
  int worst_iterations = 0;
  double worst_residual = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd q = testing::random_posture(robot, random, 0.25, 0.05);
    Eigen::Isometry3d base = nominal_stance(robot);
    base.translation() += Eigen::Vector3d(shift(random), shift(random), shift(random));
    base.linear() = (rotation_exp(Eigen::Vector3d(tilt(random), tilt(random), tilt(random))) *
                     Eigen::Quaterniond(base.linear()))
                        .toRotationMatrix();
    const TaskTargets targets = targets_of(robot, base, q);

    WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);  // from the nominal posture
    const IkSolveReport report = ik.solve(targets, 10, 1e-6);
    EXPECT_TRUE(report.converged) << "trial " << trial << ": residual " << report.residual;
    EXPECT_LE(report.iterations, 10);
    EXPECT_TRUE(testing::within_limits(robot, ik.q(), 0.02 - 1e-12));
    TaskKinematics check(robot);
    EXPECT_LE(testing::task_error_norm(check, ik.base_pose(), ik.q(), targets), 1e-6);
    worst_iterations = std::max(worst_iterations, report.iterations);
    worst_residual = std::max(worst_residual, report.residual);
  }
  std::printf(
      "[ figures  ] position solve, 100 random targets: at most %d iterations, "
      "residual <= %.2e\n",
      worst_iterations, worst_residual);
}

/// Standing on the nominal posture; the CoM moves `shift` [m] sideways over `duration` with
/// a rest-to-rest quintic, feet and upper body fixed.
struct ComShiftRun {
  double max_tracking_error = 0.0;     // max over ticks of max |x_d(t_k) - x(q_d(k))| [m or rad]
  double max_consistency_error = 0.0;  // max |q_d(k) - q_d(k-1) - tick qdot_d(k)| [rad]
  double max_final_error = 0.0;
};

ComShiftRun run_com_shift(const model::Robot& robot, double shift, double duration) {
  WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);
  const TaskTargets start = targets_of(robot, ik.base_pose(), ik.q());
  TaskKinematics check(robot);
  ComShiftRun run;
  const int ticks = static_cast<int>(std::lround(duration / kTick)) + 200;
  for (int k = 1; k <= ticks; ++k) {
    const testing::Quintic s = testing::quintic(k * kTick, duration);
    TaskTargets targets = start;
    targets.com_position.y() += shift * s.value;
    targets.com_velocity.y() = shift * s.rate;
    targets.com_acceleration.y() = shift * s.acceleration;
    const Eigen::VectorXd previous = ik.q();
    const JointSetpoint& setpoint = ik.step(targets);
    run.max_consistency_error =
        std::max(run.max_consistency_error,
                 (setpoint.position - previous - kTick * setpoint.velocity).cwiseAbs().maxCoeff());
    const double error = testing::task_error_norm(check, ik.base_pose(), ik.q(), targets);
    run.max_tracking_error = std::max(run.max_tracking_error, error);
    if (k == ticks) run.max_final_error = error;
  }
  return run;
}

TEST(WholeBodyIk, DifferentialIkTracksACoMShiftWithConsistentVelocities) {
  const model::Robot& robot = lola_robot();
  const ComShiftRun run = run_com_shift(robot, 0.05, 0.4);
  std::printf(
      "[ figures  ] CoM 5 cm sideways in 0.4 s: max tracking error %.2e, final %.2e, "
      "q_d/qdot_d consistency %.2e\n",
      run.max_tracking_error, run.max_final_error, run.max_consistency_error);
  EXPECT_LT(run.max_tracking_error, 1e-5);
  EXPECT_LT(run.max_final_error, 1e-8);
  EXPECT_LT(run.max_consistency_error, 1e-14);
}

/// Runs `ticks` differential steps towards `targets` and checks on every tick that q_d stays
/// within the limits less the margin, that q_d and qdot_d are finite and that |qdot_d| stays
/// within the scaled speed limits.
void expect_limits_hold(const model::Robot& robot, WholeBodyIk& ik, const TaskTargets& targets,
                        int ticks) {
  const WholeBodyIkConfig& config = ik.config();
  for (int k = 0; k < ticks; ++k) {
    const JointSetpoint& setpoint = ik.step(targets);
    ASSERT_TRUE(setpoint.position.allFinite() && setpoint.velocity.allFinite()) << "tick " << k;
    ASSERT_TRUE(testing::within_limits(robot, setpoint.position, config.joint_limit_margin - 1e-12))
        << "tick " << k;
    for (int j = 0; j < robot.model.joint_count(); ++j) {
      ASSERT_LE(std::abs(setpoint.velocity[j]),
                config.velocity_limit_scale * robot.model.joints()[j].limits.velocity + 1e-9)
          << robot.model.joints()[j].name << " at tick " << k;
    }
  }
}

TEST(WholeBodyIk, JointLimitsHoldForTargetsBeyondReach) {
  const model::Robot& robot = lola_robot();
  WholeBodyIk reference(robot, WholeBodyIkConfig{}, kTick);
  const TaskTargets standing = targets_of(robot, reference.base_pose(), reference.q());

  std::vector<TaskTargets> unreachable;
  TaskTargets far_com = standing;  // CoM 0.6 m to the side, feet where they are
  far_com.com_position.y() += 0.6;
  unreachable.push_back(far_com);
  TaskTargets high_com = standing;  // CoM 0.3 m above a stretched stance
  high_com.com_position.z() += 0.3;
  unreachable.push_back(high_com);
  TaskTargets split = standing;  // feet 1.5 m apart, one twisted by 1.5 rad
  split.feet[model::kLeft].position.y() += 0.7;
  split.feet[model::kRight].position.y() -= 0.7;
  split.feet[model::kLeft].orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitZ()));
  unreachable.push_back(split);
  TaskTargets toes = standing;  // toes and upper body beyond their ranges
  toes.toe_angle = {-2.0, 1.0};
  toes.upper_body_orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitY()));
  unreachable.push_back(toes);

  for (std::size_t i = 0; i < unreachable.size(); ++i) {
    SCOPED_TRACE("unreachable target " + std::to_string(i));
    WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);
    expect_limits_hold(robot, ik, unreachable[i], 3000);
    EXPECT_GT(ik.tick_report().solver.held_columns, 0);  // it got there by clamping
    // The position-level solve respects them too, and reports no convergence.
    WholeBodyIk solver(robot, WholeBodyIkConfig{}, kTick);
    const IkSolveReport report = solver.solve(unreachable[i], 50, 1e-6);
    EXPECT_FALSE(report.converged);
    EXPECT_TRUE(std::isfinite(report.residual));
    EXPECT_TRUE(
        testing::within_limits(robot, solver.q(), solver.config().joint_limit_margin - 1e-12));
  }
}

TEST(WholeBodyIk, AJointInsideTheMarginIsNotYankedBack) {
  // A measured posture after a resync may have a joint closer to its limit than the margin:
  // it is kept from going further, and leaves smoothly, not at its speed limit.
  const model::Robot& robot = lola_robot();
  const model::Model& m = robot.model;
  const model::JointIndex elbow = m.joint_index("l_elbow");  // upper limit 0
  Eigen::VectorXd q = robot.description.nominal_posture();
  q[elbow] = -0.005;
  const Eigen::Isometry3d base = nominal_stance(robot);
  TaskTargets targets = targets_of(robot, base, robot.description.nominal_posture());
  WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);
  ik.reset(base, q);
  double max_rate = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const JointSetpoint& setpoint = ik.step(targets);
    ASSERT_LE(setpoint.position[elbow], -0.005 + 1e-12);
    max_rate = std::max(max_rate, std::abs(setpoint.velocity[elbow]));
  }
  EXPECT_LT(max_rate, 1.0);  // the null-space rate (0.5), not the bound 0.9 x 7 rad/s
  EXPECT_LT(ik.q()[elbow], -ik.config().joint_limit_margin);  // and it got out
}

/// Distance of joint j to its nearer limit [rad].
double limit_distance(const model::Robot& robot, const Eigen::VectorXd& q, model::JointIndex j) {
  const model::JointLimits& limits = robot.model.joints()[j].limits;
  return std::min(q[j] - limits.lower, limits.upper - q[j]);
}

TEST(WholeBodyIk, RedundancyResolutionMovesAwayFromLimitsWithoutDisturbingTheTasks) {
  const model::Robot& robot = lola_robot();
  const model::Model& m = robot.model;
  // The nominal posture with the waist and arms close to their limits.
  Eigen::VectorXd q = robot.description.nominal_posture();
  const std::vector<std::pair<std::string, double>> near_limits = {
      {"waist_roll", 0.33},      {"waist_yaw", -0.77}, {"l_shoulder_pitch", -2.45},
      {"l_shoulder_roll", 1.47}, {"l_elbow", -0.03},   {"r_shoulder_roll", -1.46},
      {"r_elbow", -2.17},        {"head_tilt", 0.78}};
  for (const auto& [name, angle] : near_limits)
    q[m.joint_index(name)] = angle;
  const Eigen::Isometry3d base = nominal_stance(robot);
  const TaskTargets targets = targets_of(robot, base, q);

  WholeBodyIk ik(robot, WholeBodyIkConfig{}, kTick);
  ik.reset(base, q);
  TaskKinematics check(robot);
  double max_task_error = 0.0;
  double max_null_space_rate = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const JointSetpoint& setpoint = ik.step(targets);
    max_null_space_rate = std::max(max_null_space_rate, setpoint.velocity.cwiseAbs().maxCoeff());
    max_task_error =
        std::max(max_task_error, testing::task_error_norm(check, ik.base_pose(), ik.q(), targets));
  }
  std::printf(
      "[ figures  ] null-space motion off the limits for 2 s (up to %.2f rad/s): max task "
      "error %.2e\n",
      max_null_space_rate, max_task_error);
  EXPECT_GT(max_null_space_rate, 0.3);  // the null-space term did act
  EXPECT_LT(max_task_error, 1e-9);
  const double zone = ik.config().null_space.limit_avoidance_zone;
  for (const auto& [name, angle] : near_limits) {
    const model::JointIndex j = m.joint_index(name);
    EXPECT_GT(limit_distance(robot, ik.q(), j), limit_distance(robot, q, j) + 0.02) << name;
    EXPECT_GE(limit_distance(robot, ik.q(), j), zone - 1e-3) << name;  // out of the repulsion zone
  }
}

TEST(WholeBodyIk, DampingKeepsTheStretchedKneeBounded) {
  const model::Robot& robot = lola_robot();
  const model::Model& m = robot.model;
  // The target needs 1 cm more than a straight leg (below): only with the arms helping the
  // CoM task is it reachable at all.
  WholeBodyIkConfig config;
  config.redundant_joints_move_com = true;
  WholeBodyIk ik(robot, config, kTick);
  const TaskTargets standing = targets_of(robot, ik.base_pose(), ik.q());
  const model::JointIndex knee = m.joint_index("r_knee");
  // Stepping down into a hole: the right foot goes 0.12 m down over 2 s and the CoM half as
  // much; the right leg stretches through the singularity of the straight knee (and would
  // need 1 cm more than a straight leg: the arms swing up to keep the CoM height).
  constexpr double kDepth = 0.12;
  double min_sigma = 1e9, max_damping = 0.0, max_rate = 0.0, max_rate_change = 0.0;
  double max_speed_fraction = 0.0;
  Eigen::VectorXd previous_rate = Eigen::VectorXd::Zero(m.joint_count());
  TaskTargets targets = standing;
  for (int k = 1; k <= 5000; ++k) {
    const testing::Quintic s = testing::quintic(k * kTick, 2.0);
    targets = standing;
    targets.feet[model::kRight].position.z() -= kDepth * s.value;
    targets.feet[model::kRight].linear_velocity.z() = -kDepth * s.rate;
    targets.com_position.z() -= 0.5 * kDepth * s.value;
    targets.com_velocity.z() = -0.5 * kDepth * s.rate;
    const JointSetpoint& setpoint = ik.step(targets);
    ASSERT_TRUE(setpoint.velocity.allFinite());
    min_sigma = std::min(min_sigma, ik.tick_report().solver.min_singular_value);
    max_damping = std::max(max_damping, ik.tick_report().solver.max_damping);
    max_rate = std::max(max_rate, setpoint.velocity.cwiseAbs().maxCoeff());
    for (int j = 0; j < m.joint_count(); ++j)
      max_speed_fraction = std::max(max_speed_fraction,
                                    std::abs(setpoint.velocity[j]) / m.joints()[j].limits.velocity);
    max_rate_change =
        std::max(max_rate_change, (setpoint.velocity - previous_rate).cwiseAbs().maxCoeff());
    previous_rate = setpoint.velocity;
  }
  TaskKinematics check(robot);
  const double final_error = testing::task_error_norm(check, ik.base_pose(), ik.q(), targets);
  std::printf(
      "[ figures  ] stretched knee: min sigma %.2e, max damping %.3f, knee %.4f rad, "
      "max |qdot| %.2f rad/s (%.0f%% of a speed limit), max change %.2f rad/s per "
      "tick, final task error %.1e\n",
      min_sigma, max_damping, ik.q()[knee], max_rate, 100.0 * max_speed_fraction, max_rate_change,
      final_error);
  EXPECT_LT(min_sigma, ik.config().damping.singular_value_threshold);  // it went through
  EXPECT_GT(max_damping, 0.0);
  EXPECT_GE(ik.q()[knee], m.joints()[knee].limits.lower + ik.config().joint_limit_margin - 1e-12);
  // Damping, not the speed limits, bounds the rates: no joint reaches its limit...
  EXPECT_LT(max_speed_fraction, ik.config().velocity_limit_scale);
  // ... nothing jumps (the largest change is the knee stopping at its range margin) ...
  EXPECT_LT(max_rate_change, 1.0);
  EXPECT_LT(previous_rate.cwiseAbs().maxCoeff(), 0.01);  // ... and it settles on the target.
  EXPECT_LT(final_error, 1e-6);
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
