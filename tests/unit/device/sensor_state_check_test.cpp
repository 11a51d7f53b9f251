// sensor_state_problem: a sample as the hal publishes it passes; a non-finite or physically
// impossible value anywhere is named.
// SensorsIntake: content before tick, each refusal with its counter and reason.
#include "lola/device/sensor_state_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using lola::device::sensor_state_problem;

lola_msgs::msg::SensorState good() {
  lola_msgs::msg::SensorState m{};
  m.tick(1000);
  m.valid(lola_msgs::msg::SensorState_Constants::VALID_IMU);
  for (int j = 0; j < 24; ++j) {
    m.joint_position()[j] = 0.1 * (j % 5) - 0.2;
    m.joint_velocity()[j] = 0.5;
    m.joint_torque()[j] = -20.0;
  }
  m.inclination() = {0.02, -0.01};
  m.inclination_rate() = {0.1, 0.0};
  m.imu_orientation() = {1, 0, 0, 0};
  m.foot_wrench()[0].force() = {1, 2, 290};
  m.foot_wrench()[1].force() = {0, 0, 290};
  m.total_normal_force(580.0);
  return m;
}

std::string problem(const lola_msgs::msg::SensorState& m) {
  const char* p = sensor_state_problem(m);
  return p ? p : "";
}

TEST(SensorStateCheck, TheHalsSamplePasses) {
  EXPECT_EQ(problem(good()), "");
}

TEST(SensorStateCheck, NonFiniteValuesAnywhereAreNamed) {
  auto m = good();
  m.joint_velocity()[7] = NAN;
  EXPECT_NE(problem(m).find("joint value is not finite"), std::string::npos);
  m = good();
  m.inclination_rate()[1] = INFINITY;
  EXPECT_NE(problem(m).find("IMU value is not finite"), std::string::npos);
  m = good();
  m.foot_wrench()[1].torque()[2] = NAN;
  EXPECT_NE(problem(m).find("foot wrench"), std::string::npos);
  m = good();
  m.total_normal_force(NAN);
  EXPECT_NE(problem(m).find("normal force is not finite"), std::string::npos);
}

TEST(SensorStateCheck, ImpossibleValuesAreNamed) {
  auto m = good();
  m.inclination()[0] = 3.0;
  EXPECT_NE(problem(m).find("inclination beyond"), std::string::npos);
  m = good();
  m.joint_position()[3] = 10.0;
  EXPECT_NE(problem(m).find("joint position"), std::string::npos);
  m = good();
  m.imu_orientation() = {0.9, 0, 0, 0};
  EXPECT_NE(problem(m).find("unit quaternion"), std::string::npos);
  m = good();
  m.total_normal_force(-1e6);
  EXPECT_NE(problem(m).find("total normal force outside"), std::string::npos);
  m = good();
  m.total_normal_force(-5.0);  // sensor noise on an unloaded robot: fine
  EXPECT_EQ(problem(m), "");
}

}  // namespace

namespace {

using lola::device::SensorsIntake;
using Verdict = lola::device::TickSequence::Verdict;

lola_msgs::msg::SensorState at(uint64_t tick) {
  lola_msgs::msg::SensorState m = good();
  m.tick(tick);
  return m;
}

// Content first, then the tick: a bad sample of the current tick is refused as invalid and
// does not count as that tick, so the hal's own sample of it is still taken.
TEST(SensorsIntake, BadContentIsRefusedBeforeItsTickCounts) {
  std::atomic<int64_t> invalid{0}, stray{0};
  SensorsIntake intake(invalid, stray);
  EXPECT_EQ(intake.offer(at(1000)).tick, Verdict::kFirst);
  lola_msgs::msg::SensorState bad = at(1001);
  bad.inclination()[0] = std::nan("");
  const SensorsIntake::Result& r = intake.offer(bad);
  EXPECT_FALSE(r.taken());
  EXPECT_EQ(r.refused_by, &invalid);
  EXPECT_EQ(std::string(r.reason), problem(bad));
  const SensorsIntake::Result& ok = intake.offer(at(1001));
  EXPECT_TRUE(ok.taken());
  EXPECT_EQ(ok.tick, Verdict::kNext);
}

TEST(SensorsIntake, AStrayTickIsRefusedWithTheLastTickAndTheStreamGoesOn) {
  std::atomic<int64_t> invalid{0}, stray{0};
  SensorsIntake intake(invalid, stray);
  intake.offer(at(1000));
  const SensorsIntake::Result& r = intake.offer(at(5));
  EXPECT_FALSE(r.taken());
  EXPECT_EQ(r.refused_by, &stray);
  EXPECT_EQ(std::string(r.reason), "the last tick is 1000");
  EXPECT_EQ(intake.offer(at(1001)).tick, Verdict::kNext);
  EXPECT_EQ(intake.offer(at(1001)).tick, Verdict::kDuplicate);
  EXPECT_EQ(intake.last_tick(), 1001u);
  EXPECT_EQ(invalid.load() + stray.load(), 0) << "the consumer counts (log::warn_counted)";
}

}  // namespace
