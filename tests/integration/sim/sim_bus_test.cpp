// lola_sim as a device on the bus, seen from a process that only speaks the bus (it links
// the bus and the robot description, not the simulator): device/state at 1 kHz, commands
// move the joints, bad commands are rejected and counted, lockstep is deterministic, the
// watchdog holds then damps, and the sim_stand graph stands under compose.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/test/files.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/SimControlPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using lola::bus::WaitResult;
using State = lola_msgs::msg::DeviceState;
using Command = lola_msgs::msg::JointCommand;
using Clock = std::chrono::steady_clock;

const lola::model::Robot& robot() {
  static const lola::model::Robot r = lola::model::load_robot(
      LOLA_SOURCE_DIR "/config/robot/lola.urdf", LOLA_SOURCE_DIR "/config/robot/lola.yaml");
  return r;
}

/// A light joint whose motion does not disturb the stance: the first arm or head joint.
int light_joint() {
  const auto& joints = robot().model.joints();
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    const std::string& n = joints[j].name;
    if (n.find("elbow") != std::string::npos || n.find("head") != std::string::npos) return j;
  }
  return static_cast<int>(joints.size()) - 1;
}

/// The test's side of the bus: a controller (commands) and a monitor (state, truth, health).
struct BusClient {
  explicit BusClient(int domain)
      : participant([&] {
          lola::bus::ParticipantOptions o;
          o.domain_id = domain;
          o.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
          o.name = "sim_bus_test";
          return o;
        }()),
        state(participant, lola::bus::topics::kDeviceState, shutdown),
        truth(participant, lola::bus::topics::kTruth, shutdown),
        health(participant, lola::bus::topics::kHealth, shutdown),
        command(participant, lola::bus::topics::kDeviceCommand) {}

  bool matched() {
    return lola::bus::wait_until([&] { return state.matched() > 0 && command.matched() > 0; }, 20s,
                                 shutdown);
  }
  /// A command answering state `k`, holding the nominal posture with `offset` on one joint.
  Command make_command(uint64_t k, int joint = -1, double offset = 0.0) {
    Command c{};
    c.tick(k + 1);
    c.state_tick(k);
    c.sequence_number(static_cast<uint32_t>(k));
    c.mode(lola_msgs::msg::JointCommand_Constants::MODE_POSITION);
    const Eigen::VectorXd& q = robot().description.nominal_posture();
    for (int j = 0; j < 24; ++j)
      c.position()[j] = q[j];
    if (joint >= 0) c.position()[joint] += offset;
    return c;
  }
  /// The next Health report of lola_sim (waits up to `timeout` for one).
  lola_msgs::msg::Health sim_health(std::chrono::milliseconds timeout) {
    last_health = lola_msgs::msg::Health{};
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      health.wait(50ms);
      health.take_each([&](const lola_msgs::msg::Health& h) {
        if (h.component_name().to_string() == "lola_sim") last_health = h;
      });
      if (!last_health.component_name().to_string().empty()) break;
    }
    return last_health;
  }
  static int64_t counter(const lola_msgs::msg::Health& h, const std::string& name) {
    for (const auto& c : h.counters())
      if (c.name().to_string() == name) return c.value();
    return 0;
  }

  lola::bus::ShutdownSignal shutdown;
  lola::bus::Participant participant;
  lola::bus::Reader<lola_msgs::msg::DeviceStatePubSubType> state;
  lola::bus::Reader<lola_msgs::msg::GroundTruthPubSubType> truth;
  lola::bus::Reader<lola_msgs::msg::HealthPubSubType> health;
  lola::bus::Writer<lola_msgs::msg::JointCommandPubSubType> command;
  lola_msgs::msg::Health last_health{};
};

lola::test::Process start_sim(int domain, const std::string& mode, const std::string& seed = "1") {
  return lola::test::Process({{LOLA_SIM, "--domain", std::to_string(domain), mode, "--seed", seed},
                              {{"SKIP_DEFAULT_XML_FILE", "1"}}});
}

bool wait_ready(lola::test::Process& p) {
  return p
      .wait_for_line(
          lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 30s)
      .has_value();
}

