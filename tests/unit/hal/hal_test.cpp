// hal algorithms: device sample checks and conversion, the command gate and its watchdog.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "lola/hal/command_gate.hpp"
#include "lola/hal/sensor_conversion.hpp"
#include "lola/model/kinematics.hpp"

namespace {

using lola::hal::CommandGate;
using lola::hal::DeviceSample;
using lola::hal::GateMode;
using lola::hal::SensorConverter;
using lola::hal::SensorSample;

const lola::model::Robot& robot() {
  static const lola::model::Robot r = lola::model::load_robot(
      LOLA_SOURCE_DIR "/config/robot/lola.urdf", LOLA_SOURCE_DIR "/config/robot/lola.yaml");
  return r;
}

DeviceSample standing_sample(uint64_t tick) {
  DeviceSample s;
  s.tick = tick;
  s.joint_position = robot().description.nominal_posture();
  s.joint_velocity = Eigen::VectorXd::Zero(24);
  s.joint_torque = Eigen::VectorXd::Zero(24);
  s.imu_linear_acceleration = Eigen::Vector3d(0, 0, 9.81);
  for (auto& w : s.fts)
    w.force = Eigen::Vector3d(0, 0, 280.0);
  return s;
}

SensorSample empty_output() {
  SensorSample out;
  out.joint_position = out.joint_velocity = out.joint_torque = Eigen::VectorXd::Constant(24, -7.0);
  return out;
}

/// The IMU orientation (w x y z) that puts the upper body at rotation R in the world.
Eigen::Vector4d imu_orientation_for(const Eigen::Matrix3d& R_world_body) {
  const auto& imu = robot().model.frames()[robot().description.imu_frame];
  const Eigen::Quaterniond q(R_world_body * imu.placement.rotation());
  return {q.w(), q.x(), q.y(), q.z()};
}

TEST(SensorConversion, UprightBodyHasZeroInclination) {
  SensorConverter c(robot(), {});
  DeviceSample in = standing_sample(1);
  in.imu_orientation_wxyz = imu_orientation_for(Eigen::Matrix3d::Identity());
  SensorSample out = empty_output();
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  EXPECT_NEAR(out.inclination.norm(), 0.0, 1e-12);
  EXPECT_EQ(out.joint_position, in.joint_position);
  EXPECT_TRUE(out.contact[0] && out.contact[1]);
  EXPECT_NEAR(out.total_normal_force, 560.0, 1e-9);
}

TEST(SensorConversion, InclinationAboutEachAxisAndItsRate) {
  SensorConverter c(robot(), {});
  SensorSample out = empty_output();
  DeviceSample in = standing_sample(1);
  in.imu_orientation_wxyz =
      imu_orientation_for(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()).toRotationMatrix());
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  EXPECT_NEAR(out.inclination[0], 0.1, 1e-12);
  EXPECT_NEAR(out.inclination[1], 0.0, 1e-12);
  in.tick = 2;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  in.imu_orientation_wxyz =
      imu_orientation_for(Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()).toRotationMatrix());
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  EXPECT_NEAR(out.inclination[1], -0.05, 1e-12);
  // Rate: a finite difference of the inclination along the IMU's angular velocity.
  const auto& imu = robot().model.frames()[robot().description.imu_frame];
  const Eigen::Vector3d w_world(0.2, -0.4, 0.3);
  const double h = 1e-6;
  in.tick = 3;
  in.imu_orientation_wxyz = imu_orientation_for(R);
  in.imu_angular_velocity =
      (R * imu.placement.rotation()).transpose() * w_world;  // gyro: IMU frame
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  const Eigen::Vector2d phi0 = out.inclination, rate = out.inclination_rate;
  in.tick = 4;
  in.imu_orientation_wxyz =
      imu_orientation_for(Eigen::AngleAxisd(h * w_world.norm(), w_world.normalized()) * R);
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  EXPECT_NEAR((out.inclination - phi0).x() / h, rate.x(), 1e-5);
  EXPECT_NEAR((out.inclination - phi0).y() / h, rate.y(), 1e-5);
}

TEST(SensorConversion, FootWrenchIsMovedToTheSoleFrame) {
  SensorConverter c(robot(), {});
  lola::model::Data data(robot().model);
  lola::model::forward_kinematics(robot().model, data, Eigen::Isometry3d::Identity(),
                                  robot().description.nominal_posture());
  const auto& d = robot().description;
  const Eigen::Isometry3d X_sole_fts =
      data.frame_poses[d.sole_frames[0]].inverse() * data.frame_poses[d.fts_frames[0]];
  DeviceSample in = standing_sample(1);
  in.fts[0].force = Eigen::Vector3d(10.0, 0.0, 300.0);  // sensor frame
  in.fts[0].torque = Eigen::Vector3d(0.0, 1.0, 0.0);
  SensorSample out = empty_output();
  ASSERT_TRUE(c.convert(in, out)) << c.reason();
  const Eigen::Vector3d f = X_sole_fts.rotation() * in.fts[0].force;
  EXPECT_TRUE(out.sole_wrench[0].force.isApprox(f, 1e-12));
  const Eigen::Vector3d tau =
      X_sole_fts.rotation() * in.fts[0].torque + X_sole_fts.translation().cross(f);
  EXPECT_TRUE(out.sole_wrench[0].torque.isApprox(tau, 1e-12));
  EXPECT_GT(X_sole_fts.translation().z(), 0.02) << "the FTS sits above the sole";
}

