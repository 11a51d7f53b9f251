// lola_hal between a scripted device and a scripted controller, all over the bus: bad device
// samples are rejected with the reason on health and never published as sensors; bad
// commands are never forwarded; a silent controller makes the hal extrapolate, hold, damp.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "lola/bus/endpoints.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using lola::bus::WaitResult;

const lola::model::Robot& robot() {
  static const lola::model::Robot r = lola::model::load_robot(
      LOLA_SOURCE_DIR "/config/robot/lola.urdf", LOLA_SOURCE_DIR "/config/robot/lola.yaml");
  return r;
}

struct Rig {
  explicit Rig(int domain)
      : hal({{LOLA_HAL, "--domain", std::to_string(domain), "--lockstep"},
             {{"SKIP_DEFAULT_XML_FILE", "1"}}}),
        participant([&] {
          lola::bus::ParticipantOptions o;
          o.domain_id = domain;
          o.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
          o.name = "hal_bus_test";
          return o;
        }()),
        device_state(participant, lola::bus::topics::kDeviceState),
        joint_command(participant, lola::bus::topics::kJointCommand),
        sensors(participant, lola::bus::topics::kSensors, shutdown),
        device_command(participant, lola::bus::topics::kDeviceCommand, shutdown),
        health(participant, lola::bus::topics::kHealth, shutdown) {}

  lola_msgs::msg::DeviceState good_state(uint64_t tick) const {
    lola_msgs::msg::DeviceState s{};
    s.tick(tick);
    s.stamp_ns(static_cast<int64_t>(tick) * 1000000);
    const Eigen::VectorXd& q = robot().description.nominal_posture();
    for (int j = 0; j < 24; ++j)
      s.joint_position()[j] = q[j];
    const auto& imu = robot().model.frames()[robot().description.imu_frame];
    const Eigen::Quaterniond qi(imu.placement.rotation());
    s.imu_orientation() = {qi.w(), qi.x(), qi.y(), qi.z()};
    s.imu_linear_acceleration() = {0, 0, 9.81};
    for (int f = 0; f < 2; ++f)
      s.foot_wrench()[f].force() = {0, 0, 280};
    return s;
  }
  lola_msgs::msg::JointCommand command(uint64_t state_tick) const {
    lola_msgs::msg::JointCommand c{};
    c.tick(state_tick + 1);
    c.state_tick(state_tick);
    const Eigen::VectorXd& q = robot().description.nominal_posture();
    for (int j = 0; j < 24; ++j)
      c.position()[j] = q[j];
    return c;
  }
  /// The hal up, and its first sensors sample (of device tick 1) published.
  bool start() {
    if (!hal.wait_for_line(
            lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 20s))
      return false;
    if (!lola::bus::wait_until([&] {
          return joint_command.matched() > 0 && sensors.matched() > 0 && device_state.matched() > 0;
        }, 20s, shutdown))
      return false;
    // Each side sees the match at its own time: the first sample may go out before the hal's
    // reader is known to this writer. Repeat it (the hal republishes a repeated tick) until seen.
    lola_msgs::msg::SensorState first{};
    for (int attempt = 0; attempt < 100; ++attempt) {
      device_state.publish(good_state(1));
      if (sensors.wait_for_tick(1, 100ms, first) == WaitResult::kSample) return true;
    }
    return false;
  }
  /// The reasons of the hal's health reports seen within `duration`, while the device keeps
  /// publishing good samples from tick `next_tick` at about 1 kHz (a silent device would
  /// make the hal report stale data instead).
  std::set<std::string> health_reasons(std::chrono::milliseconds duration, uint64_t& next_tick) {
    std::set<std::string> reasons;
    const auto deadline = Clock::now() + duration;
    while (Clock::now() < deadline) {
      device_state.publish(good_state(next_tick++));
      std::this_thread::sleep_for(1ms);
      health.take_each([&](const lola_msgs::msg::Health& h) {
        if (h.component_name().to_string() == "lola_hal") reasons.insert(h.reason().to_string());
      });
    }
    return reasons;
  }

  lola::test::Process hal;
  lola::bus::ShutdownSignal shutdown;
  lola::bus::Participant participant;
  lola::bus::Writer<lola_msgs::msg::DeviceStatePubSubType> device_state;
  lola::bus::Writer<lola_msgs::msg::JointCommandPubSubType> joint_command;
  lola::bus::Reader<lola_msgs::msg::SensorStatePubSubType> sensors;
  lola::bus::Reader<lola_msgs::msg::JointCommandPubSubType> device_command;
  lola::bus::Reader<lola_msgs::msg::HealthPubSubType> health;
};

bool has_reason(const std::set<std::string>& reasons, const std::string& part) {
  for (const auto& r : reasons)
    if (r.find(part) != std::string::npos) return true;
  return false;
}

