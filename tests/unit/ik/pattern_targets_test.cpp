// pattern_targets: roll-pitch-yaw -> quaternion (R = Rz(yaw) Ry(pitch) Rx(roll)), Euler rates
// -> angular velocity (against a finite difference of the rotation), and the PatternSample ->
// TaskTargets translation member by member.
#include "lola/local_stabilizer_ik/pattern_targets.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "lola/local_stabilizer_ik/task_kinematics.hpp"

namespace lola::local_stabilizer_ik {
namespace {

/// Rz(yaw) Ry(pitch) Rx(roll), written out element by element (not via AngleAxis).
Eigen::Matrix3d rpy_matrix(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d rx, ry, rz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  return rz * ry * rx;
}

TEST(PatternTargets, QuaternionIsYawPitchRollAboutFixedAxes) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> pitch(-1.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d rpy(angle(random), pitch(random), angle(random));
    const Eigen::Quaterniond q = rpy_to_quaternion(rpy);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    const Eigen::Matrix3d expected = rpy_matrix(rpy.x(), rpy.y(), rpy.z());
    EXPECT_LT((q.toRotationMatrix() - expected).cwiseAbs().maxCoeff(), 1e-12)
        << "rpy = " << rpy.transpose();
  }
}

TEST(PatternTargets, QuaternionOfSingleAxes) {
  // Pure yaw turns x towards y; pure pitch turns x down (towards -z); pure roll turns y up.
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY();
  EXPECT_LT((rpy_to_quaternion({0, 0, M_PI / 2}) * x - y).norm(), 1e-12);
  EXPECT_LT((rpy_to_quaternion({0, M_PI / 2, 0}) * x + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((rpy_to_quaternion({M_PI / 2, 0, 0}) * y - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((rpy_to_quaternion(Eigen::Vector3d::Zero()).toRotationMatrix() -
             Eigen::Matrix3d::Identity())
                .norm(),
            1e-15);
}

TEST(PatternTargets, AngularVelocityMatchesFiniteDifferenceOfTheRotation) {
  std::mt19937_64 random(12);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> pitch(-1.4, 1.4);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d rpy(angle(random), pitch(random), angle(random));
    const Eigen::Vector3d rpy_rate(rate(random), rate(random), rate(random));
    const Eigen::Vector3d omega = rpy_rates_to_angular_velocity(rpy, rpy_rate);
    // Central difference: w ~ log(R(t + h) R(t - h)^T) / (2 h), W axes (left-multiplied).
    const Eigen::Matrix3d plus = rpy_matrix(rpy.x() + h * rpy_rate.x(), rpy.y() + h * rpy_rate.y(),
                                            rpy.z() + h * rpy_rate.z());
    const Eigen::Matrix3d minus = rpy_matrix(rpy.x() - h * rpy_rate.x(),
                                             rpy.y() - h * rpy_rate.y(), rpy.z() - h * rpy_rate.z());
    const Eigen::Vector3d central = rotation_log(plus * minus.transpose()) / (2.0 * h);
    EXPECT_LT((omega - central).norm(), 1e-6)
        << "rpy = " << rpy.transpose() << " rate = " << rpy_rate.transpose()
        << " omega = " << omega.transpose() << " fd = " << central.transpose();
    // Forward difference as in the definition omega = log(R(t+h) R(t)^T) / h.
    const Eigen::Matrix3d now = rpy_matrix(rpy.x(), rpy.y(), rpy.z());
    const Eigen::Vector3d forward = rotation_log(plus * now.transpose()) / h;
    EXPECT_LT((omega - forward).norm(), 1e-5);
  }
}

TEST(PatternTargets, AngularVelocityOfSingleRates) {
  // A yaw rate alone is about W z whatever the roll and pitch; a roll rate at zero pitch and
  // yaw is about W x; a pitch rate at yaw 90 deg is about W -x.
  const Eigen::Vector3d tilted(0.3, -0.4, 1.0);
  EXPECT_LT((rpy_rates_to_angular_velocity(tilted, {0, 0, 2.0}) - Eigen::Vector3d(0, 0, 2.0))
                .norm(),
            1e-15);
  EXPECT_LT((rpy_rates_to_angular_velocity({0.5, 0, 0}, {1.5, 0, 0}) -
             Eigen::Vector3d(1.5, 0, 0))
                .norm(),
            1e-15);
  EXPECT_LT((rpy_rates_to_angular_velocity({0, 0, M_PI / 2}, {0, 1.0, 0}) -
             Eigen::Vector3d(-1.0, 0, 0))
                .norm(),
            1e-12);
  EXPECT_EQ(rpy_rates_to_angular_velocity(tilted, Eigen::Vector3d::Zero()),
            Eigen::Vector3d::Zero());
}

TEST(PatternTargets, ToTaskTargetsCopiesEveryMember) {
  pattern::PatternSample sample;
  sample.com_position = Eigen::Vector3d(0.1, -0.02, 0.93);
  sample.com_velocity = Eigen::Vector3d(0.3, 0.05, -0.01);
  sample.com_acceleration = Eigen::Vector3d(-0.5, 1.2, 0.2);
  sample.body_rpy = Eigen::Vector3d(0.05, -0.1, 0.7);
  sample.body_rpy_rate = Eigen::Vector3d(0.2, 0.3, -0.4);
  const double yaws[2] = {0.4, -2.5};
  for (int side = 0; side < 2; ++side) {
    pattern::FootSample& foot = sample.feet[side];
    foot.position = Eigen::Vector3d(0.2 + side, 0.09 - 0.18 * side, 0.03 * side);
    foot.velocity = Eigen::Vector3d(0.5, -0.1 * (side + 1), 0.2);
    foot.acceleration = Eigen::Vector3d(9, 9, 9);
    foot.yaw = yaws[side];
    foot.yaw_rate = 0.6 - 1.1 * side;
    foot.toe_angle = -0.1 - 0.05 * side;
    foot.toe_rate = 0.3 + side;
  }
  sample.feet[0].contact = pattern::Contact::kSwing;
  sample.feet[1].contact = pattern::Contact::kStance;

  // Prefill with garbage: every member must be overwritten.
  TaskTargets targets;
  targets.com_position.setConstant(42);
  targets.com_velocity.setConstant(42);
  targets.com_acceleration.setConstant(42);
  targets.upper_body_orientation = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
  targets.upper_body_angular_velocity.setConstant(42);
  for (int side = 0; side < 2; ++side) {
    targets.feet[side].position.setConstant(42);
    targets.feet[side].orientation = Eigen::Quaterniond(0.5, -0.5, 0.5, 0.5);
    targets.feet[side].linear_velocity.setConstant(42);
    targets.feet[side].angular_velocity.setConstant(42);
    targets.toe_angle[side] = 42;
    targets.toe_rate[side] = 42;
  }
  targets.contact = {true, false};

  to_task_targets(sample, targets);

  EXPECT_EQ(targets.com_position, sample.com_position);
  EXPECT_EQ(targets.com_velocity, sample.com_velocity);
  EXPECT_EQ(targets.com_acceleration, sample.com_acceleration);
  EXPECT_LT((targets.upper_body_orientation.toRotationMatrix() -
             rpy_matrix(sample.body_rpy.x(), sample.body_rpy.y(), sample.body_rpy.z()))
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  EXPECT_LT((targets.upper_body_angular_velocity -
             rpy_rates_to_angular_velocity(sample.body_rpy, sample.body_rpy_rate))
                .norm(),
            1e-15);
  for (int side = 0; side < 2; ++side) {
    const pattern::FootSample& in = sample.feet[side];
    const FootTarget& out = targets.feet[side];
    EXPECT_EQ(out.position, in.position) << side;
    EXPECT_EQ(out.linear_velocity, in.velocity) << side;
    EXPECT_LT((out.orientation.toRotationMatrix() - rpy_matrix(0.0, 0.0, in.yaw))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-12)
        << side;
    EXPECT_NEAR(out.orientation.norm(), 1.0, 1e-12);
    EXPECT_EQ(out.angular_velocity, Eigen::Vector3d(0.0, 0.0, in.yaw_rate)) << side;
    EXPECT_EQ(targets.toe_angle[side], in.toe_angle) << side;
    EXPECT_EQ(targets.toe_rate[side], in.toe_rate) << side;
  }
  EXPECT_FALSE(targets.contact[0]);
  EXPECT_TRUE(targets.contact[1]);
  EXPECT_TRUE(all_finite(targets));

  // And the other way round: the contact flags follow the sample, not what was there.
  sample.feet[0].contact = pattern::Contact::kStance;
  sample.feet[1].contact = pattern::Contact::kSwing;
  to_task_targets(sample, targets);
  EXPECT_TRUE(targets.contact[0]);
  EXPECT_FALSE(targets.contact[1]);
}

TEST(PatternTargets, FootYawRateIsTheFootAngularVelocity) {
  // The foot orientation of to_task_targets differentiates to its angular velocity.
  pattern::PatternSample sample;
  sample.feet[0].yaw = 1.2;
  sample.feet[0].yaw_rate = -0.8;
  const double h = 1e-6;
  TaskTargets now, later;
  to_task_targets(sample, now);
  sample.feet[0].yaw += h * sample.feet[0].yaw_rate;
  to_task_targets(sample, later);
  const Eigen::Vector3d fd = rotation_log((later.feet[0].orientation *
                                           now.feet[0].orientation.conjugate())
                                              .toRotationMatrix()) /
                             h;
  EXPECT_LT((fd - now.feet[0].angular_velocity).norm(), 1e-6);
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