TEST(SensorConversion, BadSamplesAreRejectedWithTheirReason) {
  SensorConverter c(robot(), {});
  SensorSample out = empty_output();
  ASSERT_TRUE(c.convert(standing_sample(10), out));
  struct Case {
    const char* expected;
    void (*spoil)(DeviceSample&);
  };
  const Case cases[] = {
      {"stale tick", [](DeviceSample& s) { s.tick = 10; }},
      {"not finite",
       [](DeviceSample& s) { s.joint_velocity[4] = std::numeric_limits<double>::quiet_NaN(); }},
      {"outside", [](DeviceSample& s) { s.joint_position[2] = 9.0; }},
      {"unit quaternion",
       [](DeviceSample& s) { s.imu_orientation_wxyz = Eigen::Vector4d(0.5, 0, 0, 0); }},
      {"angular velocity out of range",
       [](DeviceSample& s) { s.imu_angular_velocity.x() = 100.0; }},
      {"imu: not finite", [](DeviceSample& s) { s.imu_linear_acceleration.z() = INFINITY; }},
      {"fts right: force out of range", [](DeviceSample& s) { s.fts[1].force.z() = 1e5; }},
  };
  uint64_t tick = 11;
  for (const Case& k : cases) {
    DeviceSample in = standing_sample(tick++);
    k.spoil(in);
    SensorSample untouched = empty_output();
    EXPECT_FALSE(c.convert(in, untouched)) << k.expected;
    EXPECT_NE(std::string(c.reason()).find(k.expected), std::string::npos) << c.reason();
    EXPECT_EQ(untouched.joint_position[0], -7.0) << "a rejected sample must not reach the output";
  }
}

TEST(SensorConversion, ContactHasHysteresis) {
  SensorConverter c(robot(), {});  // on above 60 N, off below 30 N
  SensorSample out = empty_output();
  uint64_t tick = 1;
  auto with_force = [&](double fz) {
    DeviceSample in = standing_sample(tick++);
    in.fts[0].force = Eigen::Vector3d(0, 0, fz);
    EXPECT_TRUE(c.convert(in, out)) << c.reason();
    return out.contact[0];
  };
  EXPECT_FALSE(with_force(0.0));
  EXPECT_FALSE(with_force(50.0));
  EXPECT_TRUE(with_force(70.0));
  EXPECT_TRUE(with_force(40.0));
  EXPECT_FALSE(with_force(20.0));
}

class CommandGateTest : public ::testing::Test {
 protected:
  CommandGateTest() : gate_(robot().model, lola::hal::CommandGateConfig{}, 0.001) {
    cmd_.position = robot().description.nominal_posture();
    cmd_.velocity = Eigen::VectorXd::Zero(24);
    out_.position = out_.velocity = Eigen::VectorXd::Zero(24);
  }
  lola::device::JointSetpoints command_for(uint64_t tick) {
    auto c = cmd_;
    c.tick = tick;
    c.state_tick = tick - 1;
    return c;
  }
  CommandGate gate_;
  lola::device::JointSetpoints cmd_, out_;
};

TEST_F(CommandGateTest, HoldsThePostureItFoundUntilTheFirstCommand) {
  Eigen::VectorXd found = robot().description.nominal_posture();
  found[2] += 0.01;
  gate_.set_idle_position(found);
  ASSERT_TRUE(gate_.on_device_tick(100, out_));
  EXPECT_EQ(gate_.mode(), GateMode::kIdle);
  EXPECT_EQ(out_.tick, 101u);
  EXPECT_EQ(out_.mode, static_cast<uint8_t>(lola::device::DriveCommandMode::kHold));
  EXPECT_EQ(out_.position, found);
  EXPECT_EQ(gate_.misses(), 0u);
}

