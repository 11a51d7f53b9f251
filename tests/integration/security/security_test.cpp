// DDS Security of the process graph (deploy/security/README.md), against real secure runs of
// `deploy/compose run --secure`:
//  - push_in_place passes secure with the Fig. 4 test's criteria for the mpc run;
//  - a participant without a certificate neither reads nor writes anything of a running
//    secure graph: none of its readers or writers matches, no sample reaches it, and the
//    NaN joint commands it writes never reach the hal (its commands_rejected stays 0);
//  - a participant with a valid certificate whose permissions do not include
//    control/joint_command (the `monitor` identity: reads everything, writes only health)
//    cannot create a writer on it, and the hal's joint_command reader keeps exactly one
//    writer, the local_stabilizer_ik's;
//  - a missing security file stops a node with its name and a non-zero exit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <thread>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/security.hpp"
#include "lola/bus/status.hpp"
#include "lola/bus/topics.hpp"
#include "lola/test/compose_run.hpp"
#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/InclinationEstimatePubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/PushCommandPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/SimControlPubSubTypes.h"
#include "lola_msgs/msg/StabilizerOutputPubSubTypes.h"
#include "lola_msgs/msg/UserCommandPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using lola::test::Json;
namespace bus = lola::bus;
namespace msg = lola_msgs::msg;

const std::string kQosFile = std::string(LOLA_SOURCE_DIR) + "/config/qos/lola_qos.xml";

// deploy/security/make-certs into `dir`; the test's own material (never build/security,
// which another run may be rewriting).
void make_certs(const std::string& dir) {
  const auto made = lola::test::run(
      {{std::string(LOLA_SOURCE_DIR) + "/deploy/security/make-certs", "--out", dir}, {}}, 300s);
  ASSERT_TRUE(made.status && made.status->success()) << made.out << made.err;
}

bus::ParticipantOptions options(int domain, const std::string& name, bus::SecurityFiles security) {
  bus::ParticipantOptions o;
  o.domain_id = domain;
  o.qos_file = kQosFile;
  o.name = name;
  o.security = std::move(security);
  return o;
}

// A reader of one topic that counts what reaches it.
struct Counted {
  virtual ~Counted() = default;
  virtual std::size_t drain() = 0;  // takes the samples that arrived; returns how many
  virtual int matched() const = 0;
  std::string topic;
  std::size_t samples = 0;
};

template <class PubSubType>
struct CountedReader : Counted {
  CountedReader(bus::Participant& p, const bus::TopicSpec& spec, bus::ShutdownSignal& shutdown)
      : reader(p, spec, shutdown) {
    topic = spec.name;
  }
  std::size_t drain() override {
    const std::size_t n = reader.take_each([](const auto&) {});
    samples += n;
    return n;
  }
  int matched() const override { return reader.matched(); }
  bus::Reader<PubSubType> reader;
};

// A reader on every topic of the graph.
struct EveryTopic {
  EveryTopic(bus::Participant& p, bus::ShutdownSignal& shutdown) {
    add<msg::DeviceStatePubSubType>(p, bus::topics::kDeviceState, shutdown);
    add<msg::JointCommandPubSubType>(p, bus::topics::kDeviceCommand, shutdown);
    add<msg::JointCommandPubSubType>(p, bus::topics::kJointCommand, shutdown);
    add<msg::SensorStatePubSubType>(p, bus::topics::kSensors, shutdown);
    add<msg::InclinationEstimatePubSubType>(p, bus::topics::kEstimate, shutdown);
    add<msg::WalkingPlanPubSubType>(p, bus::topics::kPlan, shutdown);
    add<msg::ExecutedModificationPubSubType>(p, bus::topics::kModification, shutdown);
    add<msg::StabilizerOutputPubSubType>(p, bus::topics::kStabilizer, shutdown);
    add<msg::UserCommandPubSubType>(p, bus::topics::kUserCommand, shutdown);
    add<msg::PushCommandPubSubType>(p, bus::topics::kPush, shutdown);
    add<msg::SimControlPubSubType>(p, bus::topics::kSimControl, shutdown);
    add<msg::GroundTruthPubSubType>(p, bus::topics::kTruth, shutdown);
    add<msg::HealthPubSubType>(p, bus::topics::kHealth, shutdown);
  }
  template <class T>
  void add(bus::Participant& p, const bus::TopicSpec& spec, bus::ShutdownSignal& shutdown) {
    readers.push_back(std::make_unique<CountedReader<T>>(p, spec, shutdown));
  }
  void drain() {
    for (auto& r : readers) r->drain();
  }
  std::string describe() const {
    std::string text;
    for (const auto& r : readers)
      text += "  " + r->topic + ": " + std::to_string(r->matched()) + " writers, " +
              std::to_string(r->samples) + " samples\n";
    return text;
  }
  Counted& on(const bus::TopicSpec& spec) {
    for (auto& r : readers)
      if (r->topic == spec.name) return *r;
    throw std::runtime_error(std::string("no reader on ") + spec.name);
  }
  std::vector<std::unique_ptr<Counted>> readers;
};

