// Integration tests of deploy/compose: real processes (the bus probe, /bin/sh), a real DDS
// domain per test, the launcher's own files (state.json, compose.log) as the evidence.
// Every wait has a deadline; TearDown stops whatever a test started.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"
#include "lola/test/wait.hpp"

namespace {

using lola::test::Json;
using lola::test::Process;
using lola::test::Stream;
using lola::test::wait_until;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kCompose = std::string(LOLA_SOURCE_DIR) + "/deploy/compose";
const std::string kGraphs = COMPOSE_TEST_GRAPHS;
const std::string kRunId = "test-run";
const std::set<std::string> kFastDdsPrefixes = {"fastrtps_", "fast_datasharing_", "sem.fastrtps_",
                                                "sem.fast_datasharing_"};

// Each test has its own DDS domain, so tests that run in parallel never see each other's
// probes: 150-199 are the compose tests' (tests/CMakeLists.txt), outside compose's automatic
// pool (10-99).
enum Domain : int {
  kGatingDomain = 150,
  kRespawnDomain,
  kRequiredDomain,
  kShutdownDomain,
  kRestartDomain,
  kMalformedDomain,
};

// "received" of a ping's "STAT sent=N received=M" line on compose's console.
std::optional<long long> ping_received(const std::string& line) {
  if (line.rfind("[ping]", 0) != 0) return std::nullopt;
  const auto stat = line.find("STAT sent=");
  const auto received = line.find("received=", stat);
  if (stat == std::string::npos || received == std::string::npos) return std::nullopt;
  return std::stoll(line.substr(received + 9));
}

std::set<std::string> fastdds_shm_files() {
  std::set<std::string> files;
  for (const auto& prefix : kFastDdsPrefixes) {
    for (const auto& name : lola::test::list_dir("/dev/shm", prefix))
      files.insert(name);
  }
  return files;
}

// The /dev/shm files that some live process has open or mapped: another program's, once every
// process of the run under test has ended.
std::set<std::string> shm_files_in_use() {
  std::set<std::string> in_use;
  const std::string shm = "/dev/shm/";
  for (const auto& pid : lola::test::list_dir("/proc")) {
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    for (const auto& fd : lola::test::list_dir("/proc/" + pid + "/fd")) {
      std::error_code error;
      const auto target = std::filesystem::read_symlink("/proc/" + pid + "/fd/" + fd, error);
      if (!error && target.string().rfind(shm, 0) == 0) in_use.insert(target.filename());
    }
    std::istringstream maps(lola::test::read_file("/proc/" + pid + "/maps").value_or(""));
    for (std::string line; std::getline(maps, line);) {
      const auto path = line.find(shm);
      if (path != std::string::npos) in_use.insert(line.substr(path + shm.size()));
    }
  }
  return in_use;
}

class ComposeTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (compose_ && !compose_->wait(milliseconds(0))) {
      compose_->send_signal(SIGINT);
      if (!compose_->wait(seconds(20))) ADD_FAILURE() << "compose ignored SIGINT for 20 s";
    }
    // Whatever is still running with this run's directory in its environment was started by
    // this test: compose hands LOLA_RUN_DIR to every component.
    for (pid_t pid : lola::test::processes_mentioning(run_dir())) {
      ADD_FAILURE() << "pid " << pid << " of this run was still running; killing it";
      kill(pid, SIGKILL);
    }
    if (HasFailure()) {
      temp_.keep();
      std::cerr << "run files kept in " << run_dir() << "\n";
      if (compose_) std::cerr << "compose output:\n" << compose_->transcript();
    }
  }

  std::string runs_dir() const { return temp_.path() + "/runs"; }
  std::string run_dir() const { return runs_dir() + "/" + kRunId; }

  static Process::Options compose_options(std::vector<std::string> args) {
    Process::Options options;
    options.argv = {kCompose};
    options.argv.insert(options.argv.end(), args.begin(), args.end());
    options.env = {{"LOLA_COMPOSE_NO_BUILD", "1"}, {"LOLA_BIN_DIR", LOLA_BIN_DIR}};
    return options;
  }

  // `compose up` of a test graph, in the background.
  void up(const std::string& graph, Domain domain, const std::vector<std::string>& vars = {}) {
    std::vector<std::string> args = {"up",
                                     "--graph",
                                     kGraphs + "/" + graph,
                                     "--domain",
                                     std::to_string(domain),
                                     "--runs-dir",
                                     runs_dir(),
                                     "--run-id",
                                     kRunId};
    for (const auto& var : vars) {
      args.push_back("--var");
      args.push_back(var);
    }
    compose_ = std::make_unique<Process>(compose_options(args));
  }

  // One of the verbs that talk to the running compose from another shell.
  lola::test::RunResult outside(std::vector<std::string> args) {
    args.insert(args.end(), {"--runs-dir", runs_dir(), "--run-id", kRunId});
    return lola::test::run(compose_options(args), seconds(60));
  }

  std::optional<Json> state() const {
    const auto text = lola::test::read_file(run_dir() + "/state.json");
    if (!text) return std::nullopt;
    return Json::parse(*text);  // written by rename, so never half a file
  }

  // The component's entry in state.json once `condition` holds for it.
  std::optional<Json> wait_for_component(const std::string& name,
                                         const std::function<bool(const Json&)>& condition,
                                         milliseconds timeout) const {
    std::optional<Json> found;
    wait_until(
        [&] {
          const auto current = state();
          if (!current || !(*current)["components"].contains(name)) return false;
          if (!condition((*current)["components"][name])) return false;
          found = (*current)["components"][name];
          return true;
        },
        timeout);
    return found;
  }

  static bool is_ready(const Json& component) { return component["state"].as_string() == "ready"; }

  // Waits for a ping STAT line after line `from` whose received count exceeds `above`.
  std::optional<lola::test::LineMatch> wait_for_echoes(long long above, std::size_t from,
                                                       milliseconds timeout) const {
    return compose_->wait_for_line(
        Stream::out,
        [above](const std::string& line) {
          const auto received = ping_received(line);
          return received && *received > above;
        },
        timeout, from);
  }

  lola::test::TempDir temp_{"lola-compose-test-"};
  std::unique_ptr<Process> compose_;
};

