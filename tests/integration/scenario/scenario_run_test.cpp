// `deploy/compose run --scenario F`: the simulation graph plays a scenario in lockstep and
// writes its metrics, log and plot; a bad scenario file is refused before anything starts.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "lola/test/compose_run.hpp"
#include "lola/test/files.hpp"
#include "lola/test/process.hpp"

namespace {

using namespace std::chrono_literals;

lola::test::RunResult compose_run(const std::vector<std::string>& args, int domain) {
  return lola::test::compose_run(LOLA_SOURCE_DIR, LOLA_BIN_DIR, domain, args, 240s);
}

TEST(ScenarioRun, StandingScenarioPassesAndWritesItsMetrics) {
  lola::test::TempDir out("scenario_run");
  const auto r = compose_run(
      {"--scenario", "stand", "--out", out.path() + "/result", "--runs-dir", out.path()}, 136);
  ASSERT_TRUE(r.status) << r.out << r.err;
  EXPECT_TRUE(r.status->success()) << r.status->describe() << "\n" << r.out << r.err;
  const auto text = lola::test::read_file(out.path() + "/result/metrics.json");
  ASSERT_TRUE(text) << "no metrics.json";
  for (const char* key :
       {"\"fell\": false", "\"max_abs_inclination_deg\"", "\"rms_inclination_deg\"",
        "\"distance_m\"", "\"ticks\": 5000", "\"samples_missed\": 0", "\"timing\"",
        "\"loop_latency_us\"", "\"real_time_factor\"", "\"success\": true"})
    EXPECT_NE(text->find(key), std::string::npos) << key << " in\n" << *text;
  EXPECT_TRUE(lola::test::read_file(out.path() + "/result/log.csv"));
  EXPECT_TRUE(lola::test::read_file(out.path() + "/result/scenario.png"));
  EXPECT_NE(r.out.find("scenario PASSED"), std::string::npos) << r.out;
}

TEST(ScenarioRun, FailedCriteriaGiveANonZeroExitAndTheReason) {
  lola::test::TempDir out("scenario_run");
  // The standing robot cannot travel 1 m: the criterion fails.
  const auto r =
      compose_run({"--scenario", "stand", "--set", "success.min_distance_m=1.0", "--set",
                   "duration_s=1.0", "--out", out.path() + "/result", "--runs-dir", out.path()},
                  137);
  ASSERT_TRUE(r.status) << r.out << r.err;
  EXPECT_FALSE(r.status->success()) << r.out;
  EXPECT_NE(r.out.find("travelled"), std::string::npos) << r.out;
}

TEST(ScenarioRun, TheSameScenarioTwiceGivesIdenticalMetricsAndLogs) {
  lola::test::TempDir out("scenario_run");
  lola::test::LockstepRecord records[2];
  for (int i = 0; i < 2; ++i) {
    const std::string dir = out.path() + "/run" + std::to_string(i);
    // A push inside the run, so the compared runs are not two idle ones.
    const auto r = compose_run({"--scenario", "push_standing", "--set", "duration_s=2.0", "--out",
                                dir, "--runs-dir", out.path()},
                               139);
    ASSERT_TRUE(r.status && r.status->success()) << r.out << r.err;
    records[i] = lola::test::lockstep_record(dir);
  }
  const std::string difference = lola::test::lockstep_difference(records[0], records[1]);
  EXPECT_EQ(difference, "") << "kept in " << out.path();
  if (!difference.empty()) out.keep();
  EXPECT_NE(records[0].metrics.find("\"ticks\": 2000"), std::string::npos) << records[0].metrics;
}

TEST(ScenarioRun, BadScenarioIsRefusedWithFileLineAndKey) {
  lola::test::TempDir dir("scenario_run");
  const std::string path = dir.path() + "/bad.yaml";
  std::ofstream(path) << "duration_s: 2\ngait: {mode: hop}\n";
  const auto r = compose_run(
      {"--scenario", path, "--out", dir.path() + "/result", "--runs-dir", dir.path()}, 138);
  ASSERT_TRUE(r.status);
  EXPECT_EQ(r.status->code, 1) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find(":2: gait.mode: 'hop' is not one of"), std::string::npos)
      << r.out << r.err;
}

}  // namespace
