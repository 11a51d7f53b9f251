// Kinematics of lola_model: a small arm against poses, CoM, Jacobian and inertias computed by
// hand, and the LOLA model's frame and CoM Jacobians against central finite differences.
#include "lola/model/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lola/model/robot_description.hpp"
#include "model_test_util.hpp"

namespace lola::model {
namespace {

using test::kArmUrdf;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTight = 1e-12;

Model arm(const std::vector<std::string>& order = {}) {
  return Model::from_urdf_string(kArmUrdf, "arm.urdf", order);
}

// Base 1, 2, 3 m and turned 90 deg about z; shoulder and elbow at 90 deg.
Eigen::Isometry3d arm_base() {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  base.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return base;
}
const Eigen::Vector2d kArmQ(kPi / 2, kPi / 2);

TEST(ArmModel, FlattensTheUrdfIntoBodiesJointsAndFrames) {
  const Model model = arm();
  EXPECT_EQ(model.name(), "arm");
  ASSERT_EQ(model.joint_count(), 2);
  EXPECT_EQ(model.velocity_count(), 8);
  EXPECT_EQ(model.joints()[0].name, "shoulder");  // default: document order
  EXPECT_EQ(model.joints()[1].name, "elbow");
  ASSERT_EQ(model.bodies().size(), 3u);  // the tool is fixed: lumped into the forearm
  EXPECT_EQ(model.bodies()[2].name, "forearm");
  EXPECT_EQ(model.bodies()[2].parent, 1);
  EXPECT_EQ(model.bodies()[2].joint, 1);
  EXPECT_EQ(model.frames().size(), 5u);
  // The elbow's placement goes through the fixed bracket.
  EXPECT_TRUE(model.joints()[1].placement.translation().isApprox(Eigen::Vector3d(0.4, 0.0, 0.0)));
  EXPECT_TRUE(model.joints()[1].placement.linear().isApprox(Eigen::Matrix3d::Identity()));
  const Frame& bracket = model.frames()[model.frame_index("bracket")];
  EXPECT_EQ(bracket.body, 1);
  EXPECT_TRUE(bracket.placement.translation().isApprox(Eigen::Vector3d(0.2, 0.0, 0.0)));
  const Frame& tool = model.frames()[model.frame_index("tool")];
  EXPECT_EQ(tool.body, 2);
  EXPECT_TRUE(tool.placement.translation().isApprox(Eigen::Vector3d(0.3, 0.0, 0.0)));

  // Forearm 0.5 kg at x = 0.15 plus tool 0.25 kg at x = 0.3: 0.75 kg at x = 0.2; the
  // parallel-axis terms add 0.5 * 0.05^2 + 0.25 * 0.1^2 = 0.00375 kg m^2 about y and z.
  const BodyInertia& forearm = model.bodies()[2].inertia;
  EXPECT_NEAR(forearm.mass, 0.75, kTight);
  EXPECT_TRUE(forearm.com.isApprox(Eigen::Vector3d(0.2, 0.0, 0.0), kTight));
  EXPECT_TRUE(forearm.rotational.isApprox(
      Eigen::Vector3d(0.0006, 0.00585, 0.00585).asDiagonal().toDenseMatrix(), kTight));
  ASSERT_EQ(model.bodies()[2].collisions.size(), 2u);
  EXPECT_EQ(model.bodies()[2].collisions[1].type, CollisionShape::Type::kSphere);
  EXPECT_TRUE(model.bodies()[2].collisions[1].placement.translation().isApprox(
      Eigen::Vector3d(0.3, 0.0, 0.0)));

  EXPECT_NEAR(model.total_mass(), 3.75, kTight);
  EXPECT_NEAR(model.subtree_mass(1), 1.75, kTight);
  EXPECT_EQ(model.joints()[1].limits.effort, 20.0);
  EXPECT_FALSE(model.find_frame("nothing"));
  EXPECT_THROW(model.frame_index("nothing"), std::out_of_range);
}

TEST(ArmModel, PosesAndCentreOfMassMatchHandComputation) {
  const Model model = arm();
  Data data(model);
  forward_kinematics(model, data, arm_base(), kArmQ);

  // Upper arm: shoulder 0.5 m above the base, base yaw 90 + shoulder 90 = 180 deg.
  const Eigen::Isometry3d& upper = data.body_poses[1];
  EXPECT_TRUE(upper.translation().isApprox(Eigen::Vector3d(1.0, 2.0, 3.5), kTight));
  EXPECT_TRUE(
      upper.linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix(), kTight));
  // Forearm: at the elbow 0.4 m along the upper arm (now pointing to -x), pitched 90 deg about
  // its y: it points down.
  const Eigen::Isometry3d& forearm = data.body_poses[2];
  Eigen::Matrix3d forearm_rotation;
  forearm_rotation << 0, 0, -1, 0, -1, 0, -1, 0, 0;
  EXPECT_TRUE(forearm.translation().isApprox(Eigen::Vector3d(0.6, 2.0, 3.5), kTight));
  EXPECT_TRUE(forearm.linear().isApprox(forearm_rotation, kTight));
  const Eigen::Isometry3d& tool = data.frame_poses[model.frame_index("tool")];
  EXPECT_TRUE(tool.translation().isApprox(Eigen::Vector3d(0.6, 2.0, 3.2), kTight));
  EXPECT_TRUE(tool.linear().isApprox(forearm_rotation, kTight));
  EXPECT_TRUE(data.joint_axes[1].isApprox(Eigen::Vector3d(0.0, -1.0, 0.0), kTight));
  EXPECT_TRUE(data.joint_origins[0].isApprox(Eigen::Vector3d(1.0, 2.0, 3.5), kTight));

