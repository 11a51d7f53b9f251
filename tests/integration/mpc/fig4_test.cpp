// The paper's Fig. 4 on our simulator, through `deploy/compose run` (the whole graph on the
// bus, lockstep): stepping in place, the pushes of config/scenarios/push_in_place.yaml (80 N
// forward, then 60 N to the left, 0.2 s each at the torso). Without predictive stabilization
// the robot falls after the first push; with the MPC it recovers from both, and a second MPC
// run gives the same metrics and the same per-tick log (lockstep, DESIGN.md section 4).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "lola/test/compose_run.hpp"
#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"

namespace {

using namespace std::chrono_literals;
using lola::test::Json;

struct GraphRun : lola::test::ComposeRunIn {
  Json metrics;  // null without a metrics.json (the assertions say so)
};

GraphRun push_in_place(lola::test::TempDir& out, const std::string& mode, const std::string& name, int domain) {
  GraphRun run;
  static_cast<lola::test::ComposeRunIn&>(run) =
      lola::test::compose_run_in(LOLA_SOURCE_DIR, LOLA_BIN_DIR, out, name,
                                 {"--scenario", "push_in_place", "--set", "stabilizer.mode=" + mode}, domain, 360s);
  const auto text = lola::test::read_file(run.dir + "/metrics.json");
  if (text) run.metrics = Json::parse(*text);
  return run;
}

void print_figures(const char* what, const Json& m) {
  std::printf("[ figures  ] %s: fell %s%s, max |inclination| x %.2f y %.2f deg, rms x %.2f y %.2f deg\n", what,
              m["fell"].as_bool() ? "yes at " : "no",
              m["fell"].as_bool() ? std::to_string(m["fall_time_s"].as_number()).c_str() : "",
              m["max_abs_inclination_deg"]["x"].as_number(), m["max_abs_inclination_deg"]["y"].as_number(),
              m["rms_inclination_deg"]["x"].as_number(), m["rms_inclination_deg"]["y"].as_number());
}

TEST(Fig4, OffFallsAndTheMpcRecoversFromTheSamePushes) {
  lola::test::TempDir out("fig4");
  const GraphRun off = push_in_place(out, "off", "off", 97);
  ASSERT_TRUE(off.result.status) << off.result.out << off.result.err;
  ASSERT_TRUE(off.metrics.type() == Json::Type::object) << "off: no metrics.json\n" << off.result.out << off.result.err;
  print_figures("push_in_place, off", off.metrics);
  EXPECT_TRUE(off.metrics["fell"].as_bool());
  EXPECT_FALSE(off.result.status->success()) << "the scenario's no_fall must fail with off";
  // It falls because of the first push (4.331 s), not of anything before it.
  EXPECT_GT(off.metrics["fall_time_s"].as_number(), 4.331);

  const GraphRun mpc = push_in_place(out, "mpc", "mpc", 98);
  ASSERT_TRUE(mpc.result.status) << mpc.result.out << mpc.result.err;
  ASSERT_TRUE(mpc.metrics.type() == Json::Type::object) << "mpc: no metrics.json\n" << mpc.result.out << mpc.result.err;
  print_figures("push_in_place, mpc", mpc.metrics);
  EXPECT_TRUE(mpc.result.status->success()) << mpc.result.out << mpc.result.err;
  EXPECT_FALSE(mpc.metrics["fell"].as_bool());
  EXPECT_EQ(mpc.metrics["ticks"].as_int(), 14000);
  EXPECT_NE(lola::test::read_file(mpc.dir + "/scenario.yaml").value_or("").find("mode: mpc"), std::string::npos)
      << "the run's scenario is not in mode mpc";
  // Bounded, not just standing: the inclination stays within 12 degrees (the runs measured
  // 6.4-8.0; a fall is > 45).
  EXPECT_LT(mpc.metrics["max_abs_inclination_deg"]["x"].as_number(), 12.0);
  EXPECT_LT(mpc.metrics["max_abs_inclination_deg"]["y"].as_number(), 12.0);

  // Lockstep: a second mpc run gives the same metrics and the same per-tick log, bit for bit
  // (the determinism; DESIGN.md section 4). Its domain is free again: the first mpc
  // run has ended (the test is RUN_SERIAL).
  const GraphRun again = push_in_place(out, "mpc", "mpc_again", 98);
  ASSERT_TRUE(again.result.status) << again.result.out << again.result.err;
  const std::string difference = lola::test::lockstep_difference(
      lola::test::lockstep_record(mpc.dir), lola::test::lockstep_record(again.dir));
  EXPECT_EQ(difference, "") << "kept in " << out.path();
  if (!difference.empty()) out.keep();
}

}  // namespace