// The newest value of `counter` in the Health of `component` among `samples` (0 if absent:
// Health reports only non-zero counters).
struct HealthWatch {
  HealthWatch(bus::Participant& p, bus::ShutdownSignal& shutdown)
      : reader(p, bus::topics::kHealth, shutdown) {}
  void drain() {
    reader.take_each([this](const msg::Health& h) {
      states[std::string(h.component_name())] = std::to_string(h.state()) + " " + std::string(h.reason());
      if (std::string(h.component_name()) == "lola_hal") {
        hal = h;
        ++hal_reports;
      }
    });
  }
  int64_t hal_counter(const std::string& name) const {
    for (const auto& c : hal.counters())
      if (std::string(c.name()) == name) return c.value();
    return 0;
  }
  std::string describe() const {  // every component's last state and reason, for failures
    std::string text;
    for (const auto& [name, state] : states) text += "  " + name + ": " + state + "\n";
    return text;
  }
  bus::Reader<msg::HealthPubSubType> reader;
  std::map<std::string, std::string> states;
  msg::Health hal;
  int hal_reports = 0;
};

msg::JointCommand poisoned_command(uint64_t tick) {
  msg::JointCommand c;
  c.tick(tick);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto& q : c.position()) q = nan;
  for (auto& v : c.velocity()) v = 1e6;
  return c;
}

std::vector<std::string> compose_args(const std::string& security_dir, const std::string& out,
                                      const std::string& runs, int domain,
                                      std::vector<std::string> more) {
  std::vector<std::string> argv = {std::string(LOLA_SOURCE_DIR) + "/deploy/compose",
                                    "run",
                                    "--secure",
                                    "--security-dir",
                                    security_dir,
                                    "--domain",
                                    std::to_string(domain),
                                    "--out",
                                    out,
                                    "--runs-dir",
                                    runs,
                                    "--no-plots"};
  argv.insert(argv.end(), more.begin(), more.end());
  return argv;
}

std::map<std::string, std::string> compose_env() {
  return {{"LOLA_BIN_DIR", LOLA_BIN_DIR}, {"LOLA_COMPOSE_NO_BUILD", "1"}};
}

TEST(Security, PushInPlacePassesOnTheSecureGraph) {
  lola::test::TempDir tmp("security-push");
  make_certs(tmp.path() + "/certs");
  const std::string out = tmp.path() + "/mpc";
  const auto result = lola::test::run(
      {compose_args(tmp.path() + "/certs", out, tmp.path(),
                    90, {"--scenario", "push_in_place", "--set", "stabilizer.mode=mpc"}),
       compose_env()},
      360s);
  ASSERT_TRUE(result.status) << "timed out\n" << result.out << result.err;
  const auto text = lola::test::read_file(out + "/metrics.json");
  ASSERT_TRUE(text) << "no metrics.json\n" << result.out << result.err;
  const Json m = Json::parse(*text);
  std::printf("[ figures  ] push_in_place secure, mpc: fell %s, max |inclination| x %.2f y %.2f deg, "
              "loop latency p50 %.0f p99 %.0f us\n",
              m["fell"].as_bool() ? "yes" : "no", m["max_abs_inclination_deg"]["x"].as_number(),
              m["max_abs_inclination_deg"]["y"].as_number(),
              m["timing"]["loop_latency_us"]["p50"].as_number(),
              m["timing"]["loop_latency_us"]["p99"].as_number());
  // The criteria of tests/integration/mpc/fig4_test.cpp for its mpc run.
  EXPECT_TRUE(result.status->success()) << result.out << result.err;
  EXPECT_FALSE(m["fell"].as_bool());
  EXPECT_EQ(m["ticks"].as_int(), 14000);
  EXPECT_LT(m["max_abs_inclination_deg"]["x"].as_number(), 12.0);
  EXPECT_LT(m["max_abs_inclination_deg"]["y"].as_number(), 12.0);
  // Every component ran secure: compose gave each its identity.
  EXPECT_NE(result.out.find("lockstep"), std::string::npos);
}