TEST_F(ComposeTest, TwoProbesComeUpInDependencyOrderAndEcho) {
  up("two_probes.yaml", kGatingDomain, {"count=3000"});
  const auto status = compose_->wait(seconds(60));
  ASSERT_TRUE(status) << "the ping (exits_graph) did not end the graph within 60 s";
  EXPECT_TRUE(status->success()) << status->describe();

  // Gating: ping was started only after pong had printed READY.
  const auto final_state = state();
  ASSERT_TRUE(final_state);
  const Json& pong = (*final_state)["components"]["pong"];
  const Json& ping = (*final_state)["components"]["ping"];
  ASSERT_FALSE(pong["ready_at"].is_null());
  ASSERT_FALSE(ping["ready_at"].is_null());
  EXPECT_LE(pong["ready_at"].as_number(), ping["started_at"].as_number());
  EXPECT_EQ((*final_state)["exit_code"].as_int(), 0);

  const auto log = lola::test::read_file(run_dir() + "/compose.log");
  ASSERT_TRUE(log);
  const auto pong_ready = log->find("pong: ready");
  const auto ping_started = log->find("ping: started");
  ASSERT_NE(pong_ready, std::string::npos) << *log;
  ASSERT_NE(ping_started, std::string::npos) << *log;
  EXPECT_LT(pong_ready, ping_started) << *log;

  // Echoes: the received count of the ping's STAT lines grows.
  std::vector<long long> received;
  for (const auto& line : compose_->lines(Stream::out)) {
    if (const auto count = ping_received(line)) received.push_back(*count);
  }
  ASSERT_GE(received.size(), 2u) << compose_->transcript();
  EXPECT_GT(received.back(), received.front());
  const auto result = lola::test::read_file(run_dir() + "/probe_result.json");
  ASSERT_TRUE(result) << "the ping wrote no probe_result.json";
  EXPECT_GT(Json::parse(*result)["received"].as_int(), 0);
}