TEST(SimBus, StreamsStateAtOneKilohertzAndCommandsMoveTheJoints) {
  constexpr int kDomain = 130;
  auto sim = start_sim(kDomain, "--realtime");
  BusClient bus(kDomain);
  ASSERT_TRUE(wait_ready(sim)) << sim.transcript();
  ASSERT_TRUE(bus.matched());
  State s{};
  ASSERT_EQ(bus.state.wait_for_tick(1, 10s, s), WaitResult::kSample);

  // Rate: ticks advanced over 2 s of wall time.
  const uint64_t first_tick = s.tick();
  const auto start = Clock::now();
  while (Clock::now() - start < 2s) {
    bus.state.wait(100ms);
    bus.state.latest(s);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double rate_hz = static_cast<double>(s.tick() - first_tick) / seconds;
  EXPECT_GT(rate_hz, 900.0);  // 1 kHz paced; margin for a loaded 2-core machine
  EXPECT_LT(rate_hz, 1100.0);

  // Commands: one light joint 0.2 rad off the nominal posture, answering every state.
  const int j = light_joint();
  const double target = robot().description.nominal_posture()[j] + 0.2;
  const auto move_start = Clock::now();
  while (Clock::now() - move_start < 1500ms) {
    if (bus.state.wait(50ms) == WaitResult::kShutdown) break;
    bus.state.take_each([&](const State& st) {
      s = st;
      bus.command.publish(bus.make_command(st.tick(), j, 0.2));
    });
  }
  EXPECT_NEAR(s.joint_position()[j], target, 0.02) << robot().model.joints()[j].name;
  const auto h = bus.sim_health(2s);
  EXPECT_GT(BusClient::counter(h, "commands_accepted"), 500);
  EXPECT_EQ(BusClient::counter(h, "commands_rejected"), 0);
}

TEST(SimBus, BadCommandsAreRejectedCountedAndNeverReachTheJoints) {
  constexpr int kDomain = 131;
  auto sim = start_sim(kDomain, "--realtime");
  BusClient bus(kDomain);
  ASSERT_TRUE(wait_ready(sim)) << sim.transcript();
  ASSERT_TRUE(bus.matched());
  State s{};
  ASSERT_EQ(bus.state.wait_for_tick(10, 10s, s), WaitResult::kSample);
  const int j = light_joint();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int sent_bad = 0;
  const auto start = Clock::now();
  uint64_t k = 0;
  while (Clock::now() - start < 1s) {
    bus.state.wait(50ms);
    bus.state.take_each([&](const State& st) {
      k = st.tick();
      Command c = bus.make_command(k);
      switch (k % 6) {
        case 0:
          c.position()[j] = nan;
          break;  // not finite
        case 1:
          c.position()[j] += 3.0;
          break;  // far outside the range
        case 2:
          c.tick(k > 1000 ? k - 1000 : 0);
          break;  // stale
        case 3:
          c.tick(k + 500);
          break;  // from the future
        case 4:
          c.mode(9);
          break;  // no such mode
        default:
          break;  // a good one
      }
      if (k % 6 != 5) ++sent_bad;
      bus.command.publish(c);
    });
    ASSERT_TRUE(bus.state.latest(s));
    ASSERT_TRUE(std::isfinite(s.joint_position()[j]));
    ASSERT_LT(std::abs(s.joint_position()[j] - robot().description.nominal_posture()[j]), 0.1)
        << "a rejected command moved the joint";
  }
  ASSERT_GT(sent_bad, 100);
  // Health reports at 10 Hz: let the last counts arrive. The realtime reader keeps only the
  // newest command, so two commands in one tick count once: most, not all, are counted.
  std::this_thread::sleep_for(300ms);
  bus.health.take_each([](const lola_msgs::msg::Health&) {});  // reports from before
  const auto h = bus.sim_health(2s);
  EXPECT_GE(BusClient::counter(h, "commands_rejected"), sent_bad * 3 / 4);
  EXPECT_GT(BusClient::counter(h, "commands_accepted"), 0);
  // The simulation kept running.
  State later{};
  EXPECT_EQ(bus.state.wait_for_tick(k + 100, 5s, later), WaitResult::kSample);
}

TEST(SimBus, WithoutCommandsTheDrivesHoldThenDamp) {
  constexpr int kDomain = 132;
  auto sim = start_sim(kDomain, "--realtime");
  BusClient bus(kDomain);
  ASSERT_TRUE(wait_ready(sim)) << sim.transcript();
  ASSERT_TRUE(bus.matched());
  State s{};
  ASSERT_EQ(bus.state.wait_for_tick(10, 10s, s), WaitResult::kSample);
  namespace st = lola_msgs::msg::DeviceState_Constants;
  EXPECT_EQ(s.device_status() & (st::STATUS_HOLDING | st::STATUS_DAMPING), 0u)
      << "standby holds, unflagged";
  // 200 ms of commands arm the watchdog; then silence.
  const auto start = Clock::now();
  while (Clock::now() - start < 200ms) {
    bus.state.wait(50ms);
    bus.state.take_each([&](const State& x) { bus.command.publish(bus.make_command(x.tick())); });
  }
  bool held = false, damped = false;
  const auto silent = Clock::now();
  while (Clock::now() - silent < 3s && !damped) {
    bus.state.wait(50ms);
    bus.state.take_each([&](const State& x) {
      held = held || (x.device_status() & st::STATUS_HOLDING);
      damped = damped || (x.device_status() & st::STATUS_DAMPING);
    });
  }
  EXPECT_TRUE(held);
  EXPECT_TRUE(damped);
}

TEST(SimBus, SimControlPausesResumesAndResets) {
  constexpr int kDomain = 143;
  auto sim = start_sim(kDomain, "--realtime");
  BusClient bus(kDomain);
  lola::bus::Writer<lola_msgs::msg::SimControlPubSubType> control(bus.participant,
                                                                  lola::bus::topics::kSimControl);
  ASSERT_TRUE(wait_ready(sim)) << sim.transcript();
  ASSERT_TRUE(bus.matched());
  ASSERT_TRUE(lola::bus::wait_until([&] { return control.matched() > 0; }, 20s, bus.shutdown));
  State s{};
  ASSERT_EQ(bus.state.wait_for_tick(300, 10s, s), WaitResult::kSample);
  uint32_t sequence = 0;
  auto send = [&](uint8_t command) {
    lola_msgs::msg::SimControl c{};
    c.sequence_number(++sequence);
    c.command(command);
    control.publish(c);
  };
  namespace sc = lola_msgs::msg::SimControl_Constants;
  send(sc::PAUSE);
  std::this_thread::sleep_for(200ms);  // the pause takes effect
  ASSERT_TRUE(bus.state.latest(s));
  const uint64_t paused_at = s.tick();
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(bus.state.latest(s));
  EXPECT_EQ(s.tick(), paused_at) << "ticks advanced while paused";
  send(sc::RUN);
  EXPECT_EQ(bus.state.wait_for_tick(paused_at + 100, 5s, s), WaitResult::kSample)
      << "no ticks after RUN";
  send(sc::RESET);
  // Back to tick 0 in the nominal posture: a tick far below the one before.
  bool reset_seen = false;
  const auto deadline = Clock::now() + 5s;
  while (!reset_seen && Clock::now() < deadline) {
    bus.state.wait(50ms);
    bus.state.take_each(
        [&](const State& x) { reset_seen = reset_seen || x.tick() + 50 < paused_at; });
  }
  EXPECT_TRUE(reset_seen) << "no tick near 0 after RESET";
  const auto status = [&] {
    send(sc::SHUTDOWN);
    return sim.wait(10s);
  }();
  ASSERT_TRUE(status) << "still running after SHUTDOWN";
  EXPECT_TRUE(status->success()) << status->describe();
}

/// The device/state stream of one lockstep run driven by a scripted controller.
std::vector<State> lockstep_run(int domain, int ticks) {
  auto sim = start_sim(domain, "--lockstep", "7");
  BusClient bus(domain);
  EXPECT_TRUE(wait_ready(sim)) << sim.transcript();
  EXPECT_TRUE(bus.matched());
  std::vector<State> states;
  const int j = light_joint();
  State s{};
  for (int k = 0; k < ticks; ++k) {
    if (bus.state.wait_for_tick(static_cast<uint64_t>(k), 10s, s) != WaitResult::kSample) break;
    if (s.tick() != static_cast<uint64_t>(k))
      break;  // a lockstep timeout advanced it: not a clean run
    states.push_back(s);
    bus.command.publish(bus.make_command(s.tick(), j, 0.1 * std::sin(0.01 * k)));
  }
  return states;
}

TEST(SimBus, LockstepWithTheSameSeedGivesTheIdenticalStateStream) {
  constexpr int kTicks = 600;
  const auto a = lockstep_run(133, kTicks);
  const auto b = lockstep_run(134, kTicks);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(kTicks));
  ASSERT_EQ(b.size(), static_cast<std::size_t>(kTicks));
  for (int k = 0; k < kTicks; ++k) {
    ASSERT_EQ(a[k].joint_position(), b[k].joint_position()) << "tick " << k;
    ASSERT_EQ(a[k].joint_velocity(), b[k].joint_velocity()) << "tick " << k;
    ASSERT_EQ(a[k].imu_orientation(), b[k].imu_orientation()) << "tick " << k;
    ASSERT_EQ(a[k].imu_linear_acceleration(), b[k].imu_linear_acceleration()) << "tick " << k;
    ASSERT_EQ(a[k].foot_wrench()[0].force(), b[k].foot_wrench()[0].force()) << "tick " << k;
    ASSERT_EQ(a[k].stamp_ns(), b[k].stamp_ns()) << "tick " << k;
  }
  // The scripted joint really moved, so the comparison is not of two idle streams.
  const int j = light_joint();
  EXPECT_GT(std::abs(a.back().joint_position()[j] - a.front().joint_position()[j]), 0.01);
}

