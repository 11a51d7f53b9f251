// The Bullet multibody built from the model has the model's kinematics and mass properties:
// the same body poses for any configuration, the inertias (plus armature about the joint
// axes) in Bullet's principal link frames.
#include "multibody.hpp"

#include <gtest/gtest.h>

#include <random>

#include "lola/model/kinematics.hpp"
#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

Eigen::VectorXd armature(const model::Robot& robot) {
  Eigen::VectorXd a(robot.model.joint_count());
  for (int j = 0; j < a.size(); ++j)
    a[j] = robot.description.drives[j].parameters.armature;
  return a;
}

TEST(Multibody, BodyPosesMatchTheModelsKinematicsForAnyConfiguration) {
  const model::Robot& robot = lola_robot();
  const model::Model& model = robot.model;
  Multibody multibody(model, armature(robot), Eigen::Vector3d(0.0, 0.0, -9.81));
  model::Data data(model);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(model.joint_count());
    for (int j = 0; j < q.size(); ++j) {
      const model::JointLimits& limits = model.joints()[j].limits;
      q[j] = limits.lower + unit(random) * (limits.upper - limits.lower);
    }
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    base.translation() = Eigen::Vector3d(unit(random), unit(random), 1.0 + unit(random));
    multibody.set_state(base, q);
    model::forward_kinematics(model, data, base, q);

    Eigen::VectorXd q_read(q.size()), qdot(q.size());
    multibody.read_joints(q_read, qdot);
    EXPECT_EQ(q_read, q);
    EXPECT_LT((multibody.base_pose().matrix() - base.matrix()).norm(), 1e-12);
    for (std::size_t b = 0; b < model.bodies().size(); ++b) {
      const model::BodyIndex body = static_cast<model::BodyIndex>(b);
      const LinkState& link = multibody.links()[b];
      const Eigen::Isometry3d expected = data.body_poses[b] * multibody.body_to_link(body);
      EXPECT_LT((link.com - data.body_coms[b]).norm(), 1e-12) << model.bodies()[b].name;
      EXPECT_LT((link.rotation - expected.linear()).norm(), 1e-12) << model.bodies()[b].name;
    }
  }
}

TEST(Multibody, InertiasAreTheModelsPlusTheArmatureAboutTheJointAxis) {
  const model::Robot& robot = lola_robot();
  const model::Model& model = robot.model;
  const Eigen::VectorXd a = armature(robot);
  Multibody multibody(model, a, Eigen::Vector3d::Zero());
  multibody.set_state(Eigen::Isometry3d::Identity(), robot.description.nominal_posture());
  model::Data data(model);
  model::forward_kinematics(model, data, Eigen::Isometry3d::Identity(),
                            robot.description.nominal_posture());
  for (std::size_t b = 0; b < model.bodies().size(); ++b) {
    const model::Body& body = model.bodies()[b];
    const Eigen::Matrix3d& r = data.body_poses[b].linear();
    Eigen::Matrix3d expected = r * body.inertia.rotational * r.transpose();
    if (body.joint != model::kNoIndex) {
      const Eigen::Vector3d& axis = data.joint_axes[body.joint];
      expected += a[body.joint] * axis * axis.transpose();
    }
    const model::BodyIndex index = static_cast<model::BodyIndex>(b);
    EXPECT_LT((multibody.world_inertia(index) - expected).norm(), 1e-12 * (1.0 + expected.norm()))
        << body.name;
    EXPECT_EQ(multibody.mass(index), body.inertia.mass);
  }
}

TEST(Multibody, WithoutForcesInternalMotionKeepsTheCoMAndTheMomentum) {
  // Joint torques only, no gravity: the total momentum stays 0 (up to the integrator's
  // first-order error) and the model's CoM of Bullet's configuration stays where it was,
  // while the limbs swing by decimetres (a wrong pivot or axis would move it by as much).
  const model::Robot& robot = lola_robot();
  const model::Model& model = robot.model;
  Multibody multibody(model, armature(robot), Eigen::Vector3d::Zero());
  multibody.set_state(Eigen::Isometry3d::Identity(), robot.description.nominal_posture());
  model::Data data(model);
  Eigen::VectorXd q(model.joint_count()), qdot(model.joint_count());
  model::forward_kinematics(model, data, multibody.base_pose(),
                            robot.description.nominal_posture());
  const Eigen::Vector3d com = data.com;
  const model::FrameIndex hand = model.frame_index("l_hand");
  const Eigen::Vector3d hand_start = data.frame_poses[hand].translation();
  for (int k = 0; k < 2000; ++k) {
    for (model::JointIndex j = 0; j < model.joint_count(); ++j)
      multibody.add_joint_torque(j, 2.0 * std::sin(0.01 * k + j));
    multibody.step(2.5e-4);
  }
  multibody.read_joints(q, qdot);
  model::forward_kinematics(model, data, multibody.base_pose(), q);
  const double hand_travel = (data.frame_poses[hand].translation() - hand_start).norm();
  ASSERT_GT(hand_travel, 0.1);  // [m]
  double body_momenta = 0.0;    // sum of |m v| of the bodies
  for (std::size_t b = 0; b < model.bodies().size(); ++b)
    body_momenta +=
        multibody.mass(static_cast<model::BodyIndex>(b)) * multibody.links()[b].com_velocity.norm();
  Eigen::Vector3d linear, angular;
  multibody.momentum(0, static_cast<model::BodyIndex>(model.bodies().size()), linear, angular);
  EXPECT_LT(linear.norm(), 1e-3 * body_momenta);
  EXPECT_LT((data.com - com).norm(), 1e-4 * hand_travel);
}

}  // namespace
}  // namespace lola::sim::test
