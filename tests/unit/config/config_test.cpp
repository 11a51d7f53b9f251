// lola_config: YAML <-> config structs, and the errors a user sees for bad files.
#include "lola/config/config.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

using lola::config::ConfigError;
using lola::config::Range;

struct Gains {
  double kp = 100.0;  // [N m / rad]
  double kd = 2.0;    // [N m s / rad]
  template <class V>
  void visit(V& v) {
    v.field("kp", kp, "stiffness [N m / rad]", Range{0.0, 1e5});
    v.field("kd", kd, "damping [N m s / rad]", Range{0.0, 1e3});
  }
};

struct Example {
  double rate_hz = 1000.0;
  int count = 10;
  bool enabled = true;
  std::string mode = "fast";
  std::vector<double> weights{1.0, 2.0};
  Gains gains;
  template <class V>
  void visit(V& v) {
    v.field("rate_hz", rate_hz, "loop rate [Hz]", Range{1.0, 10000.0});
    v.field("count", count, "samples", Range{0, 100});
    v.field("enabled", enabled);
    v.choice("mode", mode, {"fast", "slow"});
    v.field("weights", weights, "cost weights", Range{0.0, 10.0});
    v.section("gains", gains);
  }
};

Example load(const std::string& text) {
  Example e;
  lola::config::load_node(lola::config::parse_yaml(text, "test.yaml"), "test.yaml", e);
  return e;
}

