// lola_planner seen from the bus: the test plays the device (ticks on rt/lola/device/state),
// the user (user/command) and the local stabilizer (control/modification), and follows the
// plans on rt/lola/plan with lola_pattern, as every consumer does; a restarted planner's plan
// is compared with the core library fed the same inputs. Domains 5, 6 and 9.
#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/config/config.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/UserCommandPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using Plan = lola_msgs::msg::WalkingPlan;

struct Bus {
  explicit Bus(int domain)
      : participant([&] {
          lola::bus::ParticipantOptions o;
          o.domain_id = domain;
          o.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
          o.name = "planner_bus_test";
          return o;
        }()),
        state(participant, lola::bus::topics::kDeviceState),
        command(participant, lola::bus::topics::kUserCommand),
        modification(participant, lola::bus::topics::kModification),
        plans(participant, lola::bus::topics::kPlan, shutdown),
        health(participant, lola::bus::topics::kHealth, shutdown) {
    ticker = std::thread([this] {
      lola::bus::PeriodicTimer timer(1ms);
      lola_msgs::msg::DeviceState s{};
      while (!stop) {
        timer.wait_next();
        const uint64_t k = tick.fetch_add(1) + 1;
        s.tick(k);
        s.stamp_ns(static_cast<int64_t>(k) * 1000000);
        state.publish(s);
      }
    });
  }
  ~Bus() {
    stop = true;
    ticker.join();
  }

  /// The next plan with revision >= `revision` within `timeout`.
  std::optional<Plan> plan(uint32_t revision, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    std::optional<Plan> found;
    while (!found && Clock::now() < deadline) {
      plans.wait(20ms);
      plans.take_each([&](const Plan& p) {
        if (!found && p.revision() >= revision) found = p;
      });
    }
    return found;
  }

  void send(uint32_t sequence, uint8_t mode, double vx = 0.0, uint64_t at = 0) {
    lola_msgs::msg::UserCommand c{};
    c.tick(at != 0 ? at : tick.load());
    c.sequence_number(sequence);
    c.mode(mode);
    c.velocity()[0] = vx;
    command.publish(c);
  }

  int64_t planner_counter(const std::string& name, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    int64_t value = -1;
    while (Clock::now() < deadline) {
      health.wait(50ms);
      health.take_each([&](const lola_msgs::msg::Health& h) {
        if (h.component_name().to_string() != "lola_planner") return;
        value = 0;
        for (const auto& c : h.counters())
          if (c.name().to_string() == name) value = c.value();
      });
      if (value >= 0) return value;
    }
    return value;
  }

  lola::bus::ShutdownSignal shutdown;
  lola::bus::Participant participant;
  lola::bus::Writer<lola_msgs::msg::DeviceStatePubSubType> state;
  lola::bus::Writer<lola_msgs::msg::UserCommandPubSubType> command;
  lola::bus::Writer<lola_msgs::msg::ExecutedModificationPubSubType> modification;
  lola::bus::Reader<lola_msgs::msg::WalkingPlanPubSubType> plans;
  lola::bus::Reader<lola_msgs::msg::HealthPubSubType> health;
  std::atomic<uint64_t> tick{1000};
  std::atomic<bool> stop{false};
  std::thread ticker;
};

constexpr const char* kConfig = LOLA_SOURCE_DIR "/config/planner.yaml";

// UDP by default, each start with its own participant id (as the launcher starts them): a
// planner is SIGKILLed and restarted here, and Fast DDS 2.9's shared-memory transport can
// lose a restarted process's data for good when it takes over the dead one's port
// (eProsima/Fast-DDS#4728). LOLA_TEST_PLANNER_TRANSPORT=shm runs it on shared memory (own
// ids should avoid the bug; one fresh-clone run on SHM failed this test's plan comparison,
// cause not found, so the default stays UDP).
lola::test::Process start_planner(int domain, int participant_id) {
  const char* transport = std::getenv("LOLA_TEST_PLANNER_TRANSPORT");
  std::map<std::string, std::string> env{{"SKIP_DEFAULT_XML_FILE", "1"}};
  if (participant_id >= 0) env["LOLA_PARTICIPANT_ID"] = std::to_string(participant_id);
  return lola::test::Process({{LOLA_PLANNER, "--domain", std::to_string(domain), "--config",
                               kConfig, "--tick-topic", "rt/lola/device/state", "--transport",
                               transport ? transport : "udp"},
                              env});
}