TEST(HalBus, BadDeviceSamplesAreRejectedWithAReasonAndNeverPublished) {
  Rig rig(140);
  ASSERT_TRUE(rig.start()) << rig.hal.transcript();
  lola_msgs::msg::SensorState s{};
  ASSERT_EQ(rig.sensors.wait_for_tick(1, 10s, s), WaitResult::kSample);
  uint64_t tick = 2;
  auto nan = rig.good_state(tick++);
  nan.joint_velocity()[7] = std::numeric_limits<double>::quiet_NaN();
  auto far = rig.good_state(tick++);
  far.joint_position()[3] = 9.0;
  auto stale = rig.good_state(1);  // tick 1 again
  auto spin = rig.good_state(tick++);
  spin.imu_angular_velocity()[0] = 500.0;
  for (const auto* bad : {&nan, &far, &stale, &spin})
    rig.device_state.publish(*bad);
  rig.device_state.publish(rig.good_state(tick));  // a good one after them
  ASSERT_EQ(rig.sensors.wait_for_tick(tick, 10s, s), WaitResult::kSample);
  EXPECT_EQ(s.tick(), tick) << "only the good sample was published";
  EXPECT_TRUE(std::isfinite(s.joint_velocity()[7]));
  rig.sensors.take_each([&](const lola_msgs::msg::SensorState& m) {
    ADD_FAILURE() << "sensors published for tick " << m.tick();
  });
  ++tick;
  const auto reasons = rig.health_reasons(1500ms, tick);
  EXPECT_TRUE(has_reason(reasons, "rejected device/state"))
      << "health reasons seen: " << reasons.size();
}

TEST(HalBus, BadCommandsAreNeverForwarded) {
  Rig rig(141);
  ASSERT_TRUE(rig.start()) << rig.hal.transcript();
  ASSERT_TRUE(
      lola::bus::wait_until([&] { return rig.device_command.matched() > 0; }, 10s, rig.shutdown));
  auto good = rig.command(1);
  rig.joint_command.publish(good);
  lola_msgs::msg::JointCommand forwarded{};
  ASSERT_EQ(rig.device_command.wait_for_tick(2, 10s, forwarded), WaitResult::kSample);
  auto nan = rig.command(1);
  nan.position()[0] = std::numeric_limits<double>::quiet_NaN();
  auto far = rig.command(1);
  far.position()[0] = 10.0;
  auto future = rig.command(400);
  for (const auto* bad : {&nan, &far, &future})
    rig.joint_command.publish(*bad);
  std::this_thread::sleep_for(300ms);
  rig.device_command.take_each([&](const lola_msgs::msg::JointCommand& m) {
    EXPECT_TRUE(std::isfinite(m.position()[0]));
    EXPECT_LT(std::abs(m.position()[0]), 5.0);
    EXPECT_LT(m.tick(), 100u);
  });
  // Counted on health (its reason may be outranked there by the hold of the now silent
  // controller: health shows the most severe state).
  int64_t rejected = 0;
  const auto deadline = Clock::now() + 5s;
  while (rejected < 3 && Clock::now() < deadline) {
    rig.health.wait(50ms);
    rig.health.take_each([&](const lola_msgs::msg::Health& h) {
      if (h.component_name().to_string() != "lola_hal") return;
      for (const auto& counter : h.counters())
        if (counter.name().to_string() == "commands_rejected") rejected = counter.value();
    });
  }
  EXPECT_EQ(rejected, 3);
}

TEST(HalBus, SilentControllerMakesTheHalExtrapolateHoldThenDamp) {
  Rig rig(142);
  ASSERT_TRUE(rig.start()) << rig.hal.transcript();
  ASSERT_TRUE(
      lola::bus::wait_until([&] { return rig.device_command.matched() > 0; }, 10s, rig.shutdown));
  rig.joint_command.publish(rig.command(1));  // the controller's only command, for tick 2
  lola_msgs::msg::JointCommand c{};
  ASSERT_EQ(rig.device_command.wait_for_tick(2, 10s, c), WaitResult::kSample);
  // The device keeps ticking (2 s at 1 kHz, sent in bursts). At sample 2 the controller's
  // answer (the command for 3) may still come; from sample 3 on, the missing command for the
  // sample's own tick is a miss, and the hal answers every tick itself.
  std::set<uint8_t> modes;
  for (uint64_t tick = 2; tick <= 2000; ++tick) {
    rig.device_state.publish(rig.good_state(tick));
    if (tick >= 3 && tick <= 20) {  // one by one while it extrapolates: none may be missed
      ASSERT_EQ(rig.device_command.wait_for_tick(tick + 1, 10s, c), WaitResult::kSample) << tick;
      modes.insert(c.mode());
    } else if (tick % 50 == 0) {
      std::this_thread::sleep_for(5ms);
    }
    rig.device_command.take_each(
        [&](const lola_msgs::msg::JointCommand& m) { modes.insert(m.mode()); });
  }
  ASSERT_EQ(rig.device_command.wait_for_tick(2001, 10s, c), WaitResult::kSample);
  rig.device_command.take_each(
      [&](const lola_msgs::msg::JointCommand& m) { modes.insert(m.mode()); });
  modes.insert(c.mode());
  namespace mode = lola_msgs::msg::JointCommand_Constants;
  EXPECT_TRUE(modes.count(mode::MODE_POSITION)) << "extrapolated position commands first";
  EXPECT_TRUE(modes.count(mode::MODE_HOLD));
  EXPECT_EQ(c.mode(), mode::MODE_DAMP) << "after 1 s without a controller command";
}

}  // namespace