TEST_F(CommandGateTest, ForwardsGoodCommandsAndRejectsJumps) {
  ASSERT_TRUE(gate_.accept(command_for(101), 101, out_).ok());
  EXPECT_EQ(gate_.mode(), GateMode::kForwarding);
  EXPECT_FALSE(gate_.on_device_tick(101, out_))
      << "the command for 101 is there, the one for 102 is on its way";
  EXPECT_EQ(gate_.misses(), 0u);
  auto jump = command_for(102);
  jump.position[3] += 0.2;  // 0.2 rad in 1 ms: 200 rad/s
  const auto c = gate_.accept(jump, 102, out_);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(std::string(c.reason.data()).find("jumps"), std::string::npos) << c.reason.data();
  auto nan = command_for(102);
  nan.velocity[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(gate_.accept(nan, 102, out_).ok());
}

TEST_F(CommandGateTest, ExtrapolatesThenHoldsThenDamps) {
  auto moving = command_for(101);
  moving.velocity[5] = 0.5;
  ASSERT_TRUE(gate_.accept(moving, 101, out_).ok());
  // The controller goes silent after tick 101: sample 101 still waits for its answer, the
  // command for 102, so sample 102 is the first miss.
  EXPECT_FALSE(gate_.on_device_tick(101, out_));
  for (uint64_t k = 102; k <= 105; ++k) {
    ASSERT_TRUE(gate_.on_device_tick(k, out_));
    EXPECT_EQ(gate_.mode(), GateMode::kExtrapolating) << k;
    EXPECT_EQ(out_.tick, k + 1);
    EXPECT_NEAR(out_.position[5],
                moving.position[5] + 0.5 * 0.001 * static_cast<double>(k + 1 - 101), 1e-12);
  }
  ASSERT_TRUE(gate_.on_device_tick(106, out_));
  EXPECT_EQ(gate_.mode(), GateMode::kHolding);
  EXPECT_EQ(out_.mode, static_cast<uint8_t>(lola::device::DriveCommandMode::kHold));
  ASSERT_TRUE(gate_.on_device_tick(101 + 998, out_));  // the command for 1100: 999 ticks silent
  EXPECT_EQ(gate_.mode(), GateMode::kHolding);
  ASSERT_TRUE(gate_.on_device_tick(101 + 999, out_));  // 1000 ticks = damp_after_s
  EXPECT_EQ(gate_.mode(), GateMode::kDamping);
  EXPECT_EQ(out_.mode, static_cast<uint8_t>(lola::device::DriveCommandMode::kDamp));
  // The controller is back: no jump check against a command the drives stopped following.
  auto back = command_for(1200);
  back.position[3] += 0.2;
  EXPECT_TRUE(gate_.accept(back, 1200, out_).ok());
  EXPECT_EQ(gate_.mode(), GateMode::kForwarding);
}

TEST_F(CommandGateTest, ARejectedDeviceSampleIsAnsweredOnceByTheGate) {
  auto moving = command_for(101);
  moving.velocity[5] = 0.5;
  ASSERT_TRUE(gate_.accept(moving, 101, out_).ok());
  // Sample 101 is rejected: the controller never sees it, so the gate answers it, with the
  // command for 102 extrapolated one tick from the controller's command for 101.
  ASSERT_TRUE(gate_.on_rejected_device_tick(101, out_));
  EXPECT_EQ(out_.tick, 102u);
  EXPECT_EQ(out_.state_tick, 101u);
  EXPECT_EQ(gate_.mode(), GateMode::kExtrapolating);
  EXPECT_NEAR(out_.position[5], moving.position[5] + 0.5 * 0.001, 1e-12);
  EXPECT_EQ(gate_.misses(), 1u);
  // Sample 102 is good: the command for 102 went out (the gate's), not a second miss; the
  // controller answers 102 with the command for 103.
  EXPECT_FALSE(gate_.on_device_tick(102, out_));
  EXPECT_EQ(gate_.misses(), 1u);
  EXPECT_TRUE(gate_.accept(command_for(103), 103, out_).ok());
  EXPECT_EQ(gate_.mode(), GateMode::kForwarding);
  // Rejected samples in a row: extrapolated, then held, as any misses.
  for (uint64_t k = 103; k <= 108; ++k) ASSERT_TRUE(gate_.on_rejected_device_tick(k, out_));
  EXPECT_EQ(out_.tick, 109u);
  EXPECT_EQ(gate_.mode(), GateMode::kHolding);
  EXPECT_EQ(out_.mode, static_cast<uint8_t>(lola::device::DriveCommandMode::kHold));
}

TEST_F(CommandGateTest, ARejectedFirstSampleGetsNoAnswerAndLaterOnesTheIdleHold) {
  EXPECT_FALSE(gate_.on_rejected_device_tick(5, out_)) << "no posture known: nothing to hold";
  const Eigen::VectorXd found = robot().description.nominal_posture();
  gate_.set_idle_position(found);
  ASSERT_TRUE(gate_.on_rejected_device_tick(6, out_));
  EXPECT_EQ(out_.tick, 7u);
  EXPECT_EQ(out_.mode, static_cast<uint8_t>(lola::device::DriveCommandMode::kHold));
  EXPECT_EQ(out_.position, found);
}

}  // namespace