TEST(Security, IntrudersNeitherReadNorWriteARunningSecureGraph) {
  constexpr int kDomain = 91;
  lola::test::TempDir tmp("security-intruders");
  const std::string certs = tmp.path() + "/certs";
  make_certs(certs);
  const std::string out = tmp.path() + "/run";
  lola::test::Process graph({compose_args(certs, out, tmp.path(), kDomain,
                                          {"--scenario", "step_in_place", "--set", "duration_s=8"}),
                             compose_env()});

  bus::ShutdownSignal shutdown;
  // The monitor: a valid certificate, permission to read every topic and to write health only.
  bus::Participant monitor(
      options(kDomain, "lola_monitor", bus::security_files_in(certs, "monitor")));
  EveryTopic seen(monitor, shutdown);
  HealthWatch health(monitor, shutdown);

  // Until the robot steps: the sensors flow and the scenario has started the device.
  auto& sensors = seen.on(bus::topics::kSensors);
  const auto started = std::chrono::steady_clock::now();
  while (sensors.samples < 500 && std::chrono::steady_clock::now() - started < 180s &&
         lola::test::process_running(graph.pid())) {
    seen.drain();
    health.drain();
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(sensors.samples, 500u) << "the secure graph is not running; health:\n"
                                    << health.describe() << seen.describe() << graph.transcript();

  // (1) A participant without a certificate: a reader on every topic and writers of what
  // would hurt most, for 3 s of the running graph.
  {
    bus::Participant stranger(options(kDomain, "lola_stranger", {}));
    EveryTopic heard(stranger, shutdown);
    bus::Writer<msg::JointCommandPubSubType> joint_command(stranger, bus::topics::kJointCommand);
    bus::Writer<msg::JointCommandPubSubType> device_command(stranger, bus::topics::kDeviceCommand);
    for (int i = 0; i < 300; ++i) {
      const auto poisoned = poisoned_command(static_cast<uint64_t>(1000 + i));
      joint_command.publish(poisoned);
      device_command.publish(poisoned);
      heard.drain();
      seen.drain();
      health.drain();
      std::this_thread::sleep_for(10ms);
    }
    // Its own two writers match its own readers of the same topics, inside the participant:
    // exactly those, and only its own 300 samples each.
    for (const auto& r : heard.readers) {
      const bool own = r->topic == bus::topics::kJointCommand.name ||
                       r->topic == bus::topics::kDeviceCommand.name;
      EXPECT_EQ(r->samples, own ? 300u : 0u) << "the stranger received samples of " << r->topic;
      EXPECT_EQ(r->matched(), own ? 1 : 0) << "the stranger's reader of " << r->topic
                                           << " matched a writer of the graph";
    }
    EXPECT_EQ(joint_command.matched(), 1) << "the stranger's joint_command writer matched the hal";
    EXPECT_EQ(device_command.matched(), 1) << "the stranger's device/command writer matched the device";
  }

  // (2) A valid certificate without permission to write control/joint_command: access
  // control refuses the writer locally (and every secure reader would refuse it remotely,
  // as its permissions document, signed by the CA, does not list the topic).
  bool refused = false;
  try {
    bus::Writer<msg::JointCommandPubSubType> forged(monitor, bus::topics::kJointCommand);
    for (int i = 0; i < 100; ++i) forged.publish(poisoned_command(static_cast<uint64_t>(5000 + i)));
  } catch (const bus::BusError& e) {
    refused = true;
    std::printf("[ refused  ] %s\n", e.what());
  }
  EXPECT_TRUE(refused) << "the monitor identity created a control/joint_command writer";
  // What reached the bus's only legitimate joint_command reader, the hal: the monitor, which
  // may read the topic, sees exactly one writer on it (local_stabilizer_ik).
  EXPECT_EQ(seen.on(bus::topics::kJointCommand).matched(), 1);
  EXPECT_GT(seen.on(bus::topics::kJointCommand).samples, 0u) << "the monitor reads joint commands";

  // The hal forwarded the controller's commands and rejected none: the poisoned (NaN)
  // commands never reached it (it rejects and counts every non-finite one it receives).
  const auto settle = std::chrono::steady_clock::now();
  const int reports = health.hal_reports;
  while (health.hal_reports < reports + 3 && std::chrono::steady_clock::now() - settle < 5s) {
    health.drain();
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_GT(health.hal_reports, reports) << "no hal health after the intrusion";
  EXPECT_GT(health.hal_counter("commands_forwarded"), 0);
  EXPECT_EQ(health.hal_counter("commands_rejected"), 0);

  const auto status = graph.wait(180s);
  ASSERT_TRUE(status) << "the graph did not end\n" << graph.transcript();
  EXPECT_TRUE(status->success()) << "step_in_place failed on the secure graph\n" << graph.transcript();
}

TEST(Security, AMissingSecurityFileIsNamedAndStopsTheNode) {
  lola::test::TempDir tmp("security-missing");
  const std::string certs = tmp.path() + "/certs";
  make_certs(certs);
  std::remove((certs + "/hal/permissions.p7s").c_str());
  const auto result = lola::test::run(
      {{std::string(LOLA_BIN_DIR) + "/lola_hal", "--domain", "92", "--lockstep"},
       {{"LOLA_SECURITY_DIR", certs}, {"LOLA_SECURITY_IDENTITY", "hal"}}},
      30s);
  ASSERT_TRUE(result.status);
  EXPECT_EQ(result.status->code, 1) << result.out << result.err;
  EXPECT_NE(result.err.find(certs + "/hal/permissions.p7s"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("cannot read"), std::string::npos) << result.err;

  // An identity the directory does not have: its certificate is named.
  const auto unknown = lola::test::run(
      {{std::string(LOLA_BIN_DIR) + "/lola_hal", "--domain", "92", "--lockstep"},
       {{"LOLA_SECURITY_DIR", certs}, {"LOLA_SECURITY_IDENTITY", "nobody"}}},
      30s);
  ASSERT_TRUE(unknown.status);
  EXPECT_EQ(unknown.status->code, 1) << unknown.err;
  EXPECT_NE(unknown.err.find(certs + "/nobody/cert.pem"), std::string::npos) << unknown.err;
}

}  // namespace