/// The state after tick 1 of a lockstep run started paused, given the commands for tick 1
/// (each an offset of the light joint, sent in order while paused) and nothing after.
State first_tick_after(int domain, const std::vector<double>& offsets_for_tick_1) {
  lola::test::TempDir dir("sim_bus_newest");
  const std::string config = dir.path() + "/sim.yaml";
  {
    std::string text = lola::test::read_file(LOLA_SOURCE_DIR "/config/lola_sim.yaml").value_or("");
    const std::string from = "start_paused: false", to = "start_paused: true";
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos);
    if (at != std::string::npos) text.replace(at, from.size(), to);
    std::ofstream(config) << text;
  }
  auto sim = lola::test::Process({{LOLA_SIM, "--config", config, "--domain", std::to_string(domain),
                                   "--lockstep", "--seed", "1"},
                                  {{"SKIP_DEFAULT_XML_FILE", "1"}}});
  BusClient bus(domain);
  lola::bus::Writer<lola_msgs::msg::SimControlPubSubType> control(bus.participant,
                                                                  lola::bus::topics::kSimControl);
  EXPECT_TRUE(wait_ready(sim)) << sim.transcript();
  EXPECT_TRUE(bus.matched());
  EXPECT_TRUE(lola::bus::wait_until([&] { return control.matched() > 0; }, 20s, bus.shutdown));
  State s{};
  EXPECT_EQ(bus.state.wait_for_tick(0, 10s, s), WaitResult::kSample);  // paused at tick 0
  const int j = light_joint();
  for (const double offset : offsets_for_tick_1)
    bus.command.publish(bus.make_command(0, j, offset));
  EXPECT_EQ(bus.command.dds()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  lola_msgs::msg::SimControl run{};
  run.sequence_number(1);
  run.command(lola_msgs::msg::SimControl_Constants::RUN);
  control.publish(run);
  EXPECT_EQ(bus.state.wait_for_tick(1, 10s, s), WaitResult::kSample);
  EXPECT_EQ(s.tick(), 1u);
  return s;
}