void wait_ready(const lola::test::Process& p) {
  ASSERT_TRUE(p.wait_for_line(
      lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 20000ms))
      << p.transcript();
}

TEST(PlannerBus, StandsWithoutACommandAndAnswersEachCommandOnce) {
  Bus bus(5);
  auto planner = start_planner(5, 10);
  wait_ready(planner);
  const auto standing = bus.plan(1, 5000ms);
  ASSERT_TRUE(standing) << planner.transcript();
  lola::pattern::WalkingPattern pattern;
  ASSERT_TRUE(lola::pattern::from_message(*standing, pattern).ok());
  EXPECT_EQ(standing->revision(), 1u);
  EXPECT_TRUE(standing->footsteps().empty());
  const auto s = pattern.evaluate(0.0);
  EXPECT_NEAR(s.com_position.z(), 0.935, 1e-3);
  EXPECT_NEAR(s.feet[0].position.y(), 0.09, 1e-9);
  EXPECT_GE(standing->tick(), 1000u);

  bus.send(1, lola_msgs::msg::UserCommand_Constants::WALK, 0.3);
  const uint64_t sent_at = bus.tick.load();
  const auto walking = bus.plan(2, 5000ms);
  ASSERT_TRUE(walking) << planner.transcript();
  EXPECT_EQ(walking->command_sequence(), 1u);
  EXPECT_NEAR(static_cast<double>(walking->start_tick()), static_cast<double>(sent_at) + 250.0,
              50.0);
  EXPECT_FALSE(walking->footsteps().empty());
  ASSERT_TRUE(lola::pattern::from_message(*walking, pattern).ok());

  bus.send(1, lola_msgs::msg::UserCommand_Constants::WALK, 0.3);  // the same command again
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(bus.planner_counter("commands_repeated", 3000ms), 1);
  EXPECT_EQ(bus.planner_counter("commands_answered", 3000ms), 1);
  planner.send_signal(SIGINT);
  const auto status = planner.wait(10000ms);
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->success()) << planner.transcript();
}

// What a lockstep consumer waits for (WalkingPlan.touchdowns_answered, next_replan_tick):
// every touchdown is answered on `plan`, also one the planner ignores (by the current
// revision again), and the next extension comes from the announced tick on.
TEST(PlannerBus, AnswersEveryTouchdownAndPublishesTheAnnouncedExtension) {
  Bus bus(9);
  auto planner = start_planner(9, 12);
  wait_ready(planner);
  ASSERT_TRUE(bus.plan(1, 5000ms)) << planner.transcript();
  bus.send(1, lola_msgs::msg::UserCommand_Constants::STEP_IN_PLACE);
  const auto stepping = bus.plan(2, 5000ms);
  ASSERT_TRUE(stepping) << planner.transcript();
  EXPECT_EQ(stepping->touchdowns_answered(), 0u);
  ASSERT_GT(stepping->next_replan_tick(), stepping->tick()) << "no extension announced";

  // A touchdown the planner must ignore (no finite pose): answered all the same.
  lola_msgs::msg::ExecutedModification m{};
  m.tick(bus.tick.load());
  m.plan_revision(stepping->revision());
  m.touchdown_count(1);
  m.touchdown_tick(bus.tick.load());
  m.touchdown_position()[0] = std::nan("");
  bus.modification.publish(m);
  std::optional<Plan> answer;
  const auto deadline = Clock::now() + 5000ms;
  while (!answer && Clock::now() < deadline) {
    bus.plans.wait(20ms);
    bus.plans.take_each([&](const Plan& p) {
      if (p.touchdowns_answered() >= 1) answer = p;
    });
  }
  ASSERT_TRUE(answer) << "the ignored touchdown was not answered\n" << planner.transcript();
  EXPECT_EQ(answer->touchdowns_answered(), 1u);
  EXPECT_GE(answer->revision(), stepping->revision());
  int64_t ignored = -1;  // health comes periodically: the first samples may predate it
  for (const auto until = Clock::now() + 5000ms; ignored < 1 && Clock::now() < until;)
    ignored = bus.planner_counter("touchdowns_ignored", 1000ms);
  EXPECT_EQ(ignored, 1);

  // The extension: the next revision is published once the ticks reach next_replan_tick
  // (not before), and starts replan_lead_s (250 ticks) after it.
  const uint64_t announced = answer->next_replan_tick();
  ASSERT_NE(announced, 0u);
  const auto extension = bus.plan(answer->revision() + 1, 10000ms);
  ASSERT_TRUE(extension) << planner.transcript();
  EXPECT_GE(extension->tick(), announced);
  EXPECT_EQ(extension->start_tick(), announced + 250);
  EXPECT_GT(extension->next_replan_tick(), announced);
  EXPECT_EQ(extension->touchdowns_answered(), 1u);
  planner.send_signal(SIGINT);
  ASSERT_TRUE(planner.wait(10000ms));
}

