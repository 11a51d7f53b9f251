// Typed endpoints: deadline counters, wait-for-tick, newest sample, keyed health.
#include "lola/bus/endpoints.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <string>
#include <thread>

#include "bus_test_util.hpp"
#include "lola/bus/node.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using lola::bus::Reader;
using lola::bus::ShutdownSignal;
using lola::bus::WaitResult;
using lola::bus::Writer;
using StateType = lola_msgs::msg::DeviceStatePubSubType;
using State = lola_msgs::msg::DeviceState;
namespace topics = lola::bus::topics;
using Clock = std::chrono::steady_clock;

bool matched(const Writer<StateType>& w, const Reader<StateType>& r) {
  ShutdownSignal never;
  return lola::bus::wait_until([&] { return w.matched() > 0 && r.matched() > 0; }, 10s, never);
}

TEST(Endpoints, DeadlineMissIsCountedWhenThePublisherStops) {
  auto p = lola::bus::test::make_participant(110);
  ShutdownSignal shutdown;
  Writer<StateType> writer(*p, topics::kDeviceState);
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  ASSERT_TRUE(matched(writer, reader));
  State s{};
  for (uint64_t tick = 0; tick < 100; ++tick) {
    s.tick(tick);
    ASSERT_TRUE(writer.publish(s));
    reader.take_each([](const State&) {});
    std::this_thread::sleep_for(1ms);
  }
  const uint64_t reader_before = reader.counters().deadline_missed.load();
  const uint64_t writer_before = writer.counters().deadline_missed.load();
  // 200 ms without a sample is 40 periods of the 5 ms deadline; ask for a few only.
  std::this_thread::sleep_for(200ms);
  EXPECT_GE(reader.counters().deadline_missed.load(), reader_before + 5);
  EXPECT_GE(writer.counters().deadline_missed.load(), writer_before + 5);
}

TEST(Endpoints, WaitForTickTimesOutCleanlyWithoutPublisher) {
  auto p = lola::bus::test::make_participant(111);
  ShutdownSignal shutdown;
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  State out{};
  const auto start = Clock::now();
  EXPECT_EQ(reader.wait_for_tick(5, 150ms, out), WaitResult::kTimeout);
  const auto elapsed = Clock::now() - start;
  EXPECT_GE(elapsed, 150ms);
  EXPECT_LT(elapsed, 2s);  // bounded: a loaded CI machine, not a hang
}

TEST(Endpoints, WaitForTickReturnsTheRequestedTickNotAnOlderOne) {
  auto p = lola::bus::test::make_participant(112);
  ShutdownSignal shutdown;
  Writer<StateType> writer(*p, topics::kDeviceState);
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  ASSERT_TRUE(matched(writer, reader));
  State s{};
  for (uint64_t tick = 0; tick < 4; ++tick) {
    s.tick(tick);
    writer.publish(s);
  }
  State out{};
  EXPECT_EQ(reader.wait_for_tick(5, 200ms, out), WaitResult::kTimeout);  // only 0..3 so far
  std::thread later([&] {
    std::this_thread::sleep_for(50ms);
    State five{};
    five.tick(5);
    five.joint_position()[3] = 1.25;
    writer.publish(five);
  });
  EXPECT_EQ(reader.wait_for_tick(5, 5s, out), WaitResult::kSample);
  later.join();
  EXPECT_EQ(out.tick(), 5u);
  EXPECT_DOUBLE_EQ(out.joint_position()[3], 1.25);
}

TEST(Endpoints, ShutdownWakesABlockedWait) {
  auto p = lola::bus::test::make_participant(113);
  ShutdownSignal shutdown;
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  std::thread stopper([&] {
    std::this_thread::sleep_for(100ms);
    shutdown.request();
  });
  State out{};
  const auto start = Clock::now();
  EXPECT_EQ(reader.wait_for_tick(1, 30s, out), WaitResult::kShutdown);
  EXPECT_LT(Clock::now() - start, 5s);
  stopper.join();
  // Once requested, every later wait returns at once.
  EXPECT_EQ(reader.wait(10s), WaitResult::kShutdown);
}

TEST(Endpoints, LatestIsTheNewestSample) {
  auto p = lola::bus::test::make_participant(114);
  ShutdownSignal shutdown;
  Writer<StateType> writer(*p, topics::kDeviceState);
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  ASSERT_TRUE(matched(writer, reader));
  State out{};
  EXPECT_FALSE(reader.latest(out));
  State s{};
  for (uint64_t tick = 10; tick < 15; ++tick) {
    s.tick(tick);
    writer.publish(s);
  }
  ASSERT_EQ(reader.wait_for_tick(14, 5s, out), WaitResult::kSample);
  State newest{};
  ASSERT_TRUE(reader.latest(newest));
  EXPECT_EQ(newest.tick(), 14u);
}

TEST(Endpoints, HealthIsKeyedByComponent) {
  auto p = lola::bus::test::make_participant(115);
  ShutdownSignal shutdown;
  Reader<lola_msgs::msg::HealthPubSubType> reader(*p, topics::kHealth, shutdown);
  {
    lola::bus::HealthReporter a(*p, "component_a");
    lola::bus::HealthReporter b(*p, "component_b");
    a.set_state(lola::bus::HealthState::kOk);
    b.set_state(lola::bus::HealthState::kDegraded, "estimate stale");
    b.counter("fallbacks").store(3);
    std::set<std::string> seen;
    std::string reason_b;
    int64_t fallbacks = 0;
    const auto deadline = Clock::now() + 10s;
    while (Clock::now() < deadline && (seen.size() < 2 || fallbacks != 3)) {
      reader.wait(100ms);
      reader.take_each([&](const lola_msgs::msg::Health& h) {
        seen.insert(h.component_name().to_string());
        if (h.component_name().to_string() == "component_b" &&
            h.state() == static_cast<uint8_t>(lola::bus::HealthState::kDegraded)) {
          reason_b = h.reason().to_string();
          for (const auto& c : h.counters())
            if (c.name().to_string() == "fallbacks") fallbacks = c.value();
        }
      });
    }
    EXPECT_EQ(seen, (std::set<std::string>{"component_a", "component_b"}));
    EXPECT_EQ(reason_b, "estimate stale");
    EXPECT_EQ(fallbacks, 3);
  }
}

TEST(Endpoints, IncompatibleQosIsCountedOnBothSides) {
  auto p = lola::bus::test::make_participant(116);
  ShutdownSignal shutdown;
  // A best-effort writer cannot serve a reliable reader: RELIABILITY is incompatible.
  Writer<StateType> writer(*p, topics::kDeviceState, lola::bus::profiles::kBestEffort);
  Reader<StateType> reader(*p, topics::kDeviceState, shutdown);
  EXPECT_TRUE(lola::bus::wait_until(
      [&] {
        return writer.counters().incompatible_qos.load() > 0 &&
               reader.counters().incompatible_qos.load() > 0;
      },
      10s, shutdown));
  EXPECT_EQ(writer.matched(), 0);
  EXPECT_EQ(reader.matched(), 0);
}

TEST(Endpoints, QosPolicyNamesForLogs) {
  EXPECT_STREQ(lola::bus::qos_policy_name(eprosima::fastdds::dds::RELIABILITY_QOS_POLICY_ID),
               "RELIABILITY");
  EXPECT_STREQ(lola::bus::qos_policy_name(eprosima::fastdds::dds::DEADLINE_QOS_POLICY_ID),
               "DEADLINE");
}

}  // namespace
