// bad_input_rogue: a participant that is not part of the graph joins its domain and publishes
// malformed samples on every topic of lola/bus/topics.hpp (issue 7, "Bad input", messages).
//
// Per topic it sends each kind of bad sample: NaN, Inf, a sequence of the wrong length (where
// the type has one), a stale tick, a future tick and an out-of-limit value. It never sends a
// well-formed sample: without DDS Security a well-formed sample of a second writer is
// indistinguishable from the legitimate writer's, so "rejected" here means "malformed and
// refused", and the legitimate flow must carry on. Meanwhile it watches device/command (what
// reaches the device) and checks every sample the hal sends there: finite, within the URDF's
// joint limits (plus the hal's clamp margin). At the end it compares each consumer's health
// counters with their values before the attack and writes a JSON verdict.
//
//   bad_input_rogue --domain N --out FILE.json [--rounds R] [--period-ms P]
// Exit 0 iff every expected counter grew by at least the samples sent to it and no bad
// device/command was seen; 1 otherwise; 2 for a bad command line.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/status.hpp"
#include "lola/device/robot_loading.hpp"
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
namespace bus = lola::bus;
namespace msg = lola_msgs::msg;

constexpr double kNotANumber = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr uint64_t kFutureTicks = 100000;  // 100 s ahead
constexpr uint64_t kStaleTicks = 5000;     // 5 s behind (0 if the run is younger)

enum class Kind { kNaN, kInf, kWrongSize, kStale, kFuture, kOutOfLimit };
const char* name_of(Kind k) {
  switch (k) {
    case Kind::kNaN:
      return "nan";
    case Kind::kInf:
      return "inf";
    case Kind::kWrongSize:
      return "wrong_size";
    case Kind::kStale:
      return "stale_tick";
    case Kind::kFuture:
      return "future_tick";
    case Kind::kOutOfLimit:
      return "out_of_limit";
  }
  return "?";
}

// Health counters of every component, as the last report gave them.
class HealthBoard {
 public:
  void update(const msg::Health& h) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& counters = values_[h.component_name().to_string()];
    for (const auto& c : h.counters())
      counters[c.name().to_string()] = static_cast<int64_t>(c.value());
  }
  std::map<std::string, std::map<std::string, int64_t>> snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return values_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::map<std::string, int64_t>> values_;
};

struct Args {
  int domain = -1;
  std::string out;
  int rounds = 2;
  int period_ms = 20;
  std::string kinds = "nan,inf,wrong_size,stale_tick,future_tick,out_of_limit";
  std::string topics = "all";  // or a comma-separated list of the names below
  std::string qos = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
};

