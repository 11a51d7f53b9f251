// Encoding, decoding, sequence tracking, the link rules and the UDP endpoint (faults on)
// allocate nothing per frame (lola_test_allocation_counter
// replaces malloc & co. in this executable).
#include <gtest/gtest.h>

#include <array>

#include "lola/hardware_protocol/frames.hpp"
#include "lola/hardware_protocol/link.hpp"
#include "lola/hardware_protocol/sequence_tracker.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"
#include "lola/test/allocation_counter.hpp"
#include "test_frames.hpp"

namespace lola::hardware_protocol {
namespace {

TEST(NoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(NoAllocation, EncodeDecodeAndTrack) {
  const StateFrame state = test::sample_state();
  const CommandFrame command = test::sample_command();
  std::array<uint8_t, kMaxFrameSize> buffer{};
  StateFrame state_out;
  CommandFrame command_out;
  SequenceTracker tracker;
  int ok = 0;

  lola::test::AllocationCounter counter;
  for (uint32_t i = 0; i < 1000; ++i) {
    const std::size_t n = encode(state, buffer.data(), buffer.size());
    ok += decode(buffer.data(), n, state_out) == DecodeResult::kOk;
    ok += decode(buffer.data(), n - 1, state_out) == DecodeResult::kWrongLength;
    const std::size_t m = encode(command, buffer.data(), buffer.size());
    ok += decode(buffer.data(), m, command_out) == DecodeResult::kOk;
    ok += accepted(tracker.observe(7, i).kind);
  }
  const long allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(ok, 4000);
}


TEST(NoAllocation, LinkRulesAndUdpEndpointPerDatagram) {
  UdpFaultConfig faults;
  faults.drop = 0.1;
  faults.duplicate = 0.1;
  faults.reorder = 0.1;
  faults.corrupt = 0.1;
  faults.delay_ms = 0.2;
  UdpEndpoint robot_side, bridge_side;
  robot_side.open({"127.0.0.1", 0}, {"127.0.0.1", 1});
  bridge_side.open({"127.0.0.1", 0}, {"127.0.0.1", robot_side.local_port()}, faults);
  robot_side.set_peer({"127.0.0.1", bridge_side.local_port()});
  BridgeLink bridge({}, 0xABCDu);
  RobotLink robot;
  std::array<uint8_t, kMaxFrameSize> out{}, in{};
  CommandFrame command = test::sample_command();
  CommandFrame received;
  int handled = 0;

  lola::test::AllocationCounter counter;
  for (uint64_t k = 1; k <= 500; ++k) {
    robot.begin_tick(k);
    command.header.tick = k;
    const std::size_t n = bridge.encode_command(command, static_cast<int64_t>(k), out.data(),
                                                out.size());
    bridge_side.send(out.data(), n);
    robot_side.wait_readable(std::chrono::microseconds(300));
    bool foreign = false;
    long got;
    while ((got = robot_side.receive(in.data(), in.size(), &foreign)) >= 0) {
      ++handled;
      if (robot.receive(in.data(), static_cast<std::size_t>(got), foreign, k, received) ==
          CommandVerdict::kCandidate)
        robot.accept(received, k, 0);
    }
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(handled, 300);
}

}  // namespace
}  // namespace lola::hardware_protocol