  // CoM: base 2 kg at (1, 2, 3.1), upper 1 kg at (0.8, 2, 3.5), forearm + tool 0.75 kg at
  // (0.6, 2, 3.3).
  const Eigen::Vector3d com((2 * 1.0 + 0.8 + 0.75 * 0.6) / 3.75, 2.0,
                            (2 * 3.1 + 3.5 + 0.75 * 3.3) / 3.75);
  EXPECT_TRUE(data.com.isApprox(com, kTight));
  const MassProperties below_tool = subtree_mass_properties(model, data, model.frame_index("tool"));
  EXPECT_NEAR(below_tool.mass, 0.75, kTight);
  EXPECT_TRUE(below_tool.com.isApprox(Eigen::Vector3d(0.6, 2.0, 3.3), kTight));

  // Shoulder (vertical axis through x = 1, y = 2): upper I_zz + 1 kg at 0.2 m, forearm
  // (its x is vertical now) I_xx + 0.75 kg at 0.4 m. Elbow: forearm I_yy + 0.75 kg at 0.2 m.
  EXPECT_NEAR(joint_outboard_inertia(model, data, 0), 0.004 + 0.04 + 0.0006 + 0.12, kTight);
  EXPECT_NEAR(joint_outboard_inertia(model, data, 1), 0.00585 + 0.03, kTight);
}

TEST(ArmModel, FrameJacobianMatchesHandComputation) {
  const Model model = arm();
  Data data(model);
  forward_kinematics(model, data, arm_base(), kArmQ);
  Eigen::MatrixXd jacobian(6, model.velocity_count());
  frame_jacobian(model, data, model.frame_index("tool"), jacobian);

  // Tool at p = (0.6, 2, 3.2); base origin (1, 2, 3); shoulder z through (1, 2, 3.5); elbow
  // axis -y through (0.6, 2, 3.5).
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(6, 8);
  expected.block<3, 3>(0, 0).setIdentity();
  expected.block<3, 3>(3, 3).setIdentity();
  const Eigen::Vector3d r(-0.4, 0.0, 0.2);  // p - base origin: v = v_B + w x r
  expected.block<3, 3>(0, 3) << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;
  expected.col(6) << 0, -0.4, 0, 0, 0, 1;  // z x (-0.4, 0, -0.3)
  expected.col(7) << 0.3, 0, 0, 0, -1, 0;  // -y x (0, 0, -0.3)
  EXPECT_TRUE(jacobian.isApprox(expected, kTight)) << jacobian;

  // With the joint order reversed, the joint columns swap.
  const Model reversed = arm({"elbow", "shoulder"});
  Data reversed_data(reversed);
  forward_kinematics(reversed, reversed_data, arm_base(), Eigen::Vector2d(kArmQ[1], kArmQ[0]));
  frame_jacobian(reversed, reversed_data, reversed.frame_index("tool"), jacobian);
  EXPECT_TRUE(jacobian.col(6).isApprox(expected.col(7), kTight));
  EXPECT_TRUE(jacobian.col(7).isApprox(expected.col(6), kTight));
}

TEST(ArmModel, RefusesMismatchedSizes) {
  const Model model = arm();
  Data data(model);
  EXPECT_THROW(
      forward_kinematics(model, data, Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero()),
      std::invalid_argument);
  forward_kinematics(model, data, Eigen::Isometry3d::Identity(), Eigen::Vector2d::Zero());
  Eigen::MatrixXd wrong(6, 7);
  EXPECT_THROW(frame_jacobian(model, data, 0, wrong), std::invalid_argument);
  EXPECT_THROW(com_jacobian(model, data, wrong), std::invalid_argument);
  Eigen::MatrixXd right(6, 8);
  EXPECT_THROW(frame_jacobian(model, data, 99, right), std::out_of_range);
  const Model other = Model::from_urdf_file(test::kLolaUrdf);
  EXPECT_THROW(forward_kinematics(other, data, Eigen::Isometry3d::Identity(),
                                  Eigen::VectorXd::Zero(other.joint_count())),
               std::invalid_argument);
}

// ---- finite differences on the LOLA model ----

/// World-frame rotation vector w with exp([w]x) = r.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

class LolaFiniteDifferences : public ::testing::Test {
 protected:
  LolaFiniteDifferences() : model_(Model::from_urdf_file(test::kLolaUrdf)), data_(model_) {}