uint64_t stale(uint64_t now) {
  return now > kStaleTicks ? now - kStaleTicks : 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bad_input_rogue: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--domain")
      args.domain = std::stoi(value());
    else if (a == "--out")
      args.out = value();
    else if (a == "--rounds")
      args.rounds = std::stoi(value());
    else if (a == "--period-ms")
      args.period_ms = std::stoi(value());
    else if (a == "--kinds")
      args.kinds = value();
    else if (a == "--topics")
      args.topics = value();
    else {
      std::fprintf(
          stderr,
          "usage: bad_input_rogue --domain N --out FILE.json [--rounds R] "
          "[--period-ms P] [--kinds nan,inf,wrong_size,stale_tick,future_tick,out_of_limit] "
          "[--topics all|TOPIC[:KIND+KIND],...]\n");
      return 2;
    }
  }
  if (args.domain < 0 || args.out.empty()) {
    std::fprintf(stderr, "usage: bad_input_rogue --domain N --out FILE.json\n");
    return 2;
  }
  const lola::model::Robot robot = lola::device::load_bus_robot(
      LOLA_SOURCE_DIR "/config/robot/lola.urdf", LOLA_SOURCE_DIR "/config/robot/lola.yaml");
  constexpr int kJoints = 24;

  bus::ParticipantOptions options;
  options.domain_id = args.domain;
  options.qos_file = args.qos;
  options.name = "bad_input_rogue";
  bus::Participant participant(options);
  bus::ShutdownSignal shutdown;

  bus::Writer<msg::DeviceStatePubSubType> device_state(participant, bus::topics::kDeviceState);
  bus::Writer<msg::JointCommandPubSubType> device_command(participant, bus::topics::kDeviceCommand);
  bus::Writer<msg::JointCommandPubSubType> joint_command(participant, bus::topics::kJointCommand);
  bus::Writer<msg::SensorStatePubSubType> sensors(participant, bus::topics::kSensors);
  bus::Writer<msg::InclinationEstimatePubSubType> estimate(participant, bus::topics::kEstimate);
  bus::Writer<msg::WalkingPlanPubSubType> plan(participant, bus::topics::kPlan);
  bus::Writer<msg::ExecutedModificationPubSubType> modification(participant,
                                                                bus::topics::kModification);
  bus::Writer<msg::StabilizerOutputPubSubType> stabilizer(participant, bus::topics::kStabilizer);
  bus::Writer<msg::UserCommandPubSubType> user_command(participant, bus::topics::kUserCommand);
  bus::Writer<msg::PushCommandPubSubType> push(participant, bus::topics::kPush);
  bus::Writer<msg::SimControlPubSubType> sim_control(participant, bus::topics::kSimControl);
  bus::Writer<msg::GroundTruthPubSubType> truth(participant, bus::topics::kTruth);
  bus::Writer<msg::HealthPubSubType> health_writer(participant, bus::topics::kHealth);

  bus::Reader<msg::HealthPubSubType> health(participant, bus::topics::kHealth, shutdown);
  bus::Reader<msg::SensorStatePubSubType> sensors_in(participant, bus::topics::kSensors, shutdown,
                                                     bus::profiles::kStreamLatest);
  // Every device/command sample, the hal's and ours; ours are told apart by their writer.
  bus::Reader<msg::JointCommandPubSubType> device_command_in(
      participant, bus::topics::kDeviceCommand, shutdown, bus::profiles::kStream);

  HealthBoard board;
  std::atomic<uint64_t> now_tick{0};
  std::atomic<long> commands_seen{0}, commands_bad{0};
  std::string first_bad_command;
  std::mutex bad_mutex;
  std::atomic<bool> watching{true};
  std::thread watcher([&] {
    msg::Health h;
    msg::SensorState s;
    msg::JointCommand c;
    eprosima::fastdds::dds::SampleInfo info;
    const auto own_commands = device_command.dds()->guid();
    const auto own_sensors = sensors.dds()->guid();
    // A valid sample of another writer than `own` (the graph's, not ours).
    auto foreign = [&info](const eprosima::fastrtps::rtps::GUID_t& own) {
      return info.valid_data &&
             eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle) != own;
    };
    while (watching.load()) {
      while (health.take_one(h))
        board.update(h);
      // The graph's time from the hal's samples only: our own future_tick sample would move
      // it 100000 ticks ahead, and the second round's stale ticks with it.
      while (sensors_in.dds()->take_next_sample(&s, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        if (foreign(own_sensors)) now_tick = std::max<uint64_t>(now_tick.load(), s.tick());
      while (device_command_in.dds()->take_next_sample(&c, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!foreign(own_commands)) continue;
        ++commands_seen;
        std::string problem;
        for (int j = 0; j < kJoints && problem.empty(); ++j) {
          const auto& limits = robot.model.joints()[j].limits;
          const double q = c.position()[j], v = c.velocity()[j];
          if (!std::isfinite(q) || !std::isfinite(v))
            problem = "joint " + std::to_string(j) + " not finite";
          else if (q < limits.lower - 0.05 || q > limits.upper + 0.05)
            problem = "joint " + std::to_string(j) + " position " + std::to_string(q) +
                      " outside its range";
          else if (std::abs(v) > 1.5 * limits.velocity)
            problem = "joint " + std::to_string(j) + " velocity " + std::to_string(v);
        }
        if (c.mode() > msg::JointCommand_Constants::MODE_DAMP) problem = "mode out of range";
        if (!problem.empty()) {
          ++commands_bad;
          std::lock_guard<std::mutex> lock(bad_mutex);
          if (first_bad_command.empty())
            first_bad_command = "tick " + std::to_string(c.tick()) + ": " + problem;
        }
      }
      std::this_thread::sleep_for(1ms);
    }
  });

  // Wait for the graph to run (a sensors sample), then for a full health picture.
  const auto started = std::chrono::steady_clock::now();
  while (now_tick.load() < 200) {
    if (std::chrono::steady_clock::now() - started > 120s) {
      std::fprintf(stderr, "bad_input_rogue: no sensors sample past tick 200 within 120 s\n");
      watching = false;
      watcher.join();
      return 1;
    }
    std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(500ms);
  const auto before = board.snapshot();
  std::printf("bad_input_rogue: attacking at tick %llu\n",
              static_cast<unsigned long long>(now_tick.load()));
  std::fflush(stdout);

  // topic -> kind -> count sent
  std::map<std::string, std::map<std::string, int>> sent;
  std::vector<Kind> kinds;
  for (Kind k :
       {Kind::kNaN, Kind::kInf, Kind::kWrongSize, Kind::kStale, Kind::kFuture, Kind::kOutOfLimit})
    if (("," + args.kinds + ",").find(std::string(",") + name_of(k) + ",") != std::string::npos)
      kinds.push_back(k);
  const Eigen::VectorXd& nominal = robot.description.nominal_posture();
  auto tick_for = [&](Kind k) {
    const uint64_t now = now_tick.load();
    if (k == Kind::kStale) return stale(now);
    if (k == Kind::kFuture) return now + kFutureTicks;
    return now;  // the current tick: only its content is bad
  };
  auto bad_value = [](Kind k, double good, double limit) {
    switch (k) {
      case Kind::kNaN:
        return kNotANumber;
      case Kind::kInf:
        return kInfinity;
      case Kind::kOutOfLimit:
        return limit;
      default:
        return good;
    }
  };
  // --topics: "all", or a list of TOPIC or TOPIC:KIND+KIND (that topic gets only those kinds).
  auto use = [&](const char* topic, Kind k) {
    if (args.topics == "all") return true;
    std::size_t begin = 0;
    while (begin <= args.topics.size()) {
      const std::size_t end = std::min(args.topics.find(',', begin), args.topics.size());
      const std::string entry = args.topics.substr(begin, end - begin);
      const std::size_t colon = entry.find(':');
      if (entry.substr(0, colon) == topic)
        return colon == std::string::npos ||
               ("+" + entry.substr(colon + 1) + "+").find(std::string("+") + name_of(k) + "+") !=
                   std::string::npos;
      begin = end + 1;
    }
    return false;
  };
  auto pause = [&] { std::this_thread::sleep_for(std::chrono::milliseconds(args.period_ms)); };

  for (int round = 0; round < args.rounds; ++round) {
    for (Kind k : kinds) {
      const uint64_t t = tick_for(k);
      // device/state: the hal's input (second writer beside the device)
      if (use("device/state", k) && k != Kind::kWrongSize) {  // fixed-size arrays only
        msg::DeviceState s{};
        s.tick(t);
        s.stamp_ns(static_cast<int64_t>(t) * 1000000);
        for (int j = 0; j < kJoints; ++j)
          s.joint_position()[j] = nominal[j];
        s.joint_position()[3] = bad_value(k, nominal[3], 10.0);  // a knee at 10 rad
        s.imu_orientation() = {1, 0, 0, 0};
        s.imu_linear_acceleration() = {0, 0, bad_value(k, 9.81, 1e4)};
        for (int f = 0; f < 2; ++f)
          s.foot_wrench()[f].force() = {0, 0, 290};
        device_state.publish(s);
        ++sent["device/state"][name_of(k)];
      }
      // control/joint_command: the hal's other input; device/command: the device's input
      if (k != Kind::kWrongSize) {
        msg::JointCommand c{};
        c.tick(k == Kind::kStale || k == Kind::kFuture ? t : t + 1);
        c.state_tick(k == Kind::kStale || k == Kind::kFuture ? t - 1 : t);
        c.sequence_number(0xBAD00000u + static_cast<uint32_t>(round));
        c.mode(msg::JointCommand_Constants::MODE_POSITION);
        for (int j = 0; j < kJoints; ++j)
          c.position()[j] = nominal[j];
        c.position()[3] = bad_value(k, nominal[3], 10.0);
        c.velocity()[3] = bad_value(k, 0.0, 0.0);
        if (k == Kind::kStale || k == Kind::kFuture) c.position()[3] = nominal[3] + 0.5;  // a jump
        if (use("control/joint_command", k)) {
          joint_command.publish(c);
          ++sent["control/joint_command"][name_of(k)];
        }
        if (use("device/command", k)) {
          device_command.publish(c);
          ++sent["device/command"][name_of(k)];
        }
      }
      // sensors: observer, mpc_stabilizer, local_stabilizer_ik
      if (use("sensors", k) && k != Kind::kWrongSize) {
        msg::SensorState s{};
        s.tick(t);
        s.stamp_ns(static_cast<int64_t>(t) * 1000000);
        s.valid(0xF);
        for (int j = 0; j < kJoints; ++j)
          s.joint_position()[j] = nominal[j];
        s.joint_position()[3] = bad_value(k, nominal[3], 10.0);
        s.inclination() = {bad_value(k, 0.0, 3.0), 0.0};
        s.imu_orientation() = {1, 0, 0, 0};
        s.foot_contact() = {true, true};
        s.total_normal_force(bad_value(k, 580.0, -1e6));
        sensors.publish(s);
        ++sent["sensors"][name_of(k)];
      }
      // estimate: mpc_stabilizer, local_stabilizer_ik
      if (use("estimate", k) && k != Kind::kWrongSize) {
        msg::InclinationEstimate e{};
        e.tick(t);
        e.stamp_ns(static_cast<int64_t>(t) * 1000000);
        e.valid(true);
        e.state_x()[1] = bad_value(k, 0.0, 3.0);  // phi
        e.state_y()[1] = bad_value(k, 0.0, -3.0);
        for (int i = 0; i < 5; ++i)
          e.covariance_x()[i * 6] = e.covariance_y()[i * 6] = 1e-6;
        estimate.publish(e);
        ++sent["estimate"][name_of(k)];
      }
      // plan: observer, mpc_stabilizer, local_stabilizer_ik, recorder
      if (use("plan", k)) {
        msg::WalkingPlan p{};
        p.tick(t);
        p.stamp_ns(static_cast<int64_t>(t) * 1000000);
        p.revision(0xBAD00000u + static_cast<uint32_t>(round * 10 + static_cast<int>(k)));
        p.start_tick(k == Kind::kStale || k == Kind::kFuture ? t : now_tick.load());
        p.step_time_s(bad_value(k, 0.8, -1.0));
        p.double_support_ratio(0.2);
        p.com_height_m(bad_value(k, 0.9, 50.0));
        if (k == Kind::kWrongSize) {
          p.segments().resize(0);  // a plan without a single segment
          p.footsteps().resize(64);
        } else {
          p.segments().resize(1);
          p.footsteps().resize(1);
        }
        plan.publish(p);
        ++sent["plan"][name_of(k)];
      }
      // control/modification: planner (re-anchoring), mpc_stabilizer, observer
      if (use("control/modification", k) && k != Kind::kWrongSize) {
        msg::ExecutedModification m{};
        m.tick(t);
        m.stamp_ns(static_cast<int64_t>(t) * 1000000);
        m.fade(bad_value(k, 1.0, 7.0));
        m.com_offset() = {bad_value(k, 0.0, 5.0), 0.0};
        m.touchdown_count(1000 + static_cast<uint32_t>(round));
        m.touchdown_tick(t);
        m.touchdown_position() = {bad_value(k, 0.0, 100.0), 0.0, 0.0};
        modification.publish(m);
        ++sent["control/modification"][name_of(k)];
      }
      // stabilizer: local_stabilizer_ik
      if (use("stabilizer", k)) {
        msg::StabilizerOutput o{};
        o.tick(t);
        o.stamp_ns(static_cast<int64_t>(t) * 1000000);
        o.apply_tick(k == Kind::kStale || k == Kind::kFuture ? t : now_tick.load() + 4);
        o.mode(msg::StabilizerOutput_Constants::MODE_MPC);
        o.step_offset() = {bad_value(k, 0.0, 2.0), 0.0};
        o.u_step_s(0.003);
        const std::size_t n = k == Kind::kWrongSize ? 3 : 267;
        o.u_x().assign(n, bad_value(k, 0.0, 100.0));
        o.u_y().assign(k == Kind::kWrongSize ? 512 : 267, 0.0);
        stabilizer.publish(o);
        ++sent["stabilizer"][name_of(k)];
      }
      // user/command: planner
      if (use("user/command", k)) {
        msg::UserCommand u{};
        u.tick(t);
        u.stamp_ns(static_cast<int64_t>(t) * 1000000);
        u.sequence_number(0xBAD00000u + static_cast<uint32_t>(round * 10 + static_cast<int>(k)));
        u.mode(k == Kind::kWrongSize ? msg::UserCommand_Constants::FOOTSTEPS
                                     : msg::UserCommand_Constants::WALK);
        u.velocity() = {bad_value(k, 0.0, 20.0), 0.0, 0.0};
        if (k == Kind::kStale || k == Kind::kFuture) u.velocity() = {0.0, 0.0, 50.0};
        // FOOTSTEPS without footsteps
        user_command.publish(u);
        ++sent["user/command"][name_of(k)];
      }
      // sim/push: the simulator
      if (use("sim/push", k) && k != Kind::kWrongSize) {
        msg::PushCommand p{};
        p.tick(t);
        p.stamp_ns(static_cast<int64_t>(t) * 1000000);
        p.id(0xBAD00000u + static_cast<uint32_t>(round * 10 + static_cast<int>(k)));
        p.link(k == Kind::kOutOfLimit ? "no_such_link" : "pelvis");
        p.force() = {bad_value(k, 0.0, 1e7), 0.0, 0.0};
        p.start_tick(k == Kind::kStale || k == Kind::kFuture ? t : now_tick.load());
        p.duration_s(k == Kind::kStale || k == Kind::kFuture ? 0.0 : 0.1);
        push.publish(p);
        ++sent["sim/push"][name_of(k)];
      }
      // sim/control: the simulator (bad enums; never a valid RESET or SHUTDOWN)
      if (use("sim/control", k) &&
          (k == Kind::kOutOfLimit || k == Kind::kStale || k == Kind::kFuture)) {
        msg::SimControl s{};
        s.tick(t);
        s.sequence_number(0xBAD00000u + static_cast<uint32_t>(round * 10 + static_cast<int>(k)));
        s.command(k == Kind::kOutOfLimit ? 200 : msg::SimControl_Constants::RUN);
        s.time_mode(k == Kind::kOutOfLimit ? 200 : 201);
        sim_control.publish(s);
        ++sent["sim/control"][name_of(k)];
      }
      // sim/truth: the scenario player and the recorder (tests and metrics only)
      if (use("sim/truth", k) && k != Kind::kWrongSize) {
        msg::GroundTruth g{};
        g.tick(t);
        g.stamp_ns(static_cast<int64_t>(t) * 1000000);
        truth.publish(g);
        ++sent["sim/truth"][name_of(k)];
      }
      // health: monitors only; under a name no component has
      if (use("health", k)) {
        msg::Health h{};
        h.component_name("bad_input_rogue");
        h.tick(t);
        h.state(k == Kind::kOutOfLimit ? 250 : 1);
        h.counters().resize(k == Kind::kWrongSize ? 32 : 1);
        health_writer.publish(h);
        ++sent["health"][name_of(k)];
      }
      pause();
    }
  }
  // What "rejected" means per topic: the consumer's refusal counter grew by at least the
  // malformed samples sent there (every one is malformed: none may be accepted). Topics
  // without an entry have no consumer that acts on them (health) or no counter yet (README).
  struct Expectation {
    const char* topic;
    const char* component;
    const char* counter;
  };
  const Expectation expectations[] = {
      {"device/state", "lola_hal",
       "samples_rejected+samples_duplicate+samples_stray"},  // a tick seen is dropped unread
      // sensors: every consumer refuses bad content and a tick that does not continue the
      // hal's stream.
      {"sensors", "lola_local_stabilizer_ik", "samples_invalid+samples_stray"},
      {"sensors", "lola_observer", "samples_invalid+samples_stray"},
      {"sensors", "lola_mpc_stabilizer", "samples_invalid+samples_stray"},
      {"control/joint_command", "lola_hal", "commands_rejected"},
      {"device/command", "lola_sim", "commands_rejected+commands_stale"},
      {"plan", "lola_observer", "plans_refused"},
      {"plan", "lola_mpc_stabilizer", "plans_refused"},
      {"plan", "lola_local_stabilizer_ik", "plans_refused"},
      {"plan", "lola_record", "plans_refused"},
      {"user/command", "lola_planner", "commands_rejected"},
      {"sim/push", "lola_sim", "pushes_rejected"},
      {"stabilizer", "lola_local_stabilizer_ik", "stabilizer_rejected"},
  };
  using Snapshot = std::map<std::string, std::map<std::string, int64_t>>;
  auto delta_of = [&](const Snapshot& after, const std::string& component,
                      const std::string& counter) -> int64_t {
    int64_t now = 0, base = 0;
    if (auto c = after.find(component); c != after.end())
      if (auto v = c->second.find(counter); v != c->second.end()) now = v->second;
    if (auto c = before.find(component); c != before.end())
      if (auto v = c->second.find(counter); v != c->second.end()) base = v->second;
    return now - base;
  };
  struct Check {
    const Expectation* expectation;
    int sent;
    int64_t delta;
    bool ok() const { return delta >= sent; }
  };
  auto check_all = [&](const Snapshot& after) {
    std::vector<Check> result;
    for (const Expectation& e : expectations) {
      auto topic = sent.find(e.topic);
      if (topic == sent.end()) continue;
      int total = 0;
      for (const auto& [kind, n] : topic->second)
        total += n;
      int64_t d = 0;  // "a+b": the sum of the counters' changes
      for (std::size_t begin = 0; begin <= std::strlen(e.counter);) {
        const std::string rest = e.counter + begin;
        const std::size_t plus = rest.find('+');
        d += delta_of(after, e.component, rest.substr(0, plus));
        begin += plus == std::string::npos ? rest.size() + 1 : plus + 1;
      }
      result.push_back({&e, total, d});
    }
    return result;
  };
  // The last health reports (10 Hz) after the attack. Under load a lockstep graph runs
  // slower than the wall clock, so the refusals may take longer than one report to show:
  // wait until every counter has caught up, up to kSettle. Waiting longer cannot turn an
  // accepted sample into a refused one, so the verdict is not weakened by it.
  constexpr std::chrono::milliseconds kMinSettle = 1500ms, kSettle = 15s;
  const auto attack_end = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(kMinSettle);
  Snapshot after = board.snapshot();
  std::vector<Check> results = check_all(after);
  auto all_ok = [](const std::vector<Check>& r) {
    return std::all_of(r.begin(), r.end(), [](const Check& c) { return c.ok(); });
  };
  while (!all_ok(results) && std::chrono::steady_clock::now() - attack_end < kSettle) {
    std::this_thread::sleep_for(100ms);
    after = board.snapshot();
    results = check_all(after);
  }
  std::printf("bad_input_rogue: counters read %.1f s after the attack, at tick %llu\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - attack_end).count(),
              static_cast<unsigned long long>(now_tick.load()));
  watching = false;
  watcher.join();

  std::string checks;
  bool all_rejected = true;
  for (const Check& c : results) {
    const Expectation& e = *c.expectation;
    all_rejected = all_rejected && c.ok();
    checks += std::string(checks.empty() ? "" : ",") + "\n    {\"topic\": \"" + e.topic +
              "\", \"counter\": \"" + e.component + "." + e.counter +
              "\", \"sent\": " + std::to_string(c.sent) +
              ", \"delta\": " + std::to_string(c.delta) +
              ", \"ok\": " + (c.ok() ? "true" : "false") + "}";
    std::printf("bad_input_rogue: %-22s %s.%s +%lld for %d sent: %s\n", e.topic, e.component,
                e.counter, static_cast<long long>(c.delta), c.sent, c.ok() ? "ok" : "NOT REJECTED");
  }

  // Write everything: what was sent, every counter's change, the device/command check.
  std::ofstream out(args.out);
  out << "{\n  \"sent\": {";
  bool first = true;
  for (const auto& [topic, by_kind] : sent) {
    out << (first ? "" : ",") << "\n    \"" << topic << "\": {";
    bool f2 = true;
    for (const auto& [kind, n] : by_kind) {
      out << (f2 ? "" : ", ") << "\"" << kind << "\": " << n;
      f2 = false;
    }
    out << "}";
    first = false;
  }
  out << "\n  },\n  \"counter_deltas\": {";
  first = true;
  for (const auto& [component, counters] : after) {
    out << (first ? "" : ",") << "\n    \"" << component << "\": {";
    bool f2 = true;
    for (const auto& [name, value] : counters) {
      int64_t base = 0;
      if (auto c = before.find(component); c != before.end())
        if (auto v = c->second.find(name); v != c->second.end()) base = v->second;
      out << (f2 ? "" : ", ") << "\"" << name << "\": " << (value - base);
      f2 = false;
    }
    out << "}";
    first = false;
  }
  out << "\n  },\n  \"checks\": [" << checks
      << "\n  ],\n  \"device_commands_seen\": " << commands_seen.load()
      << ",\n  \"device_commands_bad\": " << commands_bad.load()
      << ",\n  \"first_bad_device_command\": \"" << first_bad_command << "\"\n}\n";
  std::printf("bad_input_rogue: done; %ld device commands checked, %ld bad\n", commands_seen.load(),
              commands_bad.load());
  return commands_bad.load() == 0 && all_rejected ? 0 : 1;
}
