// TouchdownDetector: a foot going from planned swing to planned stance has touched down; it
// is reported once, at the first stance tick, with the step index of the step that swung,
// and where leg odometry from the stance foot's ground pose and the measured joint angles
// puts it (position in the plane, heading). Uses the real LOLA model.
#include "lola/local_stabilizer_ik/touchdown_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "ik_test_support.hpp"

namespace lola::local_stabilizer_ik {
namespace {

using model::kLeft;
using model::kRight;

double heading(const Eigen::Matrix3d& rotation) {
  return std::atan2(rotation(1, 0), rotation(0, 0));
}

/// Sole poses of posture q standing (model::stance_base_pose: soles level, midpoint at the
/// origin, their mean heading along W x).
struct SolePoses {
  Eigen::Isometry3d left, right;
};
SolePoses stance_soles(const model::Robot& robot, const Eigen::VectorXd& q) {
  model::Data data(robot.model);
  model::stance_base_pose(robot.model, data, q, robot.description.sole_frames[kLeft],
                          robot.description.sole_frames[kRight]);
  return {data.frame_poses[robot.description.sole_frames[kLeft]],
          data.frame_poses[robot.description.sole_frames[kRight]]};
}

/// Sole poses of posture q with the upper body at the identity (no levelling).
SolePoses base_frame_soles(const model::Robot& robot, const Eigen::VectorXd& q) {
  model::Data data(robot.model);
  model::forward_kinematics(robot.model, data, Eigen::Isometry3d::Identity(), q);
  return {data.frame_poses[robot.description.sole_frames[kLeft]],
          data.frame_poses[robot.description.sole_frames[kRight]]};
}

/// A plan with three footsteps (indices 6: right, 7: left, 8: right); only the contact
/// schedule matters to the detector.
pattern::WalkingPattern three_steps() {
  pattern::WalkingPattern plan;
  pattern::Footstep step;
  step.index = 6;
  step.side = pattern::Foot::kRight;
  step.position = Eigen::Vector3d(0.0, -0.09, 0.0);
  step.t_liftoff_s = 0.0;
  step.t_touchdown_s = 0.5;
  plan.footsteps.push_back(step);
  step.index = 7;
  step.side = pattern::Foot::kLeft;
  // Deliberately far from where the odometry will put the foot: the plan is not the answer.
  step.position = Eigen::Vector3d(0.5, 0.4, 0.0);
  step.t_liftoff_s = 0.6;
  step.t_touchdown_s = 1.1;
  plan.footsteps.push_back(step);
  step.index = 8;
  step.side = pattern::Foot::kRight;
  step.position = Eigen::Vector3d(0.9, -0.4, 0.0);
  step.t_liftoff_s = 1.2;
  step.t_touchdown_s = 1.7;
  plan.footsteps.push_back(step);
  return plan;
}

struct Fixture {
  const model::Robot& robot = testing::lola_robot();
  Eigen::VectorXd nominal = robot.description.nominal_posture();
  TaskTargets targets = testing::targets_of(robot, testing::nominal_stance(robot), nominal);
  pattern::WalkingPattern plan = three_steps();
  pattern::PatternSample sample;
  TouchdownDetector detector{robot};
  SensorInput measured;  // the joint angles of each tick; no body orientation unless set
  uint64_t tick = 1000;
  int touchdowns = 0;  // true returns of update()

