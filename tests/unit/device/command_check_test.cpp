// lola_device: the device's command checks and its watchdog.
#include "lola/device/command_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "lola/device/device_watchdog.hpp"
#include "lola/model/robot_description.hpp"

namespace {

using lola::device::CommandChecker;
using lola::device::CommandVerdict;
using lola::device::JointSetpoints;

class CommandCheckTest : public ::testing::Test {
 protected:
  CommandCheckTest()
      : robot_(lola::model::load_robot(LOLA_SOURCE_DIR "/config/robot/lola.urdf",
                                       LOLA_SOURCE_DIR "/config/robot/lola.yaml")),
        checker_(robot_.model, lola::device::CommandCheckConfig{}) {
    const int n = robot_.model.joint_count();
    command_.tick = 101;
    command_.state_tick = 100;
    command_.position = robot_.description.nominal_posture();
    command_.velocity = Eigen::VectorXd::Zero(n);
    out_.position = Eigen::VectorXd::Constant(n, -7.0);
    out_.velocity = Eigen::VectorXd::Constant(n, -7.0);
  }
  std::string reason(const lola::device::CommandCheck& c) { return c.reason.data(); }
  const lola::model::Joint& knee() {
    return robot_.model.joints()[robot_.model.joint_index(knee_name())];
  }
  std::string knee_name() {
    for (const auto& j : robot_.model.joints())
      if (j.name.find("knee") != std::string::npos) return j.name;
    return robot_.model.joints()[0].name;
  }

  lola::model::Robot robot_;
  CommandChecker checker_;
  JointSetpoints command_;
  JointSetpoints out_;
};

TEST_F(CommandCheckTest, NominalPostureIsAccepted) {
  const auto c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kAccepted) << reason(c);
  EXPECT_EQ(out_.position, command_.position);
  EXPECT_EQ(out_.tick, 101u);
}

TEST_F(CommandCheckTest, NaNIsRejectedAndNamesTheJoint) {
  const int j = robot_.model.joint_index(knee_name());
  command_.position[j] = std::numeric_limits<double>::quiet_NaN();
  const auto c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kRejected);
  EXPECT_NE(reason(c).find(knee_name()), std::string::npos) << reason(c);
  EXPECT_NE(reason(c).find("not finite"), std::string::npos) << reason(c);
  EXPECT_EQ(out_.position[0], -7.0) << "a rejected command must not touch the output";
}

TEST_F(CommandCheckTest, InfiniteVelocityIsRejected) {
  command_.velocity[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(checker_.check(command_, 101, out_).verdict, CommandVerdict::kRejected);
}

TEST_F(CommandCheckTest, SlightlyOutsideTheRangeIsClampedFarOutsideRejected) {
  const int j = robot_.model.joint_index(knee_name());
  command_.position[j] = knee().limits.upper + 0.01;
  auto c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kClamped) << reason(c);
  EXPECT_DOUBLE_EQ(out_.position[j], knee().limits.upper);
  command_.position[j] = knee().limits.upper + 0.5;
  c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kRejected);
  EXPECT_NE(reason(c).find("outside"), std::string::npos) << reason(c);
}

TEST_F(CommandCheckTest, VelocityAboveTheLimitIsClampedFarAboveRejected) {
  const int j = robot_.model.joint_index(knee_name());
  command_.velocity[j] = 1.2 * knee().limits.velocity;
  auto c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kClamped);
  EXPECT_DOUBLE_EQ(out_.velocity[j], knee().limits.velocity);
  command_.velocity[j] = -3.0 * knee().limits.velocity;
  EXPECT_EQ(checker_.check(command_, 101, out_).verdict, CommandVerdict::kRejected);
}

TEST_F(CommandCheckTest, StaleAndFutureTicksAreRejected) {
  command_.tick = 50;
  auto c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kRejected);
  EXPECT_NE(reason(c).find("stale"), std::string::npos) << reason(c);
  command_.tick = 200;
  c = checker_.check(command_, 101, out_);
  EXPECT_EQ(c.verdict, CommandVerdict::kRejected);
  EXPECT_NE(reason(c).find("future"), std::string::npos) << reason(c);
  command_.tick = 100;  // one tick late is within max_age
  EXPECT_TRUE(checker_.check(command_, 101, out_).ok());
}

TEST_F(CommandCheckTest, UnknownModeAndWrongSizeAreRejected) {
  command_.mode = 7;
  EXPECT_EQ(checker_.check(command_, 101, out_).verdict, CommandVerdict::kRejected);
  command_.mode = 0;
  command_.position.resize(5);
  EXPECT_EQ(checker_.check(command_, 101, out_).verdict, CommandVerdict::kRejected);
}

TEST(DeviceWatchdog, StandbyUntilTheFirstCommandThenHoldThenDamp) {
  lola::device::WatchdogConfig config;
  config.hold_after_s = 0.02;
  config.damp_after_s = 0.5;
  lola::device::DeviceWatchdog w(config, 0.001);
  using S = lola::device::WatchdogState;
  EXPECT_EQ(w.state(100000), S::kStandby);  // never commanded: holds its reset posture
  w.command_accepted(1000);
  EXPECT_EQ(w.state(1000), S::kCommanded);
  EXPECT_EQ(w.state(1019), S::kCommanded);
  EXPECT_EQ(w.state(1020), S::kHolding);
  EXPECT_EQ(w.state(1499), S::kHolding);
  EXPECT_EQ(w.state(1500), S::kDamping);
  w.command_accepted(1600);
  EXPECT_EQ(w.state(1601), S::kCommanded);
  w.reset();
  EXPECT_EQ(w.state(1601), S::kStandby);
}

}  // namespace