TEST_F(ComposeTest, KilledPongIsRespawnedWithinASecondAndEchoesResume) {
  up("two_probes.yaml", kRespawnDomain);
  ASSERT_TRUE(wait_for_component("ping", is_ready, seconds(40))) << compose_->transcript();
  ASSERT_TRUE(wait_for_echoes(0, 0, seconds(20))) << compose_->transcript();
  const long long old_pid = (*state())["components"]["pong"]["pid"].as_int();

  const auto kill = outside({"kill", "pong", "--signal", "KILL"});
  ASSERT_TRUE(kill.status && kill.status->success()) << kill.out << kill.err;
  const std::size_t lines_at_kill = compose_->lines(Stream::out).size();

  const auto respawned = wait_for_component(
      "pong",
      [old_pid](const Json& pong) {
        return !pong["pid"].is_null() && pong["pid"].as_int() != old_pid;
      },
      seconds(10));
  ASSERT_TRUE(respawned) << compose_->transcript();
  // Measured on compose's own clock: from the death it saw to the new process.
  const Json& death = (*respawned)["exits"].as_array().back();
  EXPECT_EQ(death["signal"].as_string(), "SIGKILL");
  EXPECT_LT((*respawned)["started_at"].as_number() - death["at"].as_number(), 1.0);
  EXPECT_EQ((*respawned)["restarts"].as_int(), 1);

  ASSERT_TRUE(wait_for_component("pong", is_ready, seconds(20))) << compose_->transcript();
  // Back in the loop: the ping's received count grows past what it was at the kill.
  long long received_at_kill = 0;
  const auto lines = compose_->lines(Stream::out);
  for (std::size_t i = 0; i < lines_at_kill; ++i) {
    if (const auto count = ping_received(lines[i])) received_at_kill = *count;
  }
  EXPECT_TRUE(wait_for_echoes(received_at_kill + 100, lines_at_kill, seconds(30)))
      << "no echoes after the respawn\n"
      << compose_->transcript();

  compose_->send_signal(SIGINT);
  const auto status = compose_->wait(seconds(30));
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->success()) << status->describe();
}

TEST_F(ComposeTest, RequiredComponentThatKeepsDyingStopsTheGraph) {
  up("required_dies.yaml", kRequiredDomain);
  const auto status = compose_->wait(seconds(30));
  ASSERT_TRUE(status) << "the graph did not stop within 30 s\n" << compose_->transcript();
  EXPECT_EQ(status->code, 3) << status->describe();

  const auto final_state = state();
  ASSERT_TRUE(final_state);
  const Json& crasher = (*final_state)["components"]["crasher"];
  EXPECT_EQ(crasher["state"].as_string(), "failed");
  EXPECT_EQ(crasher["restarts"].as_int(), 2);  // max_retries: 2
  ASSERT_EQ(crasher["exits"].as_array().size(), 3u);
  for (const Json& exit : crasher["exits"].as_array())
    EXPECT_EQ(exit["code"].as_int(), 3);
  EXPECT_EQ((*final_state)["components"]["bystander"]["state"].as_string(), "stopped");
  EXPECT_NE((*final_state)["reason"].as_string().find("crasher"), std::string::npos);
  EXPECT_TRUE(lola::test::processes_mentioning(run_dir()).empty());
}

// RUN_SERIAL in CMake: the /dev/shm snapshots must not see other tests' probes.
TEST_F(ComposeTest, SigintLeavesNoProcessAndNoSharedMemoryFile) {
  const auto shm_before = fastdds_shm_files();
  up("two_probes.yaml", kShutdownDomain, {"transport=shm"});
  ASSERT_TRUE(wait_for_component("ping", is_ready, seconds(40))) << compose_->transcript();
  ASSERT_TRUE(wait_for_echoes(0, 0, seconds(20))) << compose_->transcript();

  // A SIGKILLed probe cannot remove its SHM files: compose has to, at the end.
  std::set<long long> pids;
  pids.insert((*state())["components"]["ping"]["pid"].as_int());
  const long long first_pong = (*state())["components"]["pong"]["pid"].as_int();
  pids.insert(first_pong);
  const auto kill = outside({"kill", "pong"});
  ASSERT_TRUE(kill.status && kill.status->success()) << kill.out << kill.err;
  const auto pong = wait_for_component(
      "pong",
      [first_pong](const Json& c) { return is_ready(c) && c["pid"].as_int() != first_pong; },
      seconds(20));
  ASSERT_TRUE(pong) << compose_->transcript();
  pids.insert((*pong)["pid"].as_int());

  std::set<std::string> created;
  for (const auto& file : fastdds_shm_files()) {
    if (shm_before.count(file) == 0) created.insert(file);
  }
  EXPECT_FALSE(created.empty()) << "the probes made no SHM file: this test would prove nothing";

  compose_->send_signal(SIGINT);
  const auto status = compose_->wait(seconds(30));
  ASSERT_TRUE(status) << compose_->transcript();
  EXPECT_TRUE(status->success()) << status->describe();

  for (long long pid : pids)
    EXPECT_FALSE(lola::test::process_running(static_cast<pid_t>(pid)));
  EXPECT_TRUE(lola::test::processes_mentioning(run_dir()).empty());
  // New files that a live process uses belong to a program outside this test (the run's
  // processes are all gone, see above); the others would be this run's leftovers.
  const auto in_use = shm_files_in_use();
  for (const auto& file : fastdds_shm_files()) {
    if (shm_before.count(file) == 0 && in_use.count(file) == 0) {
      ADD_FAILURE() << "left in /dev/shm: " << file;
    }
  }
}

