// UdpEndpoint on loopback sockets: delivery, the peer check, and each injected fault with a
// fixed seed (drop, duplicate, reorder, corrupt, delay), counted as injected.
#include "lola/hardware_protocol/udp_endpoint.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <stdexcept>
#include <vector>

#include "lola/hardware_protocol/frames.hpp"

namespace lola::hardware_protocol {
namespace {

using namespace std::chrono_literals;

UdpAddress loopback(uint16_t port) { return UdpAddress{"127.0.0.1", port}; }

/// Two endpoints on ephemeral loopback ports, each the other's peer; `a` with the faults.
struct Pair {
  UdpEndpoint a, b;
  explicit Pair(const UdpFaultConfig& faults = {}) {
    b.open(loopback(0), loopback(1));
    a.open(loopback(0), loopback(b.local_port()), faults);
    b.set_peer(loopback(a.local_port()));
  }
};

/// Everything `to` can read within `quiet` of silence: the first byte of each datagram.
std::vector<int> drain(UdpEndpoint& to, std::chrono::milliseconds quiet = 30ms,
                       std::vector<bool>* foreign = nullptr) {
  std::vector<int> got;
  std::array<uint8_t, 2048> buf{};
  while (to.wait_readable(quiet)) {
    bool f = false;
    long n;
    while ((n = to.receive(buf.data(), buf.size(), &f)) >= 0) {
      got.push_back(buf[0]);
      if (foreign) foreign->push_back(f);
    }
  }
  return got;
}

void send_numbered(UdpEndpoint& from, int count) {
  std::array<uint8_t, 64> d{};
  for (int i = 0; i < count; ++i) {
    d[0] = static_cast<uint8_t>(i);
    ASSERT_TRUE(from.send(d.data(), d.size()));
  }
}

TEST(UdpAddress, Parses) {
  EXPECT_EQ(parse_udp_address("udp://127.0.0.1:47800").port, 47800);
  EXPECT_EQ(parse_udp_address("10.0.0.2:1").host, "10.0.0.2");
  EXPECT_EQ(parse_udp_address("localhost:5").port, 5);
  EXPECT_THROW(parse_udp_address("127.0.0.1"), std::invalid_argument);
  EXPECT_THROW(parse_udp_address("udp://127.0.0.1:70000"), std::invalid_argument);
  EXPECT_THROW(parse_udp_address("robot.lan:47800"), std::invalid_argument);
  EXPECT_THROW(parse_udp_address("1.2.3.4:x"), std::invalid_argument);
}

TEST(UdpEndpoint, DeliversInOrderFromThePeer) {
  Pair p;
  send_numbered(p.a, 100);
  std::vector<bool> foreign;
  const std::vector<int> got = drain(p.b, 30ms, &foreign);
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
  for (bool f : foreign) EXPECT_FALSE(f);
  EXPECT_EQ(p.a.counters().sent, 100u);
  EXPECT_EQ(p.b.counters().received, 100u);
}

TEST(UdpEndpoint, FlagsDatagramsFromAnotherAddress) {
  Pair p;
  UdpEndpoint stranger;
  stranger.open(loopback(0), loopback(p.b.local_port()));
  send_numbered(stranger, 3);
  std::vector<bool> foreign;
  EXPECT_EQ(drain(p.b, 30ms, &foreign).size(), 3u);
  for (bool f : foreign) EXPECT_TRUE(f);
  EXPECT_EQ(p.b.counters().foreign, 3u);
}

TEST(UdpEndpoint, BindFailureNamesTheAddress) {
  UdpEndpoint a, b;
  a.open(loopback(0), loopback(1));
  try {
    b.open(loopback(a.local_port()), loopback(1));
    FAIL() << "bound the same port twice";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(a.local_port())), std::string::npos);
  }
}

