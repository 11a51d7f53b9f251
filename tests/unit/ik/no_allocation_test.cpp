// The per-tick calls of lola_wbik allocate nothing: the chained local stabilizer and IK
// (with clamped joints, damping and the resync blend), the resynchronization and the
// position-level solve, counted by lola_test_allocation_counter (malloc & co. replaced).
#include <gtest/gtest.h>

#include <cmath>

#include "ik_test_support.hpp"
#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"
#include "lola/test/allocation_counter.hpp"

using lola::test::AllocationCounter;

namespace lola::local_stabilizer_ik {
namespace {

TEST(NoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(NoAllocation, ResynchronizeStepAndSolve) {
  const model::Robot& robot = testing::lola_robot();
  // Everything the node holds, allocated before its loop starts.
  LocalStabilizerIk controller(robot, LocalStabilizerIkConfig{});
  WholeBodyIk ik(robot, WholeBodyIkConfig{}, 0.001);
  const Eigen::VectorXd nominal = robot.description.nominal_posture();
  const TaskTargets standing = testing::targets_of(robot, testing::nominal_stance(robot), nominal);
  TaskTargets targets = standing;
  SensorInput sensors;
  sensors.joint_position = nominal;
  sensors.joint_position[robot.model.joint_index("l_elbow")] -= 0.1;  // something to blend
  sensors.inclination_valid = true;
  for (model::Side side : model::kSides) {
    sensors.contact[side] = true;
    sensors.sole_wrench_valid[side] = true;
    sensors.sole_wrench[side].force.z() = 294.0;
  }
  double sink = 0.0;

  AllocationCounter counter;
  controller.resynchronize(sensors, targets);
  for (int k = 0; k < 3000; ++k) {
    const double t = 0.001 * k;
    targets = standing;
    targets.com_position.y() = 0.04 * std::sin(2.0 * t);  // swaying
    targets.com_velocity.y() = 0.08 * std::cos(2.0 * t);
    targets.contact[model::kRight] = k < 1500;  // then single support on the left
    if (k >= 2000) targets.feet[model::kRight].position.z() -= 0.3;  // beyond reach: clamping
    sensors.inclination = Eigen::Vector2d(0.01 * std::sin(3.0 * t), 0.02 * std::cos(3.0 * t));
    sensors.contact[model::kRight] = k < 1500;
    sink += controller.step(targets, sensors).position.sum();
  }
  TaskTargets shifted = standing;
  shifted.com_position.y() += 0.03;
  const IkSolveReport report = ik.solve(shifted, 10, 1e-9);
  const long allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(controller.ik().tick_report().solver.held_columns, 0);  // the clamping path ran
  EXPECT_TRUE(report.converged);
  EXPECT_GT(report.iterations, 1);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
