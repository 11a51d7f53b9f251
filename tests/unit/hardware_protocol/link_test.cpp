// RobotLink (the robot's receive rules and command watchdog) and BridgeLink (the
// controller's counters, round-trip time and staleness), frame by frame, without sockets.
#include "lola/hardware_protocol/link.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace lola::hardware_protocol {
namespace {

constexpr uint32_t kControllerSession = 0xC0FFEE01u;
constexpr uint32_t kRobotSession = 0x0B0B0B0Bu;

std::vector<uint8_t> command_bytes(uint32_t session, uint32_t sequence, uint64_t tick) {
  CommandFrame c;
  c.header = {session, sequence, tick, static_cast<int64_t>(tick) * 1'000'000};
  c.state_tick = tick - 1;
  c.mode = CommandMode::kPosition;
  c.position.fill(0.1);
  std::vector<uint8_t> out(kCommandFrameSize);
  EXPECT_EQ(encode(c, out.data(), out.size()), kCommandFrameSize);
  return out;
}

std::vector<uint8_t> state_bytes(uint32_t sequence, uint64_t tick, uint32_t echo_session = 0,
                                 uint32_t echo_sequence = 0, uint32_t echo_delay_ns = 0) {
  StateFrame s;
  s.header = {kRobotSession, sequence, tick, static_cast<int64_t>(tick) * 1'000'000};
  s.command_echo_session = echo_session;
  s.command_echo_sequence = echo_sequence;
  s.command_echo_delay_ns = echo_delay_ns;
  s.link.commands_accepted = 7;
  s.commands_missed = 3;
  std::vector<uint8_t> out(kStateFrameSize);
  EXPECT_EQ(encode(s, out.data(), out.size()), kStateFrameSize);
  return out;
}

/// Feeds one command datagram to the robot at tick `now` and accepts it if it is a candidate.
CommandVerdict offer(RobotLink& robot, const std::vector<uint8_t>& bytes, uint64_t now,
                     bool foreign = false) {
  CommandFrame c;
  const CommandVerdict v = robot.receive(bytes.data(), bytes.size(), foreign, now, c);
  if (v == CommandVerdict::kCandidate) robot.accept(c, now, static_cast<int64_t>(now) * 1'000'000);
  return v;
}

TEST(RobotLink, StandbyUntilTheFirstCommandThenCommanded) {
  RobotLink robot;
  EXPECT_EQ(robot.begin_tick(0), RobotMode::kStandby);
  EXPECT_EQ(robot.begin_tick(100), RobotMode::kStandby);
  EXPECT_EQ(robot.commands_missed(), 0u);  // no miss before the first command
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 5, 101), 100), CommandVerdict::kCandidate);
  EXPECT_TRUE(robot.has_command());
  EXPECT_EQ(robot.begin_tick(101), RobotMode::kCommanded);
  EXPECT_EQ(robot.counters().commands_accepted, 1u);
  EXPECT_EQ(robot.commands_missed(), 0u);
}

TEST(RobotLink, WatchdogHoldsThenDampsAndTheNextCommandResumes) {
  RobotLinkConfig config;
  config.hold_after_ticks = 20;
  config.damp_after_ticks = 500;
  RobotLink robot(config);
  offer(robot, command_bytes(kControllerSession, 1, 11), 10);
  EXPECT_EQ(robot.begin_tick(11), RobotMode::kCommanded);
  // Silence: commanded up to 19 ticks after the acceptance, holding from 20, damping from 500.
  for (uint64_t t = 12; t < 30; ++t) {
    const RobotMode m = robot.begin_tick(t);
    EXPECT_EQ(m, t - 10 >= 20 ? RobotMode::kHolding : RobotMode::kCommanded) << t;
  }
  EXPECT_EQ(robot.mode(10 + 499), RobotMode::kHolding);
  EXPECT_EQ(robot.mode(10 + 500), RobotMode::kDamping);
  EXPECT_EQ(robot.commands_missed(), 18u);  // ticks 12..29 had no command for them
  // The next accepted command resumes position control.
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 2, 601), 600), CommandVerdict::kCandidate);
  EXPECT_EQ(robot.begin_tick(601), RobotMode::kCommanded);
}

