// The lola_observer process: its command line and config errors (no DDS), and on the bus
// (domain 144) against a scripted hal, planner and local_stabilizer_ik: READY, one estimate per
// sensor sample with that sample's tick, valid after settle_s with the measured inclination in
// the T frame's axes, a non-finite sample answered with an invalid estimate and counted on
// health.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "lola/bus/endpoints.hpp"
#include "lola/config/config.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/observer/node_config.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola/test/files.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/InclinationEstimatePubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using lola::bus::WaitResult;
using lola::test::Process;
using lola::test::Stream;

lola::test::ExitStatus run_to_end(const std::vector<std::string>& args, std::string& transcript) {
  std::vector<std::string> argv{LOLA_OBSERVER};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p({argv, {{"SKIP_DEFAULT_XML_FILE", "1"}}});
  const auto status = p.wait(20s);
  transcript = p.transcript();
  return status ? *status : lola::test::ExitStatus{-1, 0};
}

TEST(ObserverNode, CommandLineAndConfigErrors) {
  std::string out;
  EXPECT_EQ(run_to_end({"--help"}, out).code, 0) << out;
  EXPECT_NE(out.find("--config"), std::string::npos);
  EXPECT_NE(out.find("--lockstep"), std::string::npos);
  EXPECT_EQ(run_to_end({"--no-such-flag"}, out).code, 2) << out;
  EXPECT_EQ(run_to_end({"--lockstep", "--realtime"}, out).code, 2) << out;

  lola::test::TempDir dir("observer_node_test");
  const std::string bad = dir.path() + "/observer.yaml";
  std::ofstream(bad) << "tick_s: 0.001\nmodel:\n  lateral:\n    contact_stifness: 1.0e5\n";
  EXPECT_EQ(run_to_end({"--config", bad}, out).code, 1) << out;
  EXPECT_NE(out.find(bad + ":4"), std::string::npos) << out;
  EXPECT_NE(out.find("contact_stifness"), std::string::npos) << out;
  std::ofstream(bad) << "filter:\n  measurement_noise:\n    rate: -1\n";
  EXPECT_EQ(run_to_end({"--config", bad}, out).code, 1) << out;
  EXPECT_NE(out.find(bad + ":3"), std::string::npos) << out;
  EXPECT_EQ(run_to_end({"--config", dir.path() + "/missing.yaml"}, out).code, 1) << out;
  EXPECT_EQ(run_to_end({"--robot", dir.path() + "/missing.yaml"}, out).code, 1) << out;
}

