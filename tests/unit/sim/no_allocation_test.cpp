// RobotSimulation::step() allocates nothing, counted by lola_test_allocation_counter (malloc &
// co. replaced: Eigen and Bullet take their heap memory from malloc).
#include <gtest/gtest.h>

#include "lola/model/robot_description.hpp"
#include "lola/sim/robot_simulation.hpp"
#include "lola/test/allocation_counter.hpp"

using lola::test::AllocationCounter;

namespace lola::sim {
namespace {

model::Robot lola_robot() {
  return model::load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                           std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
}

TEST(SimNoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(SimNoAllocation, StepsWithPushesModeChangesAndAFallAllocateNothing) {
  const model::Robot robot = lola_robot();
  SimulationConfig config;  // noise on: the generator is exercised too
  RobotSimulation sim(robot, config);
  Push push;
  push.link = "torso";
  push.force = Eigen::Vector3d(200.0, 0.0, 0.0);
  push.start_tick = 50;
  push.duration_ticks = 100;
  sim.add_push(push);  // queued before counting: add_push may allocate, step() may not
  const Eigen::VectorXd q = robot.description.nominal_posture();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  long count = 0;
  {
    AllocationCounter counter;
    for (int k = 0; k < 1500; ++k) {
      if (k == 400) sim.set_targets(DriveMode::kHold, q, zero);
      if (k == 600) sim.set_targets(DriveMode::kOff, q, zero);  // it falls: ground contacts
      sim.step();
    }
    count = counter.count();
  }
  EXPECT_EQ(count, 0);
  EXPECT_TRUE(sim.truth().fallen);
}

}  // namespace
}  // namespace lola::sim