  /// Evaluates at the configuration moved by +/- eps along generalized velocity direction i
  /// (base translation in world, base rotation about a world axis, one joint).
  void evaluate_moved(const Eigen::Isometry3d& base, const Eigen::VectorXd& q, int i, double eps,
                      Data& out) {
    Eigen::Isometry3d moved_base = base;
    Eigen::VectorXd moved_q = q;
    if (i < 3) {
      moved_base.translation()[i] += eps;
    } else if (i < 6) {
      moved_base.linear() =
          Eigen::AngleAxisd(eps, Eigen::Vector3d::Unit(i - 3)).toRotationMatrix() * base.linear();
    } else {
      moved_q[i - kBaseDofs] += eps;
    }
    forward_kinematics(model_, out, moved_base, moved_q);
  }

  Model model_;
  Data data_;
};

TEST_F(LolaFiniteDifferences, FrameJacobiansOfEveryFrame) {
  constexpr double kEps = 1e-6;
  std::mt19937 rng(7);
  Data plus(model_), minus(model_);
  Eigen::MatrixXd jacobian(6, model_.velocity_count());
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::Isometry3d base = test::random_pose(rng);
    const Eigen::VectorXd q = test::random_q(model_, rng);
    forward_kinematics(model_, data_, base, q);
    for (FrameIndex f = 0; f < static_cast<FrameIndex>(model_.frames().size()); ++f) {
      frame_jacobian(model_, data_, f, jacobian);
      for (int i = 0; i < model_.velocity_count(); ++i) {
        evaluate_moved(base, q, i, kEps, plus);
        evaluate_moved(base, q, i, -kEps, minus);
        const Eigen::Vector3d linear =
            (plus.frame_poses[f].translation() - minus.frame_poses[f].translation()) / (2 * kEps);
        const Eigen::Vector3d angular = rotation_vector(plus.frame_poses[f].linear() *
                                                        minus.frame_poses[f].linear().transpose()) /
                                        (2 * kEps);
        EXPECT_LT((jacobian.block<3, 1>(0, i) - linear).norm(), 1e-6)
            << model_.frames()[f].name << " column " << i;
        EXPECT_LT((jacobian.block<3, 1>(3, i) - angular).norm(), 1e-6)
            << model_.frames()[f].name << " column " << i;
      }
    }
  }
}

TEST_F(LolaFiniteDifferences, ComJacobian) {
  constexpr double kEps = 1e-6;
  std::mt19937 rng(11);
  Data plus(model_), minus(model_);
  Eigen::MatrixXd jacobian(3, model_.velocity_count());
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::Isometry3d base = test::random_pose(rng);
    const Eigen::VectorXd q = test::random_q(model_, rng);
    forward_kinematics(model_, data_, base, q);
    com_jacobian(model_, data_, jacobian);
    for (int i = 0; i < model_.velocity_count(); ++i) {
      evaluate_moved(base, q, i, kEps, plus);
      evaluate_moved(base, q, i, -kEps, minus);
      const Eigen::Vector3d derivative = (plus.com - minus.com) / (2 * kEps);
      EXPECT_LT((jacobian.col(i) - derivative).norm(), 1e-6) << "column " << i;
    }
  }
}

TEST_F(LolaFiniteDifferences, ComIsTheMassWeightedMeanOfTheBodies) {
  std::mt19937 rng(3);
  forward_kinematics(model_, data_, test::random_pose(rng), test::random_q(model_, rng));
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (std::size_t b = 0; b < model_.bodies().size(); ++b) {
    const BodyInertia& inertia = model_.bodies()[b].inertia;
    moment += inertia.mass * (data_.body_poses[b] * inertia.com);
  }
  EXPECT_TRUE(data_.com.isApprox(moment / model_.total_mass(), 1e-12));
}

TEST(StanceBasePose, PutsTheSolesOnTheGroundAroundTheOrigin) {
  const Robot robot = load_robot(test::kLolaUrdf, test::kLolaYaml);
  const Model& model = robot.model;
  Data data(model);
  const auto& soles = robot.description.sole_frames;
  const Eigen::Isometry3d base = stance_base_pose(model, data, robot.description.nominal_posture(),
                                                  soles[kLeft], soles[kRight]);
  for (const Side side : kSides) {
    const Eigen::Isometry3d& sole = data.frame_poses[soles[side]];
    EXPECT_NEAR(sole.translation().z(), 0.0, 1e-12);
    EXPECT_NEAR(sole.translation().x(), 0.0, 1e-12);
    EXPECT_TRUE(sole.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  }
  EXPECT_NEAR(data.frame_poses[soles[kLeft]].translation().y(),
              -data.frame_poses[soles[kRight]].translation().y(), 1e-12);
  // The upper body stands upright over the feet.
  EXPECT_TRUE(base.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_GT(base.translation().z(), 0.9);
}

}  // namespace
}  // namespace lola::model