TEST(PlannerBus, ARestartedPlannerRebuildsThePlanItsConsumersFollow) {
  Bus bus(6);
  std::optional<Plan> before;
  uint64_t walk_tick = 0;
  {
    auto planner = start_planner(6, 10);
    wait_ready(planner);
    ASSERT_TRUE(bus.plan(1, 5000ms));
    walk_tick = bus.tick.load();
    bus.send(1, lola_msgs::msg::UserCommand_Constants::WALK, 0.3, walk_tick);
    before = bus.plan(2, 5000ms);
    ASSERT_TRUE(before);
    std::this_thread::sleep_for(2000ms);  // a few extensions
    while (auto newer = bus.plan(before->revision() + 1, 200ms))
      before = newer;
    // The local stabilizer follows that revision.
    lola_msgs::msg::ExecutedModification m{};
    m.tick(bus.tick.load());
    m.plan_revision(before->revision());
    bus.modification.publish(m);
    std::this_thread::sleep_for(200ms);
    planner.send_signal(SIGKILL);
    planner.wait(5000ms);
  }
  auto restarted = start_planner(6, 11);
  wait_ready(restarted);
  const auto rebuilt = bus.plan(before->revision() + 1, 5000ms);
  ASSERT_TRUE(rebuilt) << restarted.transcript();
  EXPECT_EQ(rebuilt->command_sequence(), 1u);
  // The steps both plans share are the same steps (the last step of `before` is the
  // provisional stop at its horizon, which later extensions replace).
  int shared = 0;
  const uint32_t provisional = before->footsteps().back().index();
  for (const auto& a : before->footsteps())
    for (const auto& b : rebuilt->footsteps())
      if (a.index() == b.index() && a.index() < provisional) {
        ++shared;
        EXPECT_NEAR(a.position()[0], b.position()[0], 1e-9) << a.index();
        EXPECT_NEAR(a.position()[1], b.position()[1], 1e-9) << a.index();
        EXPECT_NEAR(static_cast<double>(before->start_tick()) + a.t_touchdown_s() * 1000.0,
                    static_cast<double>(rebuilt->start_tick()) + b.t_touchdown_s() * 1000.0, 1e-6);
      }
  // Exactly the plan the core makes from the same inputs at the same ticks: the command from
  // its tick + replan_lead_s, the extensions at each liftoff, revisions above the consumers'.
  lola::planner::PlannerConfig config;
  lola::config::load_node(lola::config::read_yaml_file(kConfig)["planner"], kConfig, config);
  lola::planner::Planner expected(config, lola::planner::nominal_stance(lola::model::load_robot(
                                              LOLA_SOURCE_DIR "/config/robot/lola.urdf",
                                              LOLA_SOURCE_DIR "/config/robot/lola.yaml")));
  expected.start(static_cast<lola::planner::Tick>(walk_tick) + 250);
  lola::planner::Command walk;
  walk.mode = lola::planner::Command::Mode::kWalk;
  walk.velocity = {0.3, 0.0, 0.0};
  walk.sequence = 1;
  expected.command(walk, static_cast<lola::planner::Tick>(walk_tick) + 250);
  const auto start = static_cast<lola::planner::Tick>(rebuilt->start_tick());
  while (expected.next_extension() && *expected.next_extension() <= start)
    expected.replan(*expected.next_extension());
  expected.continue_revisions_after(before->revision());
  expected.replan(start);
  Plan expected_message;
  lola::pattern::to_message(expected.pattern(), expected_message);
  expected_message.tick(rebuilt->tick());
  expected_message.stamp_ns(rebuilt->stamp_ns());
  expected_message.touchdowns_answered(0);  // the modification had no touchdown
  ASSERT_TRUE(expected.next_extension());
  expected_message.next_replan_tick(static_cast<uint64_t>(*expected.next_extension() - 250));
  EXPECT_TRUE(expected_message == *rebuilt);
  EXPECT_GT(rebuilt->revision(), before->revision());  // consumers take it as new
  EXPECT_GE(shared, 1);
}

}  // namespace
