// The LOLA robot files (config/robot): the figures the issue asks for (60 kg, 1.8 m, CoM
// height, sole size), physical inertias, the joint order of the bus, sensor frames and drives.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <set>

#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"
#include "model_test_util.hpp"

namespace lola::model {
namespace {

class LolaRobot : public ::testing::Test {
 protected:
  LolaRobot() : robot_(load_robot(test::kLolaUrdf, test::kLolaYaml)), data_(robot_.model) {}

  const Model& model() const { return robot_.model; }
  const RobotDescription& description() const { return robot_.description; }
  Eigen::Isometry3d stand(const Eigen::VectorXd& q) {
    return stance_base_pose(model(), data_, q, description().sole_frames[kLeft],
                            description().sole_frames[kRight]);
  }
  BodyIndex body(const std::string& name) const {
    return model().frames()[model().frame_index(name)].body;
  }

  Robot robot_;
  Data data_;
};

TEST_F(LolaRobot, WeighsSixtyKilograms) {
  EXPECT_NEAR(model().total_mass(), 60.0, 1e-9);
}

TEST_F(LolaRobot, JointOrderIsTheTwentyFourActuatedJointsOfTheUrdf) {
  const Model in_document_order = Model::from_urdf_file(test::kLolaUrdf);
  ASSERT_EQ(model().joint_count(), 24);  // lola_msgs RobotConstants JOINT_COUNT
  std::set<std::string> ordered, in_urdf;
  for (const Joint& j : model().joints())
    ordered.insert(j.name);
  for (const Joint& j : in_document_order.joints())
    in_urdf.insert(j.name);
  EXPECT_EQ(ordered.size(), 24u);
  EXPECT_EQ(ordered, in_urdf);
  // The bus order: left leg, right leg, waist, left arm, right arm, head.
  EXPECT_EQ(model().joints()[0].name, "l_hip_yaw");
  EXPECT_EQ(model().joints()[6].name, "l_toe");
  EXPECT_EQ(model().joints()[13].name, "r_toe");
  EXPECT_EQ(model().joints()[23].name, "head_tilt");
}

TEST_F(LolaRobot, EveryBodyInertiaIsPhysical) {
  for (const Body& body : model().bodies()) {
    const BodyInertia& inertia = body.inertia;
    EXPECT_GT(inertia.mass, 0.0) << body.name;
    EXPECT_TRUE(inertia.rotational.isApprox(inertia.rotational.transpose())) << body.name;
    const Eigen::Vector3d moments =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia.rotational).eigenvalues();
    EXPECT_GT(moments[0], 0.0) << body.name;
    EXPECT_GE(moments[0] + moments[1], moments[2]) << body.name;
    // The CoM lies within 0.5 m of the body frame (no misplaced inertial origin).
    EXPECT_LT(inertia.com.norm(), 0.5) << body.name;
  }
}

TEST_F(LolaRobot, IsOnePointEightMetresTallStandingStraight) {
  stand(Eigen::VectorXd::Zero(model().joint_count()));
  double top = -1.0, bottom = 10.0;
  for (std::size_t b = 0; b < model().bodies().size(); ++b) {
    for (const CollisionShape& shape : model().bodies()[b].collisions) {
      const Eigen::Isometry3d pose = data_.body_poses[b] * shape.placement;
      const Eigen::Vector3d half = shape.type == CollisionShape::Type::kBox
                                       ? Eigen::Vector3d(shape.box_size / 2)
                                       : Eigen::Vector3d::Constant(shape.radius);
      const double extent = shape.type == CollisionShape::Type::kCylinder
                                ? shape.length / 2  // vertical cylinders at q = 0
                                : (pose.linear().cwiseAbs() * half).z();
      top = std::max(top, pose.translation().z() + extent);
      bottom = std::min(bottom, pose.translation().z() - extent);
    }
  }
  EXPECT_NEAR(top, 1.80, 1e-9);
  EXPECT_NEAR(bottom, 0.0, 1e-9);  // the soles
}

TEST_F(LolaRobot, CentreOfMassOfTheNominalPostureIsOverTheFeet) {
  stand(description().nominal_posture());
  EXPECT_GT(data_.com.z(), 0.90);
  EXPECT_LT(data_.com.z(), 0.96);
  EXPECT_NEAR(data_.com.y(), 0.0, 1e-9);
  // Over the middle of the support polygon: within 1 cm of the sole centres in x.
  EXPECT_NEAR(data_.com.x(), 0.0, 0.01);
  // The upper body upright: the IMU frame aligned with the world.
  EXPECT_TRUE(data_.frame_poses[description().imu_frame].linear().isApprox(
      Eigen::Matrix3d::Identity(), 1e-12));
}

TEST_F(LolaRobot, LegSegments) {
  stand(Eigen::VectorXd::Zero(model().joint_count()));
  const auto origin = [&](const char* joint) {
    return data_.joint_origins[model().joint_index(joint)];
  };
  for (const std::string side : {"l_", "r_"}) {
    EXPECT_NEAR((origin((side + "hip_pitch").c_str()) - origin((side + "knee").c_str())).norm(),
                0.42, 1e-12);  // thigh
    EXPECT_NEAR((origin((side + "knee").c_str()) - origin((side + "ankle_pitch").c_str())).norm(),
                0.42, 1e-12);                                             // shank
    EXPECT_NEAR(origin((side + "ankle_roll").c_str()).z(), 0.09, 1e-12);  // ankle above the sole
    EXPECT_NEAR(std::abs(origin((side + "hip_pitch").c_str()).y()), 0.09, 1e-12);
  }
}

// The two collision boxes of each foot (heel segment, toe segment) form the sole rectangle of
// lola.yaml on the sole frame's plane, split at the toe joint.
TEST_F(LolaRobot, FootCollisionBoxesFormTheSoleOfTheDescription) {
  stand(Eigen::VectorXd::Zero(model().joint_count()));
  const SoleGeometry& sole = description().sole;
  EXPECT_DOUBLE_EQ(sole.length, 0.22);
  EXPECT_DOUBLE_EQ(sole.width, 0.10);
  EXPECT_DOUBLE_EQ(sole.heel_length(), 0.16);
  const char* const segments[2][2] = {{"l_foot", "l_toe_segment"}, {"r_foot", "r_toe_segment"}};
  for (const Side side : kSides) {
    const Eigen::Isometry3d& sole_pose = data_.frame_poses[description().sole_frames[side]];
    // x ranges of the heel and toe boxes' bottom faces in the sole frame
    Eigen::Vector2d x_range[2];
    for (int segment = 0; segment < 2; ++segment) {
      const BodyIndex b = body(segments[side][segment]);
      ASSERT_EQ(model().bodies()[b].collisions.size(), 1u) << segments[side][segment];
      const CollisionShape& box = model().bodies()[b].collisions[0];
      ASSERT_EQ(box.type, CollisionShape::Type::kBox);
      const Eigen::Isometry3d in_sole = sole_pose.inverse() * data_.body_poses[b] * box.placement;
      EXPECT_TRUE(in_sole.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
      const Eigen::Vector3d lower = in_sole.translation() - box.box_size / 2;
      const Eigen::Vector3d upper = in_sole.translation() + box.box_size / 2;
      EXPECT_NEAR(lower.z(), 0.0, 1e-12) << "bottom face on the sole plane";
      EXPECT_NEAR(lower.y(), -sole.width / 2, 1e-12);
      EXPECT_NEAR(upper.y(), sole.width / 2, 1e-12);
      x_range[segment] = Eigen::Vector2d(lower.x(), upper.x());
    }
    EXPECT_NEAR(x_range[0][0], -sole.length / 2, 1e-12);  // heel edge
    EXPECT_NEAR(x_range[0][1], x_range[1][0], 1e-12);     // split at the toe joint
    EXPECT_NEAR(x_range[1][1], sole.length / 2, 1e-12);   // toe tip
    EXPECT_NEAR(x_range[1][1] - x_range[1][0], sole.toe_length, 1e-12);
    // The toe joint's axis lies over the split.
    const JointIndex toe = model().bodies()[body(segments[side][1])].joint;
    EXPECT_NEAR((sole_pose.inverse() * data_.joint_origins[toe]).x(), x_range[0][1], 1e-12);
  }
}

TEST_F(LolaRobot, SensorFrames) {
  EXPECT_EQ(model().frames()[description().imu_frame].body, kBaseBody);  // on the upper body
  stand(description().nominal_posture());
  for (const Side side : kSides) {
    const FrameIndex fts = description().fts_frames[side];
    const FrameIndex sole = description().sole_frames[side];
    // Both on the foot (heel segment) body, the sensor between the ankle and the sole.
    EXPECT_EQ(model().frames()[fts].body, model().frames()[sole].body);
    const double height = data_.frame_poses[fts].translation().z();
    EXPECT_GT(height, 0.0);
    EXPECT_LT(height, 0.09);
    // Below the sensor: the foot and the toe segment.
    const MassProperties below = subtree_mass_properties(model(), data_, fts);
    EXPECT_NEAR(below.mass, 1.6, 1e-12);
    EXPECT_LT(below.com.z(), height);
  }
}

TEST_F(LolaRobot, LimitsAreInTheRangeOfLolasDrives) {
  for (const Joint& joint : model().joints()) {
    const JointLimits& l = joint.limits;
    EXPECT_LT(l.lower, l.upper) << joint.name;
    EXPECT_GE(l.velocity, 5.0) << joint.name;
    EXPECT_LE(l.velocity, 10.0) << joint.name;
    const bool leg_main = joint.name.find("hip_roll") != std::string::npos ||
                          joint.name.find("hip_pitch") != std::string::npos ||
                          joint.name.find("knee") != std::string::npos;
    if (leg_main) {
      EXPECT_GE(l.effort, 100.0) << joint.name;
      EXPECT_LE(l.effort, 300.0) << joint.name;
    }
  }
}

TEST_F(LolaRobot, DrivesAreStiffAndWellDampedOnTheInertiaTheyMove) {
  stand(description().nominal_posture());
  ASSERT_EQ(description().drives.size(), 24u);
  for (JointIndex j = 0; j < model().joint_count(); ++j) {
    const JointDrive& drive = description().drives[j];
    EXPECT_EQ(drive.torque_limit, model().joints()[j].limits.effort);
    EXPECT_EQ(drive.velocity_limit, model().joints()[j].limits.velocity);
    const DriveParameters& p = drive.parameters;
    const double inertia = joint_outboard_inertia(model(), data_, j) + p.armature;
    const double zeta = p.kd / (2.0 * std::sqrt(p.kp * inertia));
    EXPECT_GE(zeta, 0.6) << model().joints()[j].name;
    EXPECT_LE(zeta, 1.0) << model().joints()[j].name;
    // The leg drives (toes aside) are stiff: at most 1.25 mrad of deflection per 10 N m.
    const bool toe = model().joints()[j].name.find("toe") != std::string::npos;
    if (j < 14 && !toe) {
      EXPECT_GE(p.kp, 8000.0) << model().joints()[j].name;
    }
  }
  EXPECT_EQ(
      description().drive_groups[description().drives[model().joint_index("l_knee")].group].name,
      "knee");
}

TEST_F(LolaRobot, ContactAndNoiseFigures) {
  const SoleContact& contact = description().contact;
  EXPECT_GE(contact.stiffness, 2e5);
  EXPECT_LE(contact.stiffness, 5e5);
  // Both feet under the whole robot: a damping ratio between 0.3 and 1.
  const double zeta = 2 * contact.damping / (2 * std::sqrt(2 * contact.stiffness * 60.0));
  EXPECT_GT(zeta, 0.3);
  EXPECT_LT(zeta, 1.0);
  EXPECT_GE(contact.friction, 0.8);
  EXPECT_LE(contact.friction, 1.0);
  EXPECT_GT(description().noise.imu.angular_velocity_std, 0.0);
  EXPECT_GT(description().noise.fts.force_std, 0.0);
  EXPECT_GT(description().noise.joints.position_std, 0.0);
  EXPECT_NO_THROW(description().posture("nominal"));
  EXPECT_THROW(description().posture("dance"), std::out_of_range);
}

}  // namespace
}  // namespace lola::model
