#include "lola/bus/command_line.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using lola::bus::CommandLine;

CommandLine::Status parse(CommandLine& cli, std::vector<std::string> args, std::string& error) {
  args.insert(args.begin(), "prog");
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  return cli.parse(static_cast<int>(argv.size()), argv.data(), error);
}

TEST(CommandLine, ValuesAreAppliedOnlyOnApply) {
  CommandLine cli("prog", "test");
  double rate = 1.0;
  std::string role = "ping";
  bool verbose = false;
  cli.add("--rate", "HZ", "rate", &rate);
  cli.add("--role", "ROLE", "role", &role);
  cli.add_switch("--verbose", "talk", &verbose);
  std::string error;
  ASSERT_EQ(parse(cli, {"--rate", "250.5", "--role=pong", "--verbose"}, error),
            CommandLine::Status::kOk)
      << error;
  EXPECT_DOUBLE_EQ(rate, 1.0);  // a config file may still be loaded in between
  cli.apply();
  EXPECT_DOUBLE_EQ(rate, 250.5);
  EXPECT_EQ(role, "pong");
  EXPECT_TRUE(verbose);
}

TEST(CommandLine, FlagsNotGivenLeaveTargetsAlone) {
  CommandLine cli("prog", "test");
  int count = 7;
  cli.add("--count", "N", "count", &count);
  std::string error;
  ASSERT_EQ(parse(cli, {}, error), CommandLine::Status::kOk);
  count = 9;  // e.g. set by the config file
  cli.apply();
  EXPECT_EQ(count, 9);
}

TEST(CommandLine, UsageErrorsSayWhatWasWrong) {
  CommandLine cli("prog", "test");
  int count = 0;
  cli.add("--count", "N", "count", &count);
  std::string error;
  EXPECT_EQ(parse(cli, {"--bogus"}, error), CommandLine::Status::kUsageError);
  EXPECT_EQ(error, "unknown flag '--bogus'");
  EXPECT_EQ(parse(cli, {"--count"}, error), CommandLine::Status::kUsageError);
  EXPECT_EQ(error, "--count needs a value (N)");
  EXPECT_EQ(parse(cli, {"--count", "12x"}, error), CommandLine::Status::kUsageError);
  EXPECT_EQ(error, "--count: '12x' is not a valid N");
  EXPECT_EQ(parse(cli, {"--help"}, error), CommandLine::Status::kHelp);
}

TEST(CommandLine, NonFiniteNumbersAreRefused) {
  double x = 0;
  EXPECT_FALSE(lola::bus::parse_value("nan", x));
  EXPECT_FALSE(lola::bus::parse_value("inf", x));
  EXPECT_TRUE(lola::bus::parse_value("1e3", x));
  EXPECT_DOUBLE_EQ(x, 1000.0);
}

TEST(CommandLine, UsageListsEveryFlag) {
  CommandLine cli("prog", "Does things.");
  int n = 0;
  cli.add("--count", "N", "how many", &n);
  const std::string usage = cli.usage();
  EXPECT_NE(usage.find("usage: prog"), std::string::npos);
  EXPECT_NE(usage.find("--count N"), std::string::npos);
  EXPECT_NE(usage.find("how many"), std::string::npos);
}

}  // namespace
