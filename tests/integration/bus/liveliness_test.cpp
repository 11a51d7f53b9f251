// A SIGKILLed publisher process: its readers notice within 3 s (writer liveliness lease
// 1 s, participant lease 2 s, from config/qos/lola_qos.xml; Fast DDS' default is 20 s).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>

#include "lola/bus/endpoints.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using ProbeType = lola_msgs::msg::DeviceStatePubSubType;
constexpr int kDomain = 121;

TEST(Liveliness, KilledPublisherIsSeenWithinThreeSeconds) {
  lola::bus::ParticipantOptions options;
  options.domain_id = kDomain;
  options.qos_file = LOLA_QOS_FILE;
  options.name = "liveliness_test";
  lola::bus::Participant participant(options);
  lola::bus::ShutdownSignal shutdown;
  // This test is the probe's pong side: the ping publishes at 1 kHz once it sees us.
  lola::bus::Writer<ProbeType> pong(participant, lola::bus::topics::kProbePong);
  lola::bus::Reader<ProbeType> ping(participant, lola::bus::topics::kProbePing, shutdown);

  lola::test::Process publisher(
      {{LOLA_PROBE, "--role", "ping", "--count", "0", "--domain", std::to_string(kDomain)},
       {{"SKIP_DEFAULT_XML_FILE", "1"}}});
  ASSERT_TRUE(publisher.wait_for_line(
      lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 20s))
      << publisher.transcript();
  lola_msgs::msg::DeviceState sample{};
  ASSERT_EQ(ping.wait_for_tick(50, 10s, sample), lola::bus::WaitResult::kSample)
      << publisher.transcript();
  const uint64_t lost_before = ping.counters().liveliness_lost.load();

  ASSERT_TRUE(publisher.send_signal(SIGKILL));
  const auto killed = std::chrono::steady_clock::now();
  const bool noticed = lola::bus::wait_until(
      [&] {
        ping.take_each([](const lola_msgs::msg::DeviceState&) {});
        return ping.counters().liveliness_lost.load() > lost_before;
      },
      10s, shutdown);
  const auto detected_after = std::chrono::steady_clock::now() - killed;
  ASSERT_TRUE(noticed) << "no liveliness change within 10 s";
  EXPECT_LT(detected_after, 3s) << "seen after "
                                << std::chrono::duration<double>(detected_after).count() << " s";
  RecordProperty(
      "detect_ms",
      static_cast<int>(
          std::chrono::duration_cast<std::chrono::milliseconds>(detected_after).count()));
  EXPECT_TRUE(lola::bus::wait_until([&] { return ping.matched() == 0; }, 10s, shutdown))
      << "the dead writer is still matched";
}

}  // namespace