std::string error_of(const std::string& text) {
  try {
    load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Config, AbsentKeysKeepDefaults) {
  const Example e = load("count: 3\n");
  EXPECT_EQ(e.count, 3);
  EXPECT_DOUBLE_EQ(e.rate_hz, 1000.0);
  EXPECT_EQ(e.mode, "fast");
  EXPECT_DOUBLE_EQ(e.gains.kp, 100.0);
}

TEST(Config, EmptyFileGivesDefaults) {
  EXPECT_EQ(load("").count, 10);
}

TEST(Config, ReadsNestedSectionsAndLists) {
  const Example e = load("gains:\n  kp: 50\nweights: [0.5, 3]\nmode: slow\nenabled: false\n");
  EXPECT_DOUBLE_EQ(e.gains.kp, 50.0);
  EXPECT_DOUBLE_EQ(e.gains.kd, 2.0);
  ASSERT_EQ(e.weights.size(), 2u);
  EXPECT_DOUBLE_EQ(e.weights[1], 3.0);
  EXPECT_EQ(e.mode, "slow");
  EXPECT_FALSE(e.enabled);
}

TEST(Config, WrongTypeNamesFileLineAndKey) {
  EXPECT_EQ(error_of("count: 3\nrate_hz: fast\n"),
            "test.yaml:2: rate_hz: expected a number, got 'fast'");
}

TEST(Config, OutOfRangeNamesTheBounds) {
  EXPECT_EQ(error_of("count: 101\n"), "test.yaml:1: count: value 101 is out of range [0, 100]");
  EXPECT_EQ(error_of("weights: [1, 11]\n"),
            "test.yaml:1: weights: element 11 is out of range [0, 10]");
}

TEST(Config, NaNIsOutOfRange) {
  EXPECT_NE(error_of("rate_hz: .nan\n").find("rate_hz: value .nan is out of range"),
            std::string::npos);
}

TEST(Config, UnknownKeyIsRefusedWithItsPath) {
  EXPECT_EQ(error_of("count: 1\nrat_hz: 5\n"), "test.yaml:2: rat_hz: unknown key");
  EXPECT_EQ(error_of("gains:\n  kp: 1\n  ki: 2\n"), "test.yaml:3: gains.ki: unknown key");
}

TEST(Config, BadChoiceListsTheChoices) {
  EXPECT_EQ(error_of("mode: medium\n"), "test.yaml:1: mode: 'medium' is not one of fast, slow");
}

TEST(Config, KeyWithoutValueIsRefused) {
  EXPECT_EQ(error_of("count:\n"), "test.yaml:1: count: has no value");
  EXPECT_EQ(error_of("rate_hz: 5\ncount:\nmode: slow\n"), "test.yaml:2: count: has no value");
}

TEST(Config, ListWhereScalarExpected) {
  EXPECT_EQ(error_of("count: [1, 2]\n"), "test.yaml:1: count: expected an integer, got a list");
}

TEST(Config, MalformedYamlNamesTheLine) {
  const std::string msg = error_of("count: 1\ngains: {kp: 1\n");
  EXPECT_EQ(msg.rfind("test.yaml:", 0), 0u) << msg;
  EXPECT_NE(msg.find("malformed YAML"), std::string::npos) << msg;
}

TEST(Config, TopLevelMustBeAMapping) {
  EXPECT_EQ(error_of("- 1\n- 2\n"), "test.yaml:1: expected a mapping of keys");
}

TEST(Config, MissingFileIsNamed) {
  Example e;
  try {
    lola::config::load_file("/nonexistent/dir/params.yaml", e);
    FAIL() << "no error";
  } catch (const ConfigError& err) {
    EXPECT_EQ(std::string(err.what()), "/nonexistent/dir/params.yaml: cannot open the file");
  }
}

TEST(Config, SaveThenLoadGivesTheSameValues) {
  Example e;
  e.rate_hz = 333.25;
  e.count = 7;
  e.enabled = false;
  e.mode = "slow";
  e.weights = {0.125, 9.5, 1e-3};
  e.gains.kd = 0.1 + 0.2;  // not exactly representable: checks full precision
  const std::string text = lola::config::to_yaml(e);
  const Example back = load(text);
  EXPECT_EQ(back.rate_hz, e.rate_hz);
  EXPECT_EQ(back.count, e.count);
  EXPECT_EQ(back.enabled, e.enabled);
  EXPECT_EQ(back.mode, e.mode);
  EXPECT_EQ(back.weights, e.weights);
  EXPECT_EQ(back.gains.kd, e.gains.kd);
  EXPECT_EQ(lola::config::to_yaml(back), text);
}

struct Push {
  double start_s = 0.0;
  std::vector<double> force{0.0, 0.0, 0.0};
  template <class V>
  void visit(V& v) {
    v.required("start_s", start_s, "[s]", Range{0.0, 1e4});
    v.field("force", force, "[N]");
  }
};

struct Scenario {
  std::vector<Push> pushes;
  template <class V>
  void visit(V& v) {
    v.list("pushes", pushes);
  }
};

TEST(Config, ListsOfStructsLoadAndSaveWithIndexedKeys) {
  Scenario s;
  lola::config::load_node(
      lola::config::parse_yaml("pushes:\n  - {start_s: 1.5, force: [0, 80, 0]}\n  - start_s: 3\n",
                               "s.yaml"),
      "s.yaml", s);
  ASSERT_EQ(s.pushes.size(), 2u);
  EXPECT_DOUBLE_EQ(s.pushes[0].start_s, 1.5);
  EXPECT_DOUBLE_EQ(s.pushes[0].force[1], 80.0);
  EXPECT_DOUBLE_EQ(s.pushes[1].start_s, 3.0);
  Scenario back;
  lola::config::load_node(lola::config::parse_yaml(lola::config::to_yaml(s), "s.yaml"), "s.yaml",
                          back);
  ASSERT_EQ(back.pushes.size(), 2u);
  EXPECT_EQ(back.pushes[0].force, s.pushes[0].force);
  try {
    lola::config::load_node(
        lola::config::parse_yaml("pushes:\n  - start_s: 1\n  - {start_s: 2, forse: [1]}\n",
                                 "s.yaml"),
        "s.yaml", s);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "s.yaml:3: pushes[1].forse: unknown key");
  }
  EXPECT_THROW(
      lola::config::load_node(lola::config::parse_yaml("pushes: 3\n", "s.yaml"), "s.yaml", s),
      ConfigError);
}

struct NeedsName {
  std::string name;
  template <class V>
  void visit(V& v) {
    v.required("name", name);
  }
};

TEST(Config, RequiredKeyMustBePresent) {
  NeedsName n;
  try {
    lola::config::load_node(lola::config::parse_yaml("other: 1\n", "r.yaml"), "r.yaml", n);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "r.yaml:1: name: required key is missing");
  }
}

}  // namespace
