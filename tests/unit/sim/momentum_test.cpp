// Newton's second law for the whole robot: a push changes the linear momentum by its impulse,
// with the ground's and gravity's impulses on the standing robot.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

Push torso_push(uint64_t start, uint64_t duration, const Eigen::Vector3d& force) {
  Push push;
  push.link = "torso";
  push.point = Eigen::Vector3d(0.05, 0.08, 0.25);  // off the CoM: it also spins the robot
  push.force = force;
  push.start_tick = start;
  push.duration_ticks = duration;
  return push;
}

TEST(Momentum, InTheAirAPushChangesTheCoMVelocityByItsImpulseOverTheMass) {
  RobotSimulation sim(lola_robot(), weightless());
  put_in_air(sim);
  run_for(sim, 0.05);
  const Eigen::Vector3d v0 = sim.truth().com_velocity;
  const Eigen::Vector3d force(80.0, -30.0, 20.0);
  sim.add_push(torso_push(sim.tick() + 10, 50, force));
  run_for(sim, 0.2);
  const Eigen::Vector3d expected =
      force * 50 * sim.config().tick_s / sim.robot().model.total_mass();
  const Eigen::Vector3d dv = sim.truth().com_velocity - v0;
  EXPECT_LT((dv - expected).norm(), 0.01 * expected.norm());
  RecordProperty("air_push_dv_error", figure((dv - expected).norm() / expected.norm()));
  // The CoM of the model at Bullet's configuration moves with that velocity.
  const Eigen::Vector3d c0 = sim.truth().com;
  run_for(sim, 0.1);
  EXPECT_LT((sim.truth().com - c0 - 0.1 * sim.truth().com_velocity).norm(), 1e-4);
  EXPECT_FALSE(sim.truth().non_foot_contact);
}

TEST(Momentum, StandingTheMomentumChangeIsPushPlusGroundPlusGravityImpulse) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  run_for(sim, 0.5);
  const double t = sim.config().tick_s;
  const Eigen::Vector3d gravity_force(0.0, 0.0, -weight(sim));
  const Eigen::Vector3d p0 = sim.truth().linear_momentum;
  sim.add_push(torso_push(sim.tick() + 20, 100, Eigen::Vector3d(120.0, 40.0, 0.0)));
  Eigen::Vector3d push_impulse = Eigen::Vector3d::Zero();
  Eigen::Vector3d other_impulse = Eigen::Vector3d::Zero();
  for (int k = 0; k < ticks(sim, 0.4); ++k) {
    sim.step();
    const TruthState& truth = sim.truth();
    push_impulse += truth.push_force * t;
    other_impulse += (truth.contact_force[0] + truth.contact_force[1] + gravity_force) * t;
  }
  ASSERT_NEAR(push_impulse.norm(), std::sqrt(120.0 * 120.0 + 40.0 * 40.0) * 0.1, 1e-9);
  const Eigen::Vector3d dp = sim.truth().linear_momentum - p0;
  const Eigen::Vector3d error = dp - (push_impulse + other_impulse);
  EXPECT_LT(error.norm(), 0.02 * push_impulse.norm());
  RecordProperty("standing_push_momentum_error", figure(error.norm() / push_impulse.norm()));
  EXPECT_FALSE(sim.truth().fallen);
}

}  // namespace
}  // namespace lola::sim::test