TEST(ObserverNode, OneEstimatePerSensorSampleOnTheBus) {
  const int domain = 144;
  const lola::model::Robot robot = lola::model::load_robot(
      LOLA_SOURCE_DIR "/config/robot/lola.urdf", LOLA_SOURCE_DIR "/config/robot/lola.yaml");
  Process observer({{LOLA_OBSERVER, "--domain", std::to_string(domain), "--lockstep", "--config",
                     LOLA_SOURCE_DIR "/config/observer.yaml"},
                    {{"SKIP_DEFAULT_XML_FILE", "1"}}});
  lola::bus::ShutdownSignal shutdown;
  lola::bus::ParticipantOptions o;
  o.domain_id = domain;
  o.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
  o.name = "observer_node_test";
  lola::bus::Participant participant(o);
  lola::bus::Writer<lola_msgs::msg::SensorStatePubSubType> sensors(participant,
                                                                   lola::bus::topics::kSensors);
  lola::bus::Writer<lola_msgs::msg::WalkingPlanPubSubType> plan(participant,
                                                                lola::bus::topics::kPlan);
  lola::bus::Writer<lola_msgs::msg::ExecutedModificationPubSubType> modification(
      participant, lola::bus::topics::kModification);
  lola::bus::Reader<lola_msgs::msg::InclinationEstimatePubSubType> estimates(
      participant, lola::bus::topics::kEstimate, shutdown);
  lola::bus::Reader<lola_msgs::msg::HealthPubSubType> health(participant,
                                                             lola::bus::topics::kHealth, shutdown);

  // A standing plan from tick 0 (the planner's), and no executed offsets.
  lola::planner::PlannerConfig planner_config;
  lola::planner::Planner planner(planner_config, lola::planner::nominal_stance(robot));
  planner.start(0);
  lola_msgs::msg::WalkingPlan plan_msg;
  lola::pattern::to_message(planner.pattern(), plan_msg);
  ASSERT_TRUE(lola::bus::wait_until([&] { return plan.matched() > 0 && sensors.matched() > 0; },
                                    20s, shutdown))
      << observer.transcript();
  plan.publish(plan_msg);
  modification.publish(lola_msgs::msg::ExecutedModification{});

  const double weight = (robot.model.total_mass() - 3.2) * 9.81;
  const auto sample = [&](uint64_t tick, double lean_about_y) {
    lola_msgs::msg::SensorState s{};
    s.tick(tick);
    s.stamp_ns(static_cast<int64_t>(tick) * 1000000);
    s.valid(lola_msgs::msg::SensorState_Constants::VALID_JOINTS |
            lola_msgs::msg::SensorState_Constants::VALID_IMU |
            lola_msgs::msg::SensorState_Constants::VALID_FOOT_LEFT |
            lola_msgs::msg::SensorState_Constants::VALID_FOOT_RIGHT);
    s.inclination() = {0.0, lean_about_y};
    s.imu_orientation() = {std::cos(lean_about_y / 2), 0.0, std::sin(lean_about_y / 2), 0.0};
    for (int f = 0; f < 2; ++f)
      s.foot_wrench()[f].force() = {0.0, 0.0, 0.5 * weight};
    s.total_normal_force(weight);
    return s;
  };
  // READY once the filter has stepped with the plan: repeat tick 1 until it is printed.
  // The first sample may leave before this writer knows the observer's reader, or reach the
  // observer before the plan does (it is then answered without a plan, and again with the
  // plan when tick 1 is repeated, as the scenario player repeats it).
  lola_msgs::msg::InclinationEstimate e{};
  bool ready = false;
  for (int attempt = 0; attempt < 100 && !ready; ++attempt) {
    sensors.publish(sample(1, 0.004));
    ready = observer
                .wait_for_line(
                    Stream::out, [](const std::string& l) { return l == "READY"; }, 100ms)
                .has_value();
  }
  ASSERT_TRUE(ready) << observer.transcript();
  // The estimate of tick 1 may have left before this reader was matched to the observer's
  // writer (a loaded machine: failed once in a full ctest): tick 1 again until one arrives.
  bool first = false;
  for (int attempt = 0; attempt < 50 && !first; ++attempt) {
    first = estimates.wait_for_tick(1, 100ms, e) == WaitResult::kSample;
    if (!first) sensors.publish(sample(1, 0.004));
  }
  ASSERT_TRUE(first) << "no estimate of tick 1 in 5 s\n" << observer.transcript();

  // 200 ticks: one estimate each, valid after settle_s (50 ms), phi along the heading.
  uint64_t received = 0, valid = 0;
  for (uint64_t tick = 2; tick <= 200; ++tick) {
    sensors.publish(sample(tick, 0.004));
    ASSERT_EQ(estimates.wait_for_tick(tick, 5s, e), WaitResult::kSample) << "tick " << tick;
    EXPECT_EQ(e.tick(), tick);
    EXPECT_EQ(e.stamp_ns(), static_cast<int64_t>(tick) * 1000000);
    ++received;
    if (e.valid()) ++valid;
  }
  EXPECT_EQ(received, 199u);
  EXPECT_GE(valid, 140u);
  EXPECT_TRUE(e.valid());
  EXPECT_NEAR(e.state_x()[1], 0.004, 1e-4);  // sagittal: the lean about world y (yaw 0)
  EXPECT_NEAR(e.state_y()[1], 0.0, 1e-4);
  // z: the soles' compression under the weight, in the model of config/observer.yaml.
  lola::observer::NodeConfig file;
  lola::config::load_file(LOLA_SOURCE_DIR "/config/observer.yaml", file);
  const auto& model = file.algorithm.model.sagittal;
  EXPECT_NEAR(e.state_x()[0],
              model.contact_rest_length -
                  robot.model.total_mass() * model.gravity / (2.0 * model.contact_stiffness),
              2e-4);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      EXPECT_TRUE(std::isfinite(e.covariance_x()[5 * i + j]));
      EXPECT_NEAR(e.covariance_x()[5 * i + j], e.covariance_x()[5 * j + i], 1e-12);
    }
  EXPECT_GT(e.covariance_x()[6], 0.0);  // P(phi, phi)

  // A non-finite sample (not the hal's: it publishes checked values only) is refused and
  // counted, before its tick counts: the hal's own sample of that tick, after it, is
  // estimated as usual, and the filter goes on without a restart.
  auto nan = sample(201, 0.004);
  nan.inclination()[1] = std::numeric_limits<double>::quiet_NaN();
  sensors.publish(nan);
  sensors.publish(sample(201, 0.004));
  ASSERT_EQ(estimates.wait_for_tick(201, 5s, e), WaitResult::kSample);
  EXPECT_EQ(e.tick(), 201u);
  EXPECT_TRUE(e.valid());
  for (uint64_t tick = 202; tick <= 300; ++tick) {
    sensors.publish(sample(tick, 0.004));
    ASSERT_EQ(estimates.wait_for_tick(tick, 5s, e), WaitResult::kSample);
  }
  EXPECT_TRUE(e.valid());
  int64_t invalid = -1, restarts = 0, published = -1;  // a counter at 0 is not sent
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while ((invalid < 1 || published < 300) && std::chrono::steady_clock::now() < deadline) {
    health.wait(50ms);
    health.take_each([&](const lola_msgs::msg::Health& h) {
      if (h.component_name().to_string() != "lola_observer") return;
      for (const auto& c : h.counters()) {
        if (c.name().to_string() == "samples_invalid") invalid = c.value();
        if (c.name().to_string() == "filter_restarts") restarts = c.value();
        if (c.name().to_string() == "estimates_published") published = c.value();
      }
    });
  }
  EXPECT_EQ(invalid, 1);
  EXPECT_EQ(restarts, 0);
  EXPECT_GE(published, 300);
  observer.send_signal(SIGTERM);
  const auto status = observer.wait(10s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->success()) << status->describe() << "\n" << observer.transcript();
}

}  // namespace
