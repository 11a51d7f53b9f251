// The per-tick calls of lola_model allocate nothing, counted by lola_test_allocation_counter
// (malloc & co. replaced, so Eigen's heap memory is seen too).
#include <gtest/gtest.h>

#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/test/allocation_counter.hpp"

using lola::test::AllocationCounter;

namespace lola::model {
namespace {

TEST(NoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(NoAllocation, PerTickCalls) {
  const Robot robot = load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                                 std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  const Model& model = robot.model;
  const auto& soles = robot.description.sole_frames;
  // Everything a 1 kHz loop holds, allocated before it starts.
  Data data(model);
  Eigen::VectorXd q = robot.description.nominal_posture();
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::MatrixXd frame_jacobian_matrix(6, model.velocity_count());
  Eigen::MatrixXd com_jacobian_matrix(3, model.velocity_count());
  const FrameIndex sole = soles[kLeft];
  const FrameIndex fts = robot.description.fts_frames[kRight];
  const JointIndex knee = model.joint_index("l_knee");
  double sink = 0.0;

  AllocationCounter counter;
  for (int tick = 0; tick < 100; ++tick) {
    q[knee] = 0.7 + 1e-3 * tick;
    base.translation().z() = 1.0 + 1e-4 * tick;
    forward_kinematics(model, data, base, q);
    frame_jacobian(model, data, sole, frame_jacobian_matrix);
    com_jacobian(model, data, com_jacobian_matrix);
    sink += subtree_mass_properties(model, data, fts).mass;
    sink += joint_outboard_inertia(model, data, knee);
    sink += stance_base_pose(model, data, q, soles[kLeft], soles[kRight]).translation().z();
    // q passed as a Map over a plain array, as a bus message's joint array would be
    const Eigen::Map<const Eigen::VectorXd> mapped(q.data(), q.size());
    forward_kinematics(model, data, base, mapped);
  }
  const long allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(sink, 0.0);
}

}  // namespace
}  // namespace lola::model