TEST_F(ComposeTest, RestartVerbStartsANewProcessAndDownStopsTheGraph) {
  up("two_probes.yaml", kRestartDomain);
  const auto before = wait_for_component("pong", is_ready, seconds(40));
  ASSERT_TRUE(before) << compose_->transcript();
  ASSERT_TRUE(wait_for_component("ping", is_ready, seconds(40))) << compose_->transcript();

  const auto restart = outside({"restart", "pong"});
  ASSERT_TRUE(restart.status && restart.status->success()) << restart.out << restart.err;
  const auto after = (*state())["components"]["pong"];  // the verb returns once it is ready
  EXPECT_EQ(after["state"].as_string(), "ready");
  EXPECT_NE(after["pid"].as_int(), (*before)["pid"].as_int());
  EXPECT_EQ(after["restarts"].as_int(), 1);
  // Stopped by SIGINT, the probe ends cleanly; the dependent ping was left running.
  EXPECT_EQ(after["exits"][0]["code"].as_int(), 0);
  EXPECT_EQ((*state())["components"]["ping"]["restarts"].as_int(), 0);

  const auto ps = outside({"ps"});
  ASSERT_TRUE(ps.status && ps.status->success()) << ps.err;
  EXPECT_NE(ps.out.find("pong"), std::string::npos) << ps.out;
  EXPECT_NE(ps.out.find("live"), std::string::npos) << ps.out;

  const auto down = outside({"down"});
  ASSERT_TRUE(down.status && down.status->success()) << down.out << down.err;
  const auto status = compose_->wait(seconds(30));
  ASSERT_TRUE(status);
  EXPECT_TRUE(status->success()) << status->describe();
}

// --- graph validation: a message FILE:LINE: key.path: problem, exit 1, no run ---------------

struct Malformed {
  const char* name;      // of the test case
  const char* file;      // in graphs/
  const char* expected;  // the message, after "FILE:"
};

class MalformedGraphTest : public ComposeTest, public ::testing::WithParamInterface<Malformed> {};

TEST_P(MalformedGraphTest, IsRejectedWithFileLineAndKey) {
  const std::string graph = kGraphs + "/" + GetParam().file;
  const auto result = lola::test::run(
      compose_options({"up", "--graph", graph, "--domain", std::to_string(kMalformedDomain),
                       "--runs-dir", runs_dir(), "--run-id", kRunId}),
      seconds(20));
  ASSERT_TRUE(result.status) << "compose did not return";
  EXPECT_EQ(result.status->code, 1) << result.status->describe() << "\n" << result.err;
  EXPECT_NE(result.err.find(graph + ":" + GetParam().expected), std::string::npos)
      << "expected: " << graph << ":" << GetParam().expected << "\nstderr:\n"
      << result.err;
  EXPECT_TRUE(lola::test::list_dir(runs_dir()).empty()) << "a run was started";
}

INSTANTIATE_TEST_SUITE_P(
    Compose, MalformedGraphTest,
    ::testing::Values(
        Malformed{"UnknownKey", "unknown_key.yaml", "5: components.pong.restrat: unknown key"},
        Malformed{"MissingExecutable", "missing_executable.yaml",
                  "6: components.ping.executable: 'lola_no_such_program' not found"},
        Malformed{"BadRestartPolicy", "bad_restart.yaml",
                  "6: components.pong.restart.policy: 'sometimes' is not one of always, "
                  "on-failure, never"},
        Malformed{"YamlSyntaxError", "syntax_error.yaml", "6: YAML syntax error"},
        Malformed{"DependencyCycle", "dependency_cycle.yaml",
                  "5: components.a.depends_on: dependency cycle: a -> b -> a"},
        Malformed{"UnknownVariable", "unknown_variable.yaml",
                  "6: components.pong.args[1]: unknown variable ${transprot}"},
        Malformed{"StopTimeoutNotPositive", "bad_stop_timeout.yaml",
                  "5: components.pong.stop_timeout_s: must be greater than 0, not 0"}),
    [](const ::testing::TestParamInfo<Malformed>& param) { return std::string(param.param.name); });

TEST_F(ComposeTest, UsageErrorsExitWith2) {
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"frobnicate"}, {"up", "--no-such-flag"}, {"kill"}}) {
    const auto result = lola::test::run(compose_options(args), seconds(20));
    ASSERT_TRUE(result.status);
    EXPECT_EQ(result.status->code, 2) << args[0] << ": " << result.err;
    EXPECT_NE(result.err.find("usage:"), std::string::npos) << result.err;
  }
}

}  // namespace
