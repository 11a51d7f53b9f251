// The device swap (issue 6): deploy/graphs/hw.yaml differs from sim.yaml only in its device
// entries, and a scenario played over the robot link (the simulator as the robot, the wire
// protocol over loopback UDP, lola_hardware_bridge as the device) agrees with the same
// scenario on the simulator's DDS device topics; a bridge killed mid-run is respawned and the
// loop resumes, the robot holding (then damping) and the hal forwarding nothing meanwhile.
#include <gtest/gtest.h>
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lola/test/compose_run.hpp"
#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"

namespace {

using namespace std::chrono_literals;

const std::string kGraphs = std::string(LOLA_SOURCE_DIR) + "/deploy/graphs/";

std::string dump(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

std::vector<std::string> strings(const YAML::Node& seq) {
  std::vector<std::string> out;
  for (const auto& item : seq)
    out.push_back(item.as<std::string>());
  return out;
}

TEST(HardwareGraph, OnlyTheDeviceEntriesDifferFromTheSimGraph) {
  const YAML::Node sim = YAML::LoadFile(kGraphs + "sim.yaml");
  const YAML::Node hw = YAML::LoadFile(kGraphs + "hw.yaml");
  // The vars: sim.yaml's, unchanged, plus the device side's own link_* fault knobs.
  for (const auto& v : sim["vars"])
    EXPECT_EQ(dump(v.second), dump(hw["vars"][v.first.as<std::string>()])) << v.first;
  for (const auto& v : hw["vars"]) {
    const std::string key = v.first.as<std::string>();
    if (!sim["vars"][key]) {
      EXPECT_EQ(key.rfind("link_", 0), 0u) << key << " is not a device var";
    }
  }
  // Every component but the device side is the same: executable, args, config files,
  // dependencies, readiness, restart policy.
  std::set<std::string> sim_names, hw_names;
  for (const auto& c : sim["components"])
    sim_names.insert(c.first.as<std::string>());
  for (const auto& c : hw["components"])
    hw_names.insert(c.first.as<std::string>());
  for (const std::string& name : sim_names) {
    ASSERT_TRUE(hw["components"][name]) << name << " is missing from hw.yaml";
    if (name == "sim") continue;
    EXPECT_EQ(dump(sim["components"][name]), dump(hw["components"][name])) << name;
  }
  // hw.yaml adds the bridge and nothing else.
  std::set<std::string> added;
  std::set_difference(hw_names.begin(), hw_names.end(), sim_names.begin(), sim_names.end(),
                      std::inserter(added, added.end()));
  EXPECT_EQ(added, (std::set<std::string>{"bridge"}));
  EXPECT_EQ(hw["components"]["bridge"]["executable"].as<std::string>(), "lola_hardware_bridge");
  // The device entry: the same simulator with the same config and flags, plus the link's.
  const YAML::Node s = sim["components"]["sim"], h = hw["components"]["sim"];
  EXPECT_EQ(s["executable"].as<std::string>(), h["executable"].as<std::string>());
  for (const char* key : {"ready", "restart", "required"})
    EXPECT_EQ(dump(s[key]), dump(h[key])) << key;
  const auto sim_args = strings(s["args"]), hw_args = strings(h["args"]);
  ASSERT_GT(hw_args.size(), sim_args.size());
  EXPECT_TRUE(std::equal(sim_args.begin(), sim_args.end(), hw_args.begin()));
  const std::vector<std::string> extra(hw_args.begin() + static_cast<long>(sim_args.size()),
                                       hw_args.end());
  EXPECT_EQ(extra.at(0), "--device");
  EXPECT_EQ(extra.at(1).rfind("udp://", 0), 0u) << extra.at(1);
}

using lola::test::metrics_of;

double max_inclination_deg(const lola::test::Json& m) {
  const auto& a = m["max_abs_inclination_deg"];
  return std::max(a["x"].as_number(), a["y"].as_number());
}

/// The warning lines of every component log of the one run under `runs_dir`.
std::string warnings_of(const std::string& runs_dir) {
  std::string out;
  for (const std::string& run : lola::test::list_dir(runs_dir)) {
    for (const std::string& file : lola::test::list_dir(runs_dir + "/" + run)) {
      if (file.size() < 4 || file.compare(file.size() - 4, 4, ".log") != 0) continue;
      std::stringstream in(lola::test::read_file(runs_dir + "/" + run + "/" + file).value_or(""));
      std::string line;
      while (std::getline(in, line))
        if (line.find(" warn: ") != std::string::npos) out += run + "/" + file + ": " + line + "\n";
    }
  }
  return out;
}

/// Plays `scenario` over the bridge (domain 95) and on the simulator graph (domain 96), in
/// lockstep, and checks that they agree: fell the same (not at all), max inclination (the
/// larger of x and y) within 10 % (the figure), and, stronger, the same motion: the
/// wire protocol carries every value as f64 and both device paths apply the newest command
/// for a tick, so the simulator's truth log is the same to the last digit. (Before, the DDS
/// path applied the first command for a tick, the hal's hold at tick 1, and the two runs
/// differed by one command: max inclination 8.1 / 8.7 deg here, 8.1 / 7.0 on CI.)
void expect_agreement(const std::string& scenario) {
  lola::test::TempDir out("hardware_bridge");
  const auto hw =
      lola::test::compose_run(LOLA_SOURCE_DIR, LOLA_BIN_DIR, 95,
                              {"--scenario", scenario, "--device", "hw", "--no-plots", "--out",
                               out.path() + "/hw", "--runs-dir", out.path() + "/runs_hw"},
                              280s);
  ASSERT_TRUE(hw.status) << hw.out << hw.err;
  ASSERT_TRUE(hw.status->success()) << hw.status->describe() << "\n" << hw.out << hw.err;
  EXPECT_NE(hw.out.find("device hw"), std::string::npos) << hw.out;
  const auto sim =
      lola::test::compose_run(LOLA_SOURCE_DIR, LOLA_BIN_DIR, 96,
                              {"--scenario", scenario, "--no-plots", "--out", out.path() + "/sim",
                               "--runs-dir", out.path() + "/runs_sim"},
                              280s);
  ASSERT_TRUE(sim.status) << sim.out << sim.err;
  ASSERT_TRUE(sim.status->success()) << sim.status->describe() << "\n" << sim.out << sim.err;

  const lola::test::Json m_hw = metrics_of(out.path() + "/hw");
  const lola::test::Json m_sim = metrics_of(out.path() + "/sim");
  EXPECT_FALSE(m_hw["fell"].as_bool());
  EXPECT_EQ(m_hw["fell"].as_bool(), m_sim["fell"].as_bool());
  EXPECT_EQ(m_hw["ticks"].as_int(), m_sim["ticks"].as_int());
  EXPECT_EQ(m_hw["samples_missed"].as_int(), 0);
  const double i_hw = max_inclination_deg(m_hw), i_sim = max_inclination_deg(m_sim);
  EXPECT_NEAR(i_hw, i_sim, 0.1 * i_sim)
      << "max inclination over the bridge " << i_hw << " deg, on the simulator " << i_sim << " deg";
  const auto log_hw = lola::test::read_file(out.path() + "/hw/log.csv");
  const auto log_sim = lola::test::read_file(out.path() + "/sim/log.csv");
  ASSERT_TRUE(log_hw && log_sim);
  EXPECT_TRUE(*log_hw == *log_sim)
      << "the truth logs of the two device paths differ; the "
         "warnings of both runs (a lockstep wait that expired "
         "makes a run differ):\n"
      << warnings_of(out.path() + "/runs_hw") << warnings_of(out.path() + "/runs_sim");
  std::cout << "[ metrics  ] " << scenario << ": max inclination " << i_hw
            << " deg over the bridge, " << i_sim << " deg on the simulator\n";

  // The bridge really carried the device: its log has the link and its latency figures.
  const auto runs = lola::test::list_dir(out.path() + "/runs_hw");
  ASSERT_EQ(runs.size(), 1u);
  const std::string run_dir = out.path() + "/runs_hw/" + *runs.begin();
  const auto bridge_log = lola::test::read_file(run_dir + "/bridge.log").value_or("");
  const auto sim_log = lola::test::read_file(run_dir + "/sim.log").value_or("");
  EXPECT_NE(sim_log.find("wire protocol v1 on udp"), std::string::npos) << sim_log;
  const std::size_t at = bridge_log.find("latency STATE frame in -> device/state out");
  ASSERT_NE(at, std::string::npos) << bridge_log;
  std::cout << "[ bridge   ] " << bridge_log.substr(at, bridge_log.find('\n', at) - at) << "\n";
  EXPECT_EQ(bridge_log.find("dropped a STATE frame"), std::string::npos) << bridge_log;
}

TEST(HardwareBridge, StepInPlaceOverTheBridgeAgreesWithTheSimulator) {
  expect_agreement("step_in_place");
}

// The acceptance scenario: stepping in place, pushes of 80 N forward and 60 N to the
// left, the mpc stabilizer on.
TEST(HardwareBridge, PushInPlaceOverTheBridgeAgreesWithTheSimulator) {
  expect_agreement("push_in_place");
}

/// The `link counters: key value key value ...` line a process logs at exit.
std::map<std::string, long long> link_counters(const std::string& log) {
  std::map<std::string, long long> out;
  const std::size_t at = log.rfind("link counters: ");
  if (at == std::string::npos) return out;
  std::istringstream line(log.substr(at + 15, log.find('\n', at) - at - 15));
  std::string key;
  long long value = 0;
  while (line >> key >> value)
    out[key] = value;
  return out;
}

TEST(HardwareBridge, WithOnePercentDroppedAndHalfAPercentCorruptedItStillPasses) {
  lola::test::TempDir out("hardware_bridge");
  const auto hw =
      lola::test::compose_run(LOLA_SOURCE_DIR, LOLA_BIN_DIR, 95,
                              {"--scenario", "step_in_place", "--device", "hw", "--link-fault",
                               "drop=0.01", "--link-fault", "corrupt=0.005", "--no-plots", "--out",
                               out.path() + "/hw", "--runs-dir", out.path() + "/runs"},
                              400s);
  ASSERT_TRUE(hw.status) << hw.out << hw.err;
  ASSERT_TRUE(hw.status->success()) << hw.status->describe() << "\n" << hw.out << hw.err;
  const lola::test::Json m = metrics_of(out.path() + "/hw");
  EXPECT_FALSE(m["fell"].as_bool());
  EXPECT_EQ(m["samples_missed"].as_int(), 0);

  const auto runs = lola::test::list_dir(out.path() + "/runs");
  ASSERT_EQ(runs.size(), 1u);
  const std::string run_dir = out.path() + "/runs/" + *runs.begin();
  auto robot = link_counters(lola::test::read_file(run_dir + "/sim.log").value_or(""));
  auto bridge = link_counters(lola::test::read_file(run_dir + "/bridge.log").value_or(""));
  ASSERT_FALSE(robot.empty()) << "no link counters in sim.log";
  ASSERT_FALSE(bridge.empty()) << "no link counters in bridge.log";
  // About 1 % and 0.5 % of ~20 000 frames each way were injected ...
  EXPECT_GT(robot["injected_dropped"], 100);
  EXPECT_GT(robot["injected_corrupted"], 50);
  EXPECT_GT(bridge["injected_dropped"], 100);
  EXPECT_GT(bridge["injected_corrupted"], 50);
  // ... and each receiver counted that: every corrupted frame as corrupted, and as lost (its
  // sequence number never arrives intact) with every dropped one, up to a frame or two in
  // flight at the shutdown (a fresh-clone run counted 122 of 123 corrupted).
  EXPECT_NEAR(bridge["states_corrupted"], robot["injected_corrupted"], 2);
  EXPECT_NEAR(bridge["states_lost"], robot["injected_dropped"] + robot["injected_corrupted"], 2);
  EXPECT_NEAR(robot["commands_corrupted"], bridge["injected_corrupted"], 2);
  EXPECT_NEAR(robot["commands_lost"], bridge["injected_dropped"] + bridge["injected_corrupted"], 2);
  EXPECT_EQ(bridge["states_duplicated"], 0);
  EXPECT_EQ(robot["commands_duplicated"], 0);
  EXPECT_EQ(robot["commands_rejected"], 0);
}

/// The lines of a compose log (`HH:MM:SS.mmm ...`) with their time of day [s].
struct LogLine {
  double t_s;
  std::string text;
};
std::vector<LogLine> log_lines(const std::string& path) {
  std::vector<LogLine> out;
  std::istringstream in(lola::test::read_file(path).value_or(""));
  std::string line;
  while (std::getline(in, line)) {
    int h = 0, m = 0;
    double sec = 0;
    if (std::sscanf(line.c_str(), "%d:%d:%lf", &h, &m, &sec) == 3)
      out.push_back({h * 3600.0 + m * 60.0 + sec, line});
  }
  return out;
}
/// The first line at or after `after_s` that contains `what`.
const LogLine* first_after(const std::vector<LogLine>& lines, double after_s,
                           const std::string& what) {
  for (const LogLine& l : lines)
    if (l.t_s >= after_s && l.text.find(what) != std::string::npos) return &l;
  return nullptr;
}
/// The tick in "... at tick N".
long long tick_of(const LogLine& l) {
  const std::size_t at = l.text.rfind("at tick ");
  return at == std::string::npos ? -1 : std::atoll(l.text.c_str() + at + 8);
}

// Issue 6: "Bridge killed mid-scenario: the emulated robot holds then damps; hal reports stale
// device data and stops forwarding; compose respawns the bridge and the loop resumes." In
// realtime (in lockstep the robot would wait for the next command instead). Whether the robot
// damps depends on how long the respawn takes against the robot's damp_after_s (0.5 s): the
// test checks the damp whenever the robot went that long without a command.
TEST(HardwareBridge, AKilledBridgeIsRespawnedAndTheLoopResumes) {
  lola::test::TempDir out("hardware_bridge");
  const std::string runs = out.path() + "/runs";
  lola::test::Process compose(
      {{LOLA_SOURCE_DIR "/deploy/compose", "run", "--domain", "78", "--scenario", "step_in_place",
        "--set", "duration_s=12", "--device", "hw", "--realtime", "--no-plots", "--out",
        out.path() + "/hw", "--runs-dir", runs},
       {{"LOLA_COMPOSE_NO_BUILD", "1"}, {"LOLA_BIN_DIR", LOLA_BIN_DIR}}});
  // Kept for the post-mortem if anything below fails.
  struct KeepOnFailure {
    lola::test::TempDir& dir;
    ~KeepOnFailure() {
      if (::testing::Test::HasFailure()) {
        dir.keep();
        std::cout << "[ kept     ] " << dir.path() << "\n";
      }
    }
  } keep_on_failure{out};
  // Stepping for 3 s or more (the scenario player's progress line, about one a second of sim
  // time, sparser on a loaded machine), then the kill.
  const auto stepping = compose.wait_for_line(
      lola::test::Stream::out,
      [](const std::string& l) {
        const std::size_t at = l.find("[scenario] t ");
        return at != std::string::npos && std::atof(l.c_str() + at + 13) >= 3.0;
      },
      180s);
  ASSERT_TRUE(stepping) << compose.transcript();
  // SIGKILL from outside, as a crash would come (not through compose's control socket,
  // whose python verb a machine busy with the realtime graph can take seconds to start).
  const auto dirs = lola::test::list_dir(runs);
  ASSERT_EQ(dirs.size(), 1u);
  const std::string run_dir = runs + "/" + *dirs.begin();
  const std::string bridge_log = lola::test::read_file(run_dir + "/bridge.log").value_or("");
  const std::size_t pid_at = bridge_log.find(", pid ");
  ASSERT_NE(pid_at, std::string::npos) << bridge_log;
  const pid_t bridge_pid = static_cast<pid_t>(std::atoll(bridge_log.c_str() + pid_at + 6));
  ASSERT_GT(bridge_pid, 1);
  ASSERT_EQ(::kill(bridge_pid, SIGKILL), 0) << "pid " << bridge_pid;
  const auto status = compose.wait(300s);
  ASSERT_TRUE(status) << "the run did not end\n" << compose.transcript();

  const auto composed = log_lines(run_dir + "/compose.log");
  const auto robot = log_lines(run_dir + "/sim.log");
  const auto hal = log_lines(run_dir + "/hal.log");
  const LogLine* killed = first_after(composed, 0, "bridge: killed by SIGKILL");
  ASSERT_TRUE(killed) << compose.transcript();
  // Compose respawned it, and the new bridge came up.
  const LogLine* respawned = first_after(composed, killed->t_s, "bridge: started");
  ASSERT_TRUE(respawned) << "the bridge was not respawned\n" << compose.transcript();
  EXPECT_NE(respawned->text.find("(restart 1)"), std::string::npos) << respawned->text;
  const LogLine* ready = first_after(composed, respawned->t_s, "bridge: ready");
  ASSERT_TRUE(ready) << compose.transcript();
  // Times in these logs are when compose read a line (a busy machine delays that), so the
  // robot's events are taken in their own log's order: position control again after the
  // respawn, and before it the hold (and the damp) of the kill.
  const LogLine* resumed = first_after(robot, respawned->t_s, "drives: position at tick");
  ASSERT_TRUE(resumed) << "the loop did not resume\n"
                       << lola::test::read_file(run_dir + "/sim.log").value_or("");
  const LogLine* hold = nullptr;
  const LogLine* damp = nullptr;
  for (const LogLine& l : robot) {
    if (&l == resumed) break;
    if (l.text.find("drives: hold at tick") != std::string::npos) hold = &l, damp = nullptr;
    if (l.text.find("drives: damp at tick") != std::string::npos) damp = &l;
  }
  ASSERT_TRUE(hold) << "the robot did not hold\n"
                    << lola::test::read_file(run_dir + "/sim.log").value_or("");
  const long long without_commands = tick_of(*resumed) - tick_of(*hold);
  if (without_commands > 500) {  // the robot's damp_after_s (config/lola_sim.yaml)
    ASSERT_TRUE(damp) << without_commands << " ticks without a command and no damp";
    EXPECT_NEAR(static_cast<double>(tick_of(*damp) - tick_of(*hold)), 480.0, 30.0) << damp->text;
  } else {
    EXPECT_FALSE(damp) << "a damp after only " << without_commands << " ticks";
  }
  // The hal saw the device data stop and forwarded nothing: its first state change after the
  // kill is stale (20 ms after the last sample), and it is OK again once the new bridge's
  // data flows. (That can be before compose logs the new bridge's READY line: over UDP the
  // hal was OK again in the same millisecond, so the state at READY proves nothing.)
  const LogLine* hal_state = first_after(hal, killed->t_s, "health: ");
  ASSERT_TRUE(hal_state) << lola::test::read_file(run_dir + "/hal.log").value_or("");
  EXPECT_NE(hal_state->text.find("health: stale (no fresh device/state"), std::string::npos)
      << "the hal's first state after the kill: " << hal_state->text;
  const LogLine* hal_ok = first_after(hal, hal_state->t_s, "health: ok");
  EXPECT_TRUE(hal_ok) << "the hal did not recover";
  if (hal_ok) {
    EXPECT_GE(hal_ok->t_s, respawned->t_s) << "OK again before the new bridge started";
  }
  const lola::test::Json m = metrics_of(out.path() + "/hw");
  std::cout << "[ figures  ] bridge killed at " << killed->text.substr(0, 12)
            << ": respawned after " << respawned->t_s - killed->t_s << " s, ready after "
            << ready->t_s - killed->t_s << " s; the robot held at tick " << tick_of(*hold)
            << (damp && damp->t_s < resumed->t_s
                    ? ", damped at tick " + std::to_string(tick_of(*damp))
                    : std::string(", no damp"))
            << ", position control again at tick " << tick_of(*resumed) << " (" << without_commands
            << " ticks without a command); fell " << (m["fell"].as_bool() ? "yes" : "no") << "\n";
}

}  // namespace