// Two commands for one tick (the hal's hold while no controller has answered, then the
// controller's): the device applies the newer one, on the DDS device topics as on the wire
// protocol, so both device paths run the same motion (tests/integration/hardware_bridge).
TEST(SimBus, InLockstepTheNewestCommandForATickIsApplied) {
  const State both = first_tick_after(145, {0.0, 0.3});
  const State newer_only = first_tick_after(146, {0.3});
  const State older_only = first_tick_after(147, {0.0});
  const int j = light_joint();
  EXPECT_EQ(both.joint_position(), newer_only.joint_position());
  EXPECT_EQ(both.joint_velocity(), newer_only.joint_velocity());
  EXPECT_NE(both.joint_velocity()[j], older_only.joint_velocity()[j])
      << "the two commands do not move joint " << j << " apart in one tick";
}

// A bad command after the good one for the same tick (a stray writer's) is refused on its own:
// the good one is applied, as if the bad one had not come.
TEST(SimBus, InLockstepABadCommandAfterAGoodOneDoesNotTakeItsTick) {
  const State good_then_bad =
      first_tick_after(148, {0.3, std::numeric_limits<double>::quiet_NaN()});
  const State good_only = first_tick_after(146, {0.3});
  EXPECT_EQ(good_then_bad.joint_position(), good_only.joint_position());
  EXPECT_EQ(good_then_bad.joint_velocity(), good_only.joint_velocity());
}

TEST(SimBus, SimStandGraphStandsUnderCompose) {
  constexpr int kDomain = 135;
  lola::test::TempDir runs("sim_stand");
  lola::test::Process compose({{LOLA_SOURCE_DIR "/deploy/compose", "up", "--graph", "sim_stand",
                                "--domain", std::to_string(kDomain), "--runs-dir", runs.path()},
                               {{"LOLA_COMPOSE_NO_BUILD", "1"}, {"LOLA_BIN_DIR", LOLA_BIN_DIR}}});
  BusClient bus(kDomain);
  lola_msgs::msg::GroundTruth t{};
  ASSERT_EQ(bus.truth.wait_for_tick(1000, 30s, t), WaitResult::kSample) << compose.transcript();
  const double z_settled = t.base_position()[2];
  ASSERT_EQ(bus.truth.wait_for_tick(3000, 10s, t), WaitResult::kSample) << compose.transcript();
  EXPECT_FALSE(t.fallen());
  EXPECT_NEAR(t.base_position()[2], z_settled, 0.001)
      << "the base sank or rose over 2 s of standing";
  ASSERT_TRUE(compose.send_signal(SIGINT));
  const auto status = compose.wait(20s);
  ASSERT_TRUE(status) << compose.transcript();
  EXPECT_TRUE(status->success()) << status->describe() << "\n" << compose.transcript();
}

}  // namespace