  /// `count` ticks with the given planned contacts and measured posture; the sample's
  /// footstep is `footstep` (position in plan.footsteps).
  void run(int count, bool left_down, bool right_down, int footstep, const Eigen::VectorXd& q) {
    for (int k = 0; k < count; ++k) {
      targets.contact[kLeft] = left_down;
      targets.contact[kRight] = right_down;
      sample.footstep = footstep;
      measured.joint_position = q;
      if (detector.update(sample, plan, targets, measured, tick)) ++touchdowns;
      ++tick;
    }
  }
  /// One tick; returns update().
  bool once(bool left_down, bool right_down, int footstep, const Eigen::VectorXd& q) {
    targets.contact[kLeft] = left_down;
    targets.contact[kRight] = right_down;
    sample.footstep = footstep;
    measured.joint_position = q;
    const bool touchdown = detector.update(sample, plan, targets, measured, tick);
    if (touchdown) ++touchdowns;
    ++tick;
    return touchdown;
  }
};

TEST(TouchdownDetector, NominalStanceIsSoleBySide) {
  // Precondition of the tests below: the nominal soles are level, parallel, 0.18 m apart.
  const model::Robot& robot = testing::lola_robot();
  const SolePoses soles = stance_soles(robot, robot.description.nominal_posture());
  const Eigen::Vector3d d = soles.left.translation() - soles.right.translation();
  EXPECT_NEAR(d.x(), 0.0, 1e-9);
  EXPECT_NEAR(d.y(), 0.18, 0.01);
  EXPECT_NEAR(d.z(), 0.0, 1e-9);
  EXPECT_LT((soles.left.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LT((soles.right.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  // ... and the upper body upright over them (the base frame is the levelled stance frame).
  const SolePoses base = base_frame_soles(robot, robot.description.nominal_posture());
  EXPECT_LT((base.right.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_LT((base.left.rotation() - Eigen::Matrix3d::Identity()).norm(), 1e-9);
}

TEST(TouchdownDetector, NoTouchdownWhileTheFeetStayDown) {
  Fixture f;
  f.detector.reset(f.targets);
  f.run(2000, true, true, 0, f.nominal);
  EXPECT_EQ(f.touchdowns, 0);
  EXPECT_EQ(f.detector.count(), 0u);
  // A foot lifting off is no touchdown either, nor is staying in the air.
  f.run(300, false, true, 1, f.nominal);
  EXPECT_EQ(f.touchdowns, 0);
  EXPECT_EQ(f.detector.count(), 0u);
}

TEST(TouchdownDetector, OneTouchdownAtTheFirstStanceTickWhereTheLegsPutTheFoot) {
  Fixture f;
  // The executed left foot target lands somewhere else than the odometry: not used in the
  // plane (its height is the reported one).
  f.detector.reset(f.targets);
  const Eigen::Vector3d right_ground = f.targets.feet[kRight].position;
  f.run(100, true, true, 1, f.nominal);    // double support, step 7 next
  f.run(400, false, true, 1, f.nominal);   // the left foot swings (step 7)
  EXPECT_EQ(f.detector.count(), 0u);
  f.targets.feet[kLeft].position = Eigen::Vector3d(0.3, 0.35, 0.004);
  const uint64_t touchdown_tick = f.tick;
  // At the touchdown tick the pattern already points at the next step (8).
  EXPECT_TRUE(f.once(true, true, 2, f.nominal));
  EXPECT_EQ(f.detector.count(), 1u);
  const TouchdownEvent event = f.detector.last();
  EXPECT_EQ(event.side, static_cast<int>(kLeft));
  EXPECT_EQ(event.step_index, 7u);
  EXPECT_EQ(event.tick, touchdown_tick);
  const SolePoses soles = stance_soles(f.robot, f.nominal);
  const Eigen::Vector3d offset = soles.left.translation() - soles.right.translation();
  EXPECT_NEAR(event.position.x(), right_ground.x() + offset.x(), 1e-9);
  EXPECT_NEAR(event.position.y(), right_ground.y() + offset.y(), 1e-9);
  EXPECT_NEAR(event.position.z(), 0.004, 1e-12);  // the executed height
  EXPECT_NEAR(event.yaw, 0.0, 1e-9);
  // With the nominal posture that is where the left foot stood at the start.
  const Eigen::Vector3d left_start = testing::targets_of(f.robot, testing::nominal_stance(f.robot),
                                                         f.nominal)
                                         .feet[kLeft]
                                         .position;
  EXPECT_NEAR(event.position.x(), left_start.x(), 1e-9);
  EXPECT_NEAR(event.position.y(), left_start.y(), 1e-9);

  // Standing on: nothing more, and last() unchanged.
  f.run(1000, true, true, 2, f.nominal);
  EXPECT_EQ(f.detector.count(), 1u);
  EXPECT_EQ(f.touchdowns, 1);
  EXPECT_EQ(f.detector.last().tick, touchdown_tick);
  EXPECT_EQ(f.detector.last().step_index, 7u);
}

// A foot that takes the robot's weight before its planned touchdown, after which the stance
// foot lets go of the ground, is placed where it was when it took the weight: the unloaded
// stance foot may be dragged by its leg (the posture read at the planned touchdown then has
// the drag in it). If the stance foot keeps its load, or without force measurements, the
// posture at the planned touchdown counts.
TEST(TouchdownDetector, AFootThatLandsEarlyIsPlacedWhereItTookTheLoad) {
  enum Variant { kStanceLetsGo, kStanceKeepsItsLoad, kNoForces };
  for (const Variant variant : {kStanceLetsGo, kStanceKeepsItsLoad, kNoForces}) {
    Fixture f;
    f.plan.start_tick = f.tick;  // plan time 0 at the first tick: step 7 swings 0.6 .. 1.1 s
    f.detector.reset(f.targets);
    const Eigen::Vector3d right_ground = f.targets.feet[kRight].position;
    const auto loads = [&](double left_n, double right_n) {
      f.measured.sole_wrench_valid = {variant != kNoForces, variant != kNoForces};
      f.measured.sole_wrench[kLeft].force = Eigen::Vector3d(0.0, 0.0, left_n);
      f.measured.sole_wrench[kRight].force = Eigen::Vector3d(0.0, 0.0, right_n);
    };
    loads(300.0, 300.0);
    f.run(600, true, true, 1, f.nominal);  // double support, step 7 next
    // The left foot lifts off: still loaded in its first ticks, which is no landing.
    loads(400.0, 190.0);
    f.run(100, false, true, 1, f.nominal);
    loads(0.0, 590.0);
    f.run(300, false, true, 1, f.nominal);
    // 0.1 s before its touchdown it takes the weight in the nominal posture ...
    loads(420.0, 170.0);
    f.run(2, false, true, 1, f.nominal);
    // ... and then the legs' posture changes (the right foot dragged 5 cm back if unloaded).
    Eigen::VectorXd dragged = f.nominal;
    const model::JointIndex hip_pitch = f.robot.model.joint_index("r_hip_pitch");
    dragged[hip_pitch] += 0.06;
    loads(590.0, variant == kStanceKeepsItsLoad ? 200.0 : 0.0);
    f.run(98, false, true, 1, dragged);
    ASSERT_TRUE(f.once(true, true, 2, dragged));
    const SolePoses nominal = stance_soles(f.robot, f.nominal);
    const Eigen::Vector3d expected = right_ground + (nominal.left.translation() - nominal.right.translation());
    const double error = (f.detector.last().position.head<2>() - expected.head<2>()).norm();
    if (variant == kStanceLetsGo) {
      EXPECT_LT(error, 1e-9) << "read at the take-over, not at the planned touchdown";
    } else {
      EXPECT_GT(error, 0.02) << "variant " << variant << ": the posture at the planned touchdown counts";
    }
    EXPECT_EQ(f.detector.count(), 1u);
  }
}

TEST(TouchdownDetector, OdometryTurnsWithTheStanceFootHeading) {
  // The robot stands turned by 0.5 rad and shifted: the nominal sole-to-sole offset turns
  // with the stance foot.
  Fixture f;
  const double yaw = 0.5;
  const Eigen::Vector3d shift(1.5, -0.7, 0.0);
  const Eigen::AngleAxisd turn(yaw, Eigen::Vector3d::UnitZ());
  for (model::Side side : model::kSides) {
    f.targets.feet[side].position = turn * f.targets.feet[side].position + shift;
    f.targets.feet[side].orientation = Eigen::Quaterniond(turn) * f.targets.feet[side].orientation;
  }
  f.detector.reset(f.targets);
  f.run(200, false, true, 1, f.nominal);
  ASSERT_TRUE(f.once(true, true, 1, f.nominal));
  const SolePoses soles = stance_soles(f.robot, f.nominal);
  const Eigen::Vector3d expected =
      f.targets.feet[kRight].position + turn * (soles.left.translation() - soles.right.translation());
  EXPECT_NEAR(f.detector.last().position.x(), expected.x(), 1e-9);
  EXPECT_NEAR(f.detector.last().position.y(), expected.y(), 1e-9);
  EXPECT_NEAR(f.detector.last().yaw, yaw, 1e-9);
  EXPECT_EQ(f.detector.count(), 1u);
}

TEST(TouchdownDetector, HipYawTurnsTheLandedFoot) {
  // l_hip_yaw (axis +z of the pelvis) turned by +0.1 rad: the left sole lands turned by
  // +0.1 rad (counter-clockwise seen from above) relative to the stance foot.
  Fixture f;
  const model::JointIndex hip_yaw = f.robot.model.joint_index("l_hip_yaw");
  Eigen::VectorXd turned = f.nominal;
  turned[hip_yaw] += 0.1;
  // The model's convention first: the sole's heading in the base frame.
  const SolePoses base_soles = base_frame_soles(f.robot, turned);
  const SolePoses base_nominal = base_frame_soles(f.robot, f.nominal);
  ASSERT_NEAR(heading(base_soles.left.rotation()) - heading(base_nominal.left.rotation()), 0.1,
              1e-9);

  f.detector.reset(f.targets);
  const Eigen::Vector3d right_ground = f.targets.feet[kRight].position;
  f.run(300, false, true, 1, f.nominal);
  ASSERT_TRUE(f.once(true, true, 2, turned));
  const TouchdownEvent event = f.detector.last();
  EXPECT_NEAR(event.yaw, 0.1, 1e-6);
  // Position: the left sole of the turned posture relative to the (unchanged) right one.
  const Eigen::Vector3d offset = base_soles.left.translation() - base_soles.right.translation();
  EXPECT_NEAR(event.position.x(), right_ground.x() + offset.x(), 1e-6);
  EXPECT_NEAR(event.position.y(), right_ground.y() + offset.y(), 1e-6);
  EXPECT_EQ(event.side, static_cast<int>(kLeft));
  EXPECT_EQ(event.step_index, 7u);
}

TEST(TouchdownDetector, SecondTouchdownChainsFromTheFirst) {
  Fixture f;
  const model::JointIndex hip_yaw = f.robot.model.joint_index("l_hip_yaw");
  Eigen::VectorXd turned = f.nominal;
  turned[hip_yaw] += 0.1;
  const SolePoses base_turned = base_frame_soles(f.robot, turned);
  const SolePoses nominal = stance_soles(f.robot, f.nominal);

  f.detector.reset(f.targets);
  const Eigen::Vector3d right_start = f.targets.feet[kRight].position;
  // Step 7: the left foot lands turned by 0.1 rad.
  f.run(300, false, true, 1, f.nominal);
  ASSERT_TRUE(f.once(true, true, 2, turned));
  const TouchdownEvent first = f.detector.last();
  const Eigen::Vector3d left1 =
      right_start + (base_turned.left.translation() - base_turned.right.translation());
  EXPECT_NEAR(first.position.x(), left1.x(), 1e-6);
  EXPECT_NEAR(first.position.y(), left1.y(), 1e-6);
  EXPECT_NEAR(first.yaw, 0.1, 1e-6);
  f.run(100, true, true, 2, turned);

  // Step 8: the right foot swings and lands with the nominal posture, i.e. parallel to the
  // left foot and beside it: relative to the left foot's landed pose, not to the plan or the
  // reset.
  f.run(300, true, false, 2, f.nominal);
  const uint64_t second_tick = f.tick;
  ASSERT_TRUE(f.once(true, true, -1, f.nominal));
  const TouchdownEvent second = f.detector.last();
  EXPECT_EQ(second.side, static_cast<int>(kRight));
  EXPECT_EQ(second.step_index, 8u);
  EXPECT_EQ(second.tick, second_tick);
  const Eigen::Vector3d right1 =
      first.position +
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) *
          (nominal.right.translation() - nominal.left.translation());
  EXPECT_NEAR(second.position.x(), right1.x(), 1e-6);
  EXPECT_NEAR(second.position.y(), right1.y(), 1e-6);
  EXPECT_NEAR(second.yaw, 0.1, 1e-6);
  // The right foot is now 0.18 m to the right of the turned left foot, not where it started.
  EXPECT_GT((second.position - right_start).head<2>().norm(), 0.005);
  EXPECT_EQ(f.detector.count(), 2u);
  EXPECT_EQ(f.touchdowns, 2);

  // And a third one (the left foot again, nominal) lands where the first one did.
  f.run(300, false, true, 1, f.nominal);
  ASSERT_TRUE(f.once(true, true, 2, f.nominal));
  EXPECT_NEAR(f.detector.last().position.x(), first.position.x(), 1e-6);
  EXPECT_NEAR(f.detector.last().position.y(), first.position.y(), 1e-6);
  EXPECT_NEAR(f.detector.last().yaw, 0.1, 1e-6);
  EXPECT_EQ(f.detector.count(), 3u);
}

TEST(TouchdownDetector, MeasuredBodyHeadingSetsTheStanceFootHeading) {
  // The stance foot was reset at heading 0, but the IMU says the upper body (and with the
  // nominal posture the right sole) is turned by 0.3 rad: the measured heading wins over the
  // chained one, and the new foot lands beside the stance foot along that heading.
  Fixture f;
  f.detector.reset(f.targets);
  const Eigen::Vector3d right_ground = f.targets.feet[kRight].position;
  const Eigen::AngleAxisd turn(0.3, Eigen::Vector3d::UnitZ());
  f.measured.body_orientation = Eigen::Quaterniond(turn);
  f.measured.body_orientation_valid = true;
  f.run(300, false, true, 1, f.nominal);
  ASSERT_TRUE(f.once(true, true, 2, f.nominal));
  const SolePoses soles = stance_soles(f.robot, f.nominal);
  const Eigen::Vector3d expected =
      right_ground + turn * (soles.left.translation() - soles.right.translation());
  EXPECT_NEAR(f.detector.last().yaw, 0.3, 1e-9);
  EXPECT_NEAR(f.detector.last().position.x(), expected.x(), 1e-9);
  EXPECT_NEAR(f.detector.last().position.y(), expected.y(), 1e-9);
  // Not valid: the heading is chained from the reset (0) whatever the orientation says.
  Fixture g;
  g.detector.reset(g.targets);
  g.measured.body_orientation = Eigen::Quaterniond(turn);
  g.measured.body_orientation_valid = false;
  g.run(300, false, true, 1, g.nominal);
  ASSERT_TRUE(g.once(true, true, 2, g.nominal));
  EXPECT_NEAR(g.detector.last().yaw, 0.0, 1e-9);
}

TEST(TouchdownDetector, ResetWithAFootInTheAirReportsItsLanding) {
  Fixture f;
  f.targets.contact[kLeft] = false;
  f.detector.reset(f.targets);
  EXPECT_TRUE(f.once(true, true, 2, f.nominal));
  EXPECT_EQ(f.detector.count(), 1u);
  EXPECT_EQ(f.detector.last().side, static_cast<int>(kLeft));
  // Reset with both down after a swing: the swing is forgotten, no touchdown.
  f.run(10, false, true, 1, f.nominal);
  f.targets.contact = {true, true};
  f.detector.reset(f.targets);
  EXPECT_FALSE(f.once(true, true, 2, f.nominal));
  EXPECT_EQ(f.detector.count(), 1u);  // since construction
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