TEST(RobotLink, DroppedFramesNeverReArmTheWatchdog) {
  RobotLink robot;
  offer(robot, command_bytes(kControllerSession, 10, 1), 0);
  // Duplicate, reordered, corrupted, wrong version, foreign, late: none of them is accepted.
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 10, 1), 15), CommandVerdict::kDuplicate);
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 9, 1), 15), CommandVerdict::kReordered);
  auto bad = command_bytes(kControllerSession, 11, 16);
  bad[100] ^= 0x01;
  EXPECT_EQ(offer(robot, bad, 15), CommandVerdict::kCorrupted);
  auto v2 = command_bytes(kControllerSession, 12, 16);
  v2[4] = 2;
  EXPECT_EQ(offer(robot, v2, 15), CommandVerdict::kWrongVersion);
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 13, 16), 15, true),
            CommandVerdict::kCorrupted);
  EXPECT_EQ(robot.mode(20), RobotMode::kHolding);  // 20 ticks after the only acceptance
  const LinkCounters& c = robot.counters();
  EXPECT_EQ(c.commands_accepted, 1u);
  EXPECT_EQ(c.commands_duplicated, 1u);
  EXPECT_EQ(c.commands_reordered, 1u);
  EXPECT_EQ(c.commands_corrupted, 2u);
  EXPECT_EQ(c.commands_wrong_version, 1u);
}

TEST(RobotLink, LateAndTooEarlyTicks) {
  RobotLink robot;  // max_age 20, max_lead 2
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 1, 80), 100), CommandVerdict::kCandidate);
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 2, 79), 100), CommandVerdict::kLate);
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 3, 102), 100), CommandVerdict::kCandidate);
  EXPECT_EQ(offer(robot, command_bytes(kControllerSession, 4, 103), 100), CommandVerdict::kTooEarly);
  EXPECT_EQ(robot.counters().commands_late, 1u);
  EXPECT_EQ(robot.counters().commands_rejected, 1u);
  robot.reject();  // a failed limit check
  EXPECT_EQ(robot.counters().commands_rejected, 2u);
}