TEST(UdpEndpoint, OversizedOrClosedSendsFail) {
  Pair p;
  std::vector<uint8_t> big(UdpEndpoint::kMaxDatagram + 1, 0);
  EXPECT_FALSE(p.a.send(big.data(), big.size()));
  UdpEndpoint closed;
  EXPECT_FALSE(closed.send(big.data(), 10));
  bool f = false;
  EXPECT_EQ(closed.receive(big.data(), big.size(), &f), -1);
}

TEST(UdpEndpoint, DropsTheInjectedFractionRepeatably) {
  UdpFaultConfig faults;
  faults.drop = 0.3;
  faults.seed = 7;
  Pair p(faults);
  send_numbered(p.a, 200);
  const std::vector<int> got = drain(p.b);
  EXPECT_EQ(got.size() + p.a.counters().dropped, 200u);
  EXPECT_GT(p.a.counters().dropped, 40u);
  EXPECT_LT(p.a.counters().dropped, 80u);
  Pair q(faults);  // the same seed drops the same datagrams
  send_numbered(q.a, 200);
  EXPECT_EQ(drain(q.b), got);
}

TEST(UdpEndpoint, DuplicatesSendTwice) {
  UdpFaultConfig faults;
  faults.duplicate = 1.0;
  Pair p(faults);
  send_numbered(p.a, 5);
  EXPECT_EQ(drain(p.b), (std::vector<int>{0, 0, 1, 1, 2, 2, 3, 3, 4, 4}));
  EXPECT_EQ(p.a.counters().duplicated, 5u);
}

TEST(UdpEndpoint, ReorderSwapsWithTheNextAndReleasesALoneHeldDatagram) {
  UdpFaultConfig faults;
  faults.reorder = 1.0;
  faults.reorder_hold_ms = 5.0;
  Pair p(faults);
  send_numbered(p.a, 5);  // 0 held, 1 then 0, 2 held, 3 then 2, 4 held ...
  const std::vector<int> first = drain(p.b, 1ms);
  EXPECT_EQ(first, (std::vector<int>{1, 0, 3, 2}));
  // ... until reorder_hold_ms passed (the sender's wait_readable / flush_due sends it).
  p.a.wait_readable(10ms);
  EXPECT_EQ(drain(p.b), (std::vector<int>{4}));
  EXPECT_EQ(p.a.counters().reordered, 3u);
}

TEST(UdpEndpoint, CorruptedFramesFailTheirCrc) {
  UdpFaultConfig faults;
  faults.corrupt = 1.0;
  faults.seed = 3;
  Pair p(faults);
  CommandFrame c;
  std::array<uint8_t, kMaxFrameSize> buf{};
  const std::size_t n = encode(c, buf.data(), buf.size());
  for (int i = 0; i < 50; ++i) ASSERT_TRUE(p.a.send(buf.data(), n));
  int refused = 0;
  std::array<uint8_t, 2048> in{};
  bool f = false;
  while (p.b.wait_readable(30ms)) {
    long got;
    while ((got = p.b.receive(in.data(), in.size(), &f)) >= 0) {
      CommandFrame out;
      if (decode(in.data(), static_cast<std::size_t>(got), out) != DecodeResult::kOk) ++refused;
    }
  }
  EXPECT_EQ(refused, 50);
  EXPECT_EQ(p.a.counters().corrupted, 50u);
}

TEST(UdpEndpoint, DelayHoldsDatagramsBackForTheConfiguredTime) {
  UdpFaultConfig faults;
  faults.delay_ms = 20.0;
  Pair p(faults);
  const auto start = std::chrono::steady_clock::now();
  send_numbered(p.a, 3);
  EXPECT_FALSE(p.b.wait_readable(5ms));  // nothing yet
  p.a.wait_readable(25ms);                // the sender's loop sends them when due
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(drain(p.b), (std::vector<int>{0, 1, 2}));
  EXPECT_GE(elapsed, 20ms);
  EXPECT_EQ(p.a.counters().delayed, 3u);
}

}  // namespace
}  // namespace lola::hardware_protocol
