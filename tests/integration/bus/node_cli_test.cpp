// The node skeleton as a user meets it: exit codes and messages of lola_bus_probe for bad
// flags and bad config files, and a clean exit on SIGINT.
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>

#include "lola/test/files.hpp"
#include "lola/test/process.hpp"

namespace {

using namespace std::chrono_literals;
using lola::test::RunResult;

RunResult probe(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
  args.insert(args.begin(), LOLA_PROBE);
  env.emplace("SKIP_DEFAULT_XML_FILE", "1");
  return lola::test::run({args, env}, 20s);
}

std::string write_file(const lola::test::TempDir& dir, const std::string& name,
                       const std::string& text) {
  const std::string path = dir.path() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(NodeCli, HelpPrintsUsageAndExitsZero) {
  const RunResult r = probe({"--help"});
  ASSERT_TRUE(r.status);
  EXPECT_TRUE(r.status->success()) << r.status->describe();
  EXPECT_NE(r.out.find("usage: lola_bus_probe"), std::string::npos);
  EXPECT_NE(r.out.find("--config FILE"), std::string::npos);
  EXPECT_NE(r.out.find("--domain N"), std::string::npos);
  EXPECT_NE(r.out.find("--log-level LEVEL"), std::string::npos);
}

TEST(NodeCli, UnknownFlagPrintsUsageAndExitsTwo) {
  const RunResult r = probe({"--rol", "ping"});
  ASSERT_TRUE(r.status);
  EXPECT_EQ(r.status->code, 2) << r.status->describe();
  EXPECT_NE(r.err.find("unknown flag '--rol'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("usage: lola_bus_probe"), std::string::npos) << r.err;
}

TEST(NodeCli, BadFlagValuesExitTwo) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--rate", "fast"}, {"--domain", "999"}, {"--log-level", "loud"}, {"--role", "pang"},
           {"--transport", "tcp"}, {"--rt-priority", "120"}}) {
    const RunResult r = probe(args);
    ASSERT_TRUE(r.status);
    EXPECT_EQ(r.status->code, 2) << args[0] << " " << args[1] << ": " << r.err;
    EXPECT_NE(r.err.find(args[1]), std::string::npos)
        << "the message should quote the value: " << r.err;
  }
}

TEST(NodeCli, BadConfigNamesFileLineAndKeyAndExitsOne) {
  lola::test::TempDir dir("node_cli");
  const std::string path = write_file(dir, "bad.yaml", "role: pong\nrate_hz: fast\n");
  const RunResult r = probe({"--config", path});
  ASSERT_TRUE(r.status);
  EXPECT_EQ(r.status->code, 1) << r.status->describe();
  EXPECT_NE(r.err.find(path + ":2: rate_hz: expected a number, got 'fast'"), std::string::npos)
      << r.err;
}

TEST(NodeCli, ConfigErrorsOfEveryKind) {
  lola::test::TempDir dir("node_cli");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"count: 5\nrat_hz: 5\n", ":2: rat_hz: unknown key"},
      {"rate_hz: 0\n", ":1: rate_hz: value 0 is out of range"},
      {"transport: tcp\n", ":1: transport: 'tcp' is not one of shm, udp"},
      {"count: [1\n", "malformed YAML"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string path = write_file(dir, "c.yaml", text);
    const RunResult r = probe({"--config", path});
    ASSERT_TRUE(r.status);
    EXPECT_EQ(r.status->code, 1) << text;
    EXPECT_NE(r.err.find(expected), std::string::npos) << text << " -> " << r.err;
  }
  const RunResult missing = probe({"--config", dir.path() + "/none.yaml"});
  ASSERT_TRUE(missing.status);
  EXPECT_EQ(missing.status->code, 1);
  EXPECT_NE(missing.err.find("none.yaml: cannot open the file"), std::string::npos) << missing.err;
}

TEST(NodeCli, BadDomainEnvironmentIsNamed) {
  const RunResult r = probe({"--role", "pong"}, {{"LOLA_DOMAIN", "seven"}});
  ASSERT_TRUE(r.status);
  EXPECT_EQ(r.status->code, 1);
  EXPECT_NE(r.err.find("LOLA_DOMAIN='seven'"), std::string::npos) << r.err;
}

TEST(NodeCli, SigintStopsTheNodeCleanly) {
  lola::test::Process pong(
      {{LOLA_PROBE, "--role", "pong", "--domain", "122"}, {{"SKIP_DEFAULT_XML_FILE", "1"}}});
  ASSERT_TRUE(pong.wait_for_line(
      lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 20s))
      << pong.transcript();
  ASSERT_TRUE(pong.send_signal(SIGINT));
  const auto status = pong.wait(10s);
  ASSERT_TRUE(status) << "still running 10 s after SIGINT";
  EXPECT_TRUE(status->success()) << status->describe() << "\n" << pong.transcript();
}

}  // namespace