TEST(RobotLink, LostCommandsAndTheEchoInTheStateFrame) {
  RobotLink robot;
  offer(robot, command_bytes(kControllerSession, 100, 1), 0);
  offer(robot, command_bytes(kControllerSession, 104, 2), 1);  // 101..103 lost
  EXPECT_EQ(robot.counters().commands_lost, 3u);
  StateFrame s;
  robot.fill(s, 1'000'000 + 250'000);
  EXPECT_EQ(s.command_echo_session, kControllerSession);
  EXPECT_EQ(s.command_echo_sequence, 104u);
  EXPECT_EQ(s.command_echo_delay_ns, 250'000u);  // arrival at tick 1 (1 ms) -> send
  EXPECT_EQ(s.link.commands_lost, 3u);
  EXPECT_EQ(s.link.commands_accepted, 2u);
  offer(robot, command_bytes(kControllerSession, 102, 2), 1);  // arrives after all
  EXPECT_EQ(robot.counters().commands_lost, 2u);
  EXPECT_EQ(robot.counters().commands_reordered, 1u);
}

TEST(RobotLink, ResetGoesBackToStandby) {
  RobotLink robot;
  offer(robot, command_bytes(kControllerSession, 1, 1), 0);
  robot.reset();
  EXPECT_EQ(robot.begin_tick(5), RobotMode::kStandby);
  StateFrame s;
  robot.fill(s, 0);
  EXPECT_EQ(s.command_echo_session, 0u);
}

TEST(BridgeLink, FreshFramesAndTheRobotCounters) {
  BridgeLink bridge({}, kControllerSession);
  EXPECT_TRUE(bridge.stale(0));
  StateFrame s;
  auto a = state_bytes(1, 10);
  EXPECT_EQ(bridge.receive(a.data(), a.size(), 1'000'000, s), StateVerdict::kFresh);
  EXPECT_EQ(s.header.tick, 10u);
  EXPECT_FALSE(bridge.stale(1'000'000 + 50'000'000));
  EXPECT_TRUE(bridge.stale(1'000'000 + 50'000'001));
  EXPECT_EQ(bridge.robot_counters().commands_accepted, 7u);
  EXPECT_EQ(bridge.robot_commands_missed(), 3u);
  EXPECT_EQ(bridge.newest_tick(), 10u);
}

TEST(BridgeLink, CountsEveryKindOfBadFrame) {
  BridgeLink bridge({}, kControllerSession);
  StateFrame s;
  int64_t t = 0;
  auto feed = [&](const std::vector<uint8_t>& b) {
    t += 1'000'000;
    return bridge.receive(b.data(), b.size(), t, s);
  };
  EXPECT_EQ(feed(state_bytes(1, 1)), StateVerdict::kFresh);
  EXPECT_EQ(feed(state_bytes(1, 1)), StateVerdict::kDuplicate);
  EXPECT_EQ(feed(state_bytes(4, 4)), StateVerdict::kFresh);  // 2, 3 lost
  EXPECT_EQ(feed(state_bytes(2, 2)), StateVerdict::kReordered);  // 2 fills its gap
  auto crc = state_bytes(5, 5);
  crc[500] ^= 0x80;
  EXPECT_EQ(feed(crc), StateVerdict::kCorrupted);
  auto v = state_bytes(6, 6);
  v[4] = 9;
  EXPECT_EQ(feed(v), StateVerdict::kWrongVersion);
  const std::vector<uint8_t> shorty(10, 0);
  EXPECT_EQ(feed(shorty), StateVerdict::kCorrupted);
  const BridgeCounters& c = bridge.counters();
  EXPECT_EQ(c.received, 7u);
  EXPECT_EQ(c.fresh, 2u);
  EXPECT_EQ(c.duplicated, 1u);
  EXPECT_EQ(c.reordered, 1u);
  EXPECT_EQ(c.lost, 1u);
  EXPECT_EQ(c.corrupted, 2u);
  EXPECT_EQ(c.wrong_version, 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(DecodeResult::kBadCrc)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(DecodeResult::kTooShort)], 1u);
  EXPECT_EQ(c.rejected[static_cast<int>(DecodeResult::kWrongVersion)], 1u);
}

TEST(BridgeLink, LateIsArrivalJitterBeyondTheDevicePacing) {
  BridgeLinkConfig config;
  config.late_after_ns = 2'000'000;
  BridgeLink bridge(config, kControllerSession);
  StateFrame s;
  auto f1 = state_bytes(1, 1), f2 = state_bytes(2, 2), f3 = state_bytes(3, 3);
  auto f4 = state_bytes(4, 4);
  bridge.receive(f1.data(), f1.size(), 10'000'000, s);
  bridge.receive(f2.data(), f2.size(), 12'900'000, s);  // 2.9 ms for a 1 ms tick: 1.9 ms late
  EXPECT_EQ(bridge.counters().late, 0u);
  bridge.receive(f3.data(), f3.size(), 16'000'000, s);  // 3.1 ms: 2.1 ms late
  EXPECT_EQ(bridge.counters().late, 1u);
  bridge.set_late_after_ns(0);  // lockstep: not counted
  bridge.receive(f4.data(), f4.size(), 99'000'000, s);
  EXPECT_EQ(bridge.counters().late, 1u);
}

TEST(BridgeLink, RoundTripFromTheCommandEchoMeasuredOncePerCommand) {
  BridgeLink bridge({}, kControllerSession, 1000);
  std::array<uint8_t, kMaxFrameSize> buf{};
  CommandFrame c;
  c.header.tick = 2;
  ASSERT_EQ(bridge.encode_command(c, 5'000'000, buf.data(), buf.size()), kCommandFrameSize);
  EXPECT_EQ(c.header.session, kControllerSession);
  EXPECT_EQ(c.header.sequence, 1000u);
  EXPECT_EQ(bridge.encode_command(c, 5'000'000, buf.data(), 10), 0u);  // too small
  // Sent at 5 ms; the state echoing it arrives at 5.9 ms after the robot held it 0.5 ms.
  StateFrame s;
  auto a = state_bytes(1, 2, kControllerSession, 1000, 500'000);
  bridge.receive(a.data(), a.size(), 5'900'000, s);
  EXPECT_EQ(bridge.counters().rtt_samples, 1u);
  EXPECT_EQ(bridge.counters().rtt_last_ns, 400'000);
  auto again = state_bytes(2, 3, kControllerSession, 1000, 1'500'000);
  bridge.receive(again.data(), again.size(), 6'900'000, s);
  EXPECT_EQ(bridge.counters().rtt_samples, 1u);  // echoed again: not measured again
  auto other = state_bytes(3, 4, 0x1234u, 1001, 0);  // another controller's session
  bridge.receive(other.data(), other.size(), 7'000'000, s);
  EXPECT_EQ(bridge.counters().rtt_samples, 1u);
  ASSERT_EQ(bridge.encode_command(c, 8'000'000, buf.data(), buf.size()), kCommandFrameSize);
  auto b = state_bytes(4, 5, kControllerSession, 1001, 100'000);
  bridge.receive(b.data(), b.size(), 8'300'000, s);
  EXPECT_EQ(bridge.counters().rtt_samples, 2u);
  EXPECT_EQ(bridge.counters().rtt_last_ns, 200'000);
  EXPECT_EQ(bridge.counters().rtt_min_ns, 200'000);
  EXPECT_EQ(bridge.counters().rtt_max_ns, 400'000);
  EXPECT_EQ(bridge.counters().commands_sent, 2u);
}

TEST(Link, RobotAndBridgeThroughALossyChannelAgreeOnTheCounts) {
  // The bridge sends 5000 commands; 2 % are dropped, 1 % duplicated, 0.5 % corrupted. The
  // robot's counters must match what the channel did (fixed seed).
  BridgeLink bridge({}, kControllerSession, 0xFFFFF000u);  // across the wraparound
  RobotLink robot;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::array<uint8_t, kMaxFrameSize> buf{};
  uint32_t dropped = 0, duplicated = 0, corrupted = 0, delivered = 0;
  for (uint64_t k = 1; k <= 5000; ++k) {
    robot.begin_tick(k);
    CommandFrame c;
    c.header.tick = k + 1;
    c.state_tick = k;
    c.mode = CommandMode::kPosition;
    const std::size_t n = bridge.encode_command(c, static_cast<int64_t>(k), buf.data(), buf.size());
    const double x = u(rng);
    CommandFrame got;
    if (x < 0.02) {
      ++dropped;
      continue;
    }
    if (x < 0.025) {
      ++corrupted;
      buf[static_cast<std::size_t>(u(rng) * static_cast<double>(n - 1))] ^= 0x10;
      EXPECT_EQ(robot.receive(buf.data(), n, false, k, got), CommandVerdict::kCorrupted);
      continue;
    }
    ++delivered;
    ASSERT_EQ(robot.receive(buf.data(), n, false, k, got), CommandVerdict::kCandidate);
    robot.accept(got, k, 0);
    if (x < 0.035) {
      ++duplicated;
      EXPECT_EQ(robot.receive(buf.data(), n, false, k, got), CommandVerdict::kDuplicate);
    }
  }
  const LinkCounters& c = robot.counters();
  EXPECT_EQ(c.commands_accepted, delivered);
  EXPECT_EQ(c.commands_duplicated, duplicated);
  EXPECT_EQ(c.commands_corrupted, corrupted);
  // Lost: every command that never arrived, except trailing ones nothing came after.
  EXPECT_NEAR(static_cast<double>(c.commands_lost), dropped + corrupted, 3.0);
  EXPECT_GT(dropped, 50u);
  EXPECT_GT(corrupted, 10u);
  EXPECT_GT(duplicated, 20u);
}

}  // namespace
}  // namespace lola::hardware_protocol
