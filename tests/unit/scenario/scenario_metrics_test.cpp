// ScenarioMetrics: inclination max / rms in degrees, distance, fall time, missed samples, the
// success criteria in order (fall, inclination, distance, final heading with wrap-around,
// foot placement, step placement), and the keys of metrics.json. PlannedTouchdowns: each
// footstep reported once, at its touchdown tick, across revisions. StepPlacement: the step
// taken against the step planned, free of the odometry drift the world placement error
// accumulates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "planned_touchdowns.hpp"
#include "scenario_metrics.hpp"

namespace lola::scenario {
namespace {

constexpr double kTick = 0.001;  // [s]

double rad(double deg) {
  return deg * M_PI / 180.0;
}

TruthSample sample(uint64_t tick, double incl_x_deg, double incl_y_deg,
                   const Eigen::Vector3d& com = Eigen::Vector3d(0, 0, 0.9), double yaw_deg = 0.0,
                   bool fallen = false) {
  TruthSample s;
  s.tick = tick;
  s.inclination = Eigen::Vector2d(rad(incl_x_deg), rad(incl_y_deg));
  s.com = com;
  s.base_yaw = rad(yaw_deg);
  s.fallen = fallen;
  return s;
}

/// The text right after `"key": ` (searched from `from`), npos-safe: empty if not there.
std::string value_after(const std::string& json, const std::string& key, std::size_t from = 0) {
  const std::string needle = "\"" + key + "\": ";
  const std::size_t at = json.find(needle, from);
  if (at == std::string::npos) return "";
  return json.substr(at + needle.size());
}
/// The number after `"key": ` (after `"parent": ` if given); NaN if absent or not a number.
double number_of(const std::string& json, const std::string& key, const std::string& parent = "") {
  std::size_t from = 0;
  if (!parent.empty()) {
    from = json.find("\"" + parent + "\": ");
    if (from == std::string::npos) return std::nan("");
  }
  const std::string text = value_after(json, key, from);
  if (text.empty()) return std::nan("");
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  return end == text.c_str() ? std::nan("") : x;
}
bool has_key(const std::string& json, const std::string& key) {
  return json.find("\"" + key + "\": ") != std::string::npos;
}

/// Criteria that all pass unless a test tightens one.
ScenarioConfig lenient() {
  ScenarioConfig config;
  config.success.no_fall = true;
  config.success.max_inclination_deg = 90.0;
  config.success.min_distance_m = 0.0;
  config.success.final_yaw_deg = 0.0;
  config.success.final_yaw_tolerance_deg = 180.0;
  config.success.max_foot_placement_error_m = 1.0;
  return config;
}

TEST(ScenarioMetrics, InclinationDistanceAndTicks) {
  const ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(100, 1.0, -0.5, Eigen::Vector3d(0.0, 0.0, 0.9)));
  metrics.add(sample(101, -3.0, 2.0, Eigen::Vector3d(0.1, 0.1, 0.9)));
  metrics.add(sample(102, 2.0, -4.0, Eigen::Vector3d(0.2, 0.3, 0.8)));
  metrics.add(sample(103, 0.0, 1.0, Eigen::Vector3d(0.3, 0.4, 0.7)));
  EXPECT_EQ(metrics.ticks(), 4u);
  EXPECT_FALSE(metrics.fell());
  EXPECT_DOUBLE_EQ(metrics.fall_time_s(), 0.0);
  EXPECT_NEAR(metrics.distance_m(), 0.5, 1e-12);  // in the plane: the height change is not in it
  EXPECT_NEAR(metrics.elapsed_s(), 0.003, 1e-12);
  EXPECT_EQ(metrics.failure(), "");

  const std::string json = metrics.to_json(TimingMetrics{}, 0);
  EXPECT_NEAR(number_of(json, "x", "max_abs_inclination_deg"), 3.0, 1e-5);
  EXPECT_NEAR(number_of(json, "y", "max_abs_inclination_deg"), 4.0, 1e-5);
  EXPECT_NEAR(number_of(json, "x", "rms_inclination_deg"), std::sqrt((1.0 + 9.0 + 4.0 + 0.0) / 4.0),
              1e-5);
  EXPECT_NEAR(number_of(json, "y", "rms_inclination_deg"),
              std::sqrt((0.25 + 4.0 + 16.0 + 1.0) / 4.0), 1e-5);
  EXPECT_NEAR(number_of(json, "distance_m"), 0.5, 1e-6);
  EXPECT_NEAR(number_of(json, "duration_s"), 0.003, 1e-9);
  EXPECT_EQ(number_of(json, "ticks"), 4.0);
  EXPECT_EQ(number_of(json, "samples_missed"), 0.0);
  EXPECT_EQ(value_after(json, "fell").rfind("false", 0), 0u);
  EXPECT_EQ(value_after(json, "fall_time_s").rfind("null", 0), 0u);
  EXPECT_EQ(value_after(json, "success").rfind("true", 0), 0u);
  EXPECT_EQ(value_after(json, "failure").rfind("null", 0), 0u);
}

TEST(ScenarioMetrics, GapsCountAsMissedSamples) {
  const ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(10, 0, 0));
  metrics.add(sample(11, 0, 0));
  metrics.add(sample(15, 0, 0));  // 12, 13, 14 missing
  metrics.add(sample(17, 0, 0));  // 16 missing
  EXPECT_EQ(metrics.ticks(), 4u);
  EXPECT_NEAR(metrics.elapsed_s(), 0.007, 1e-12);
  const std::string json = metrics.to_json(TimingMetrics{}, 9);
  EXPECT_EQ(number_of(json, "samples_missed"), 4.0);
  EXPECT_EQ(number_of(json, "missed_ticks"), 9.0);  // passed through
}

TEST(ScenarioMetrics, FallTimeIsTheFirstFallenTickFromTheStart) {
  ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  for (uint64_t tick = 2000; tick < 2500; ++tick)
    metrics.add(sample(tick, 0, 0, Eigen::Vector3d(0, 0, 0.9), 0, tick >= 2250));
  EXPECT_TRUE(metrics.fell());
  EXPECT_NEAR(metrics.fall_time_s(), 0.25, 1e-12);
  const std::string failure = metrics.failure();
  EXPECT_NE(failure.find("fell"), std::string::npos) << failure;
  EXPECT_NE(failure.find("0.25"), std::string::npos) << failure;
  const std::string json = metrics.to_json(TimingMetrics{}, 0);
  EXPECT_EQ(value_after(json, "fell").rfind("true", 0), 0u);
  EXPECT_NEAR(number_of(json, "fall_time_s"), 0.25, 1e-9);
  EXPECT_EQ(value_after(json, "success").rfind("false", 0), 0u);
  EXPECT_NE(value_after(json, "failure").find("fell"), std::string::npos);

  // With no_fall off a fall is no failure (the rest passes).
  config.success.no_fall = false;
  EXPECT_EQ(metrics.failure(), "");  // the metrics keep a reference to the config
}

TEST(ScenarioMetrics, NoSampleIsAFailure) {
  const ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  EXPECT_EQ(metrics.ticks(), 0u);
  EXPECT_EQ(metrics.failure(), "no truth sample received");
  EXPECT_DOUBLE_EQ(metrics.distance_m(), 0.0);
  EXPECT_DOUBLE_EQ(metrics.elapsed_s(), 0.0);
}

TEST(ScenarioMetrics, InclinationCriterion) {
  ScenarioConfig config = lenient();
  config.success.max_inclination_deg = 5.0;
  {
    ScenarioMetrics metrics(config, kTick);
    metrics.add(sample(1, 4.9, -4.9));
    metrics.add(sample(2, -4.0, 3.0));
    EXPECT_EQ(metrics.failure(), "");
  }
  {
    ScenarioMetrics metrics(config, kTick);
    metrics.add(sample(1, 1.0, -6.0));  // about y
    metrics.add(sample(2, 0.0, 0.0));
    const std::string failure = metrics.failure();
    EXPECT_NE(failure.find("|inclination| about y"), std::string::npos) << failure;
    EXPECT_NE(failure.find("6 deg > 5 deg"), std::string::npos) << failure;
  }
  {
    ScenarioMetrics metrics(config, kTick);
    metrics.add(sample(1, -5.5, 0.0));  // about x, negative
    const std::string failure = metrics.failure();
    EXPECT_NE(failure.find("|inclination| about x"), std::string::npos) << failure;
  }
}

TEST(ScenarioMetrics, DistanceCriterion) {
  ScenarioConfig config = lenient();
  config.success.min_distance_m = 1.0;
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0, 0, Eigen::Vector3d(0.0, 0.0, 0.9)));
  metrics.add(sample(2, 0, 0, Eigen::Vector3d(2.0, 0.0, 0.9)));  // not the max, the end
  metrics.add(sample(3, 0, 0, Eigen::Vector3d(0.6, 0.0, 0.9)));
  EXPECT_NEAR(metrics.distance_m(), 0.6, 1e-12);
  const std::string failure = metrics.failure();
  EXPECT_NE(failure.find("travelled 0.6 m < 1 m"), std::string::npos) << failure;
  metrics.add(sample(4, 0, 0, Eigen::Vector3d(0.6, -0.8, 0.9)));
  EXPECT_NEAR(metrics.distance_m(), 1.0, 1e-12);
  EXPECT_EQ(metrics.failure(), "");
}

TEST(ScenarioMetrics, FinalYawCriterionWrapsAround) {
  ScenarioConfig config = lenient();
  config.success.final_yaw_deg = 90.0;
  config.success.final_yaw_tolerance_deg = 10.0;
  const auto final_yaw = [&](double yaw_deg) {
    ScenarioMetrics metrics(config, kTick);
    metrics.add(sample(1, 0, 0, Eigen::Vector3d(0, 0, 0.9), 0.0));
    metrics.add(sample(2, 0, 0, Eigen::Vector3d(0, 0, 0.9), yaw_deg));
    return std::make_pair(metrics.final_yaw_error_deg(), metrics.failure());
  };
  {
    const auto [error, failure] = final_yaw(-270.0);  // the same heading as 90
    EXPECT_NEAR(error, 0.0, 1e-9);
    EXPECT_EQ(failure, "");
  }
  {
    const auto [error, failure] = final_yaw(450.0);
    EXPECT_NEAR(error, 0.0, 1e-9);
    EXPECT_EQ(failure, "");
  }
  {
    const auto [error, failure] = final_yaw(100.0);  // at the tolerance
    EXPECT_NEAR(error, 10.0, 1e-9);
    EXPECT_EQ(failure, "");
  }
  {
    const auto [error, failure] = final_yaw(80.0);
    EXPECT_NEAR(error, -10.0, 1e-9);
    EXPECT_EQ(failure, "");
  }
  {
    const auto [error, failure] = final_yaw(101.0);
    EXPECT_NEAR(error, 11.0, 1e-9);
    EXPECT_NE(failure.find("final heading"), std::string::npos) << failure;
  }
  {
    const auto [error, failure] = final_yaw(-280.0);  // = 80 - 360 + ... : -280 = 80 deg
    EXPECT_NEAR(error, -10.0, 1e-9);
    EXPECT_EQ(failure, "");
  }
  {
    const auto [error, failure] = final_yaw(-90.0);  // opposite: 180 deg off
    EXPECT_NEAR(std::abs(error), 180.0, 1e-9);
    EXPECT_NE(failure.find("final heading"), std::string::npos) << failure;
  }
  {
    const auto [error, failure] = final_yaw(-200.0);  // = 160 deg: 70 off
    EXPECT_NEAR(error, 70.0, 1e-9);
    EXPECT_FALSE(failure.empty());
  }
}

TEST(ScenarioMetrics, FootPlacementCriterionAndStatistics) {
  ScenarioConfig config = lenient();
  config.success.max_foot_placement_error_m = 0.05;
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0, 0));
  metrics.add_touchdown(0.02);
  metrics.add_touchdown(0.05);
  EXPECT_NEAR(metrics.max_foot_placement_error_m(), 0.05, 1e-15);
  EXPECT_EQ(metrics.failure(), "");  // at the limit
  metrics.add_touchdown(0.06);
  metrics.add_touchdown(0.01);
  EXPECT_NEAR(metrics.max_foot_placement_error_m(), 0.06, 1e-15);
  const std::string failure = metrics.failure();
  EXPECT_NE(failure.find("foot placement error 0.06 m > 0.05 m"), std::string::npos) << failure;
  const std::string json = metrics.to_json(TimingMetrics{}, 0);
  EXPECT_NEAR(number_of(json, "max", "foot_placement_error_m"), 0.06, 1e-9);
  EXPECT_NEAR(number_of(json, "mean", "foot_placement_error_m"), 0.035, 1e-9);
  EXPECT_EQ(number_of(json, "touchdowns", "foot_placement_error_m"), 4.0);
}

TEST(ScenarioMetrics, StepPlacementCriterionAndStatistics) {
  ScenarioConfig config = lenient();
  config.success.max_step_placement_error_m = 0.01;
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0, 0));
  metrics.add_step_placement(std::nan(""));  // the first touchdown: nothing to measure
  metrics.add_step_placement(0.004);
  metrics.add_step_placement(0.01);
  EXPECT_EQ(metrics.failure(), "");  // at the limit
  metrics.add_step_placement(0.013);
  EXPECT_NEAR(metrics.max_step_placement_error_m(), 0.013, 1e-15);
  const std::string failure = metrics.failure();
  EXPECT_NE(failure.find("step placement error 0.013 m > 0.01 m"), std::string::npos) << failure;
  const std::string json = metrics.to_json(TimingMetrics{}, 0);
  EXPECT_NEAR(number_of(json, "max", "step_placement_error_m"), 0.013, 1e-9);
  EXPECT_NEAR(number_of(json, "mean", "step_placement_error_m"), 0.009, 1e-9);
  EXPECT_EQ(number_of(json, "steps", "step_placement_error_m"), 3.0);
}

TEST(ScenarioMetrics, NoTouchdownNoPlacementError) {
  const ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0, 0));
  EXPECT_DOUBLE_EQ(metrics.max_foot_placement_error_m(), 0.0);
  const std::string json = metrics.to_json(TimingMetrics{}, 0);
  EXPECT_EQ(number_of(json, "mean", "foot_placement_error_m"), 0.0);
  EXPECT_EQ(number_of(json, "touchdowns", "foot_placement_error_m"), 0.0);
}

TEST(ScenarioMetrics, FirstFailedCriterionIsReported) {
  // All fail: the fall comes first, then the inclination, the distance, the heading, the
  // placement.
  ScenarioConfig config = lenient();
  config.success.max_inclination_deg = 1.0;
  config.success.min_distance_m = 1.0;
  config.success.final_yaw_deg = 90.0;
  config.success.final_yaw_tolerance_deg = 5.0;
  config.success.max_foot_placement_error_m = 0.01;
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 2.0, 0.0, Eigen::Vector3d(0, 0, 0.9), 0.0, false));
  metrics.add(sample(2, 0.0, 0.0, Eigen::Vector3d(0, 0, 0.9), 0.0, true));
  metrics.add_touchdown(0.1);
  EXPECT_NE(metrics.failure().find("fell"), std::string::npos) << metrics.failure();
  config.success.no_fall = false;
  EXPECT_NE(metrics.failure().find("inclination"), std::string::npos) << metrics.failure();
  config.success.max_inclination_deg = 3.0;
  EXPECT_NE(metrics.failure().find("travelled"), std::string::npos) << metrics.failure();
  config.success.min_distance_m = 0.0;
  EXPECT_NE(metrics.failure().find("final heading"), std::string::npos) << metrics.failure();
  config.success.final_yaw_tolerance_deg = 180.0;
  EXPECT_NE(metrics.failure().find("foot placement"), std::string::npos) << metrics.failure();
  config.success.max_foot_placement_error_m = 0.2;
  EXPECT_EQ(metrics.failure(), "");
}

TEST(ScenarioMetrics, JsonHasEveryKey) {
  ScenarioConfig config = lenient();
  PushConfig push;
  push.start_s = 1.5;
  push.duration_s = 0.2;
  push.force_N = {30.0, -40.0, 0.0};  // |F| = 50 N
  push.link = "torso";
  config.pushes.push_back(push);
  push.start_s = 3.0;
  push.duration_s = 0.1;
  push.force_N = {0.0, 0.0, 100.0};
  push.link = "pelvis";
  config.pushes.push_back(push);
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0.5, 0.5, Eigen::Vector3d(0, 0, 0.9), 0.0));
  metrics.add(sample(2, 0.5, 0.5, Eigen::Vector3d(0.1, 0, 0.9), 45.0));
  TimingMetrics timing;
  timing.loop_latency_us = {120.0, 480.0, 900.0, 1234};
  timing.mpc_solve_ms = {0.3, 0.6, 0.9, 700};
  timing.real_time_factor = 0.97;
  const std::string json = metrics.to_json(timing, 3);

  for (const char* key : {"fell", "fall_time_s", "max_abs_inclination_deg", "rms_inclination_deg",
                          "distance_m", "final_yaw_deg", "foot_placement_error_m",
                          "step_placement_error_m", "ticks",
                          "missed_ticks", "pushes", "impulse_Ns", "timing", "success", "failure"})
    EXPECT_TRUE(has_key(json, key)) << key << " missing in\n" << json;
  EXPECT_NEAR(number_of(json, "final_yaw_deg"), 45.0, 1e-6);
  EXPECT_EQ(number_of(json, "missed_ticks"), 3.0);
  EXPECT_EQ(number_of(json, "ticks"), 2.0);
  // Pushes: in order, impulse |F| duration.
  const std::size_t pushes = json.find("\"pushes\": [");
  ASSERT_NE(pushes, std::string::npos);
  const std::size_t first = json.find("\"impulse_Ns\": ", pushes);
  const std::size_t second = json.find("\"impulse_Ns\": ", first + 1);
  ASSERT_NE(first, std::string::npos);
  ASSERT_NE(second, std::string::npos);
  EXPECT_NEAR(std::strtod(json.c_str() + first + 14, nullptr), 10.0, 1e-9);   // 50 N x 0.2 s
  EXPECT_NEAR(std::strtod(json.c_str() + second + 14, nullptr), 10.0, 1e-9);  // 100 N x 0.1 s
  EXPECT_NE(json.find("\"link\": \"torso\""), std::string::npos);
  EXPECT_NE(json.find("\"link\": \"pelvis\""), std::string::npos);
  EXPECT_NEAR(number_of(json, "start_s", "pushes"), 1.5, 1e-9);
  // Timing.
  EXPECT_NEAR(number_of(json, "p50", "timing"), 120.0, 1e-9);
  EXPECT_NEAR(number_of(json, "p99", "timing"), 480.0, 1e-9);
  EXPECT_NEAR(number_of(json, "max", "timing"), 900.0, 1e-9);
  EXPECT_EQ(number_of(json, "samples", "timing"), 1234.0);
  EXPECT_NEAR(number_of(json, "real_time_factor", "timing"), 0.97, 1e-9);
  EXPECT_NEAR(number_of(json, "p99", "mpc_solve_ms"), 0.6, 1e-9);
  EXPECT_EQ(number_of(json, "samples", "mpc_cycle_us"), 0.0);  // none given
  // Balanced braces and brackets, one object.
  int braces = 0, brackets = 0;
  for (char c : json) {
    braces += c == '{' ? 1 : c == '}' ? -1 : 0;
    brackets += c == '[' ? 1 : c == ']' ? -1 : 0;
    EXPECT_GE(braces, 0);
    EXPECT_GE(brackets, 0);
  }
  EXPECT_EQ(braces, 0);
  EXPECT_EQ(brackets, 0);
  EXPECT_EQ(json.front(), '{');
}

TEST(ScenarioMetrics, EmptyPushListIsAnEmptyArray) {
  const ScenarioConfig config = lenient();
  ScenarioMetrics metrics(config, kTick);
  metrics.add(sample(1, 0, 0));
  EXPECT_NE(metrics.to_json(TimingMetrics{}, 0).find("\"pushes\": []"), std::string::npos);
}

// ---- PlannedTouchdowns ------------------------------------------------------------------

pattern::Footstep footstep(uint32_t index, double t_touchdown_s) {
  pattern::Footstep step;
  step.index = index;
  step.side = index % 2 ? pattern::Foot::kLeft : pattern::Foot::kRight;
  step.t_liftoff_s = t_touchdown_s - 0.5;
  step.t_touchdown_s = t_touchdown_s;
  step.position = Eigen::Vector3d(0.1 * index, 0.0, 0.0);
  return step;
}

TEST(PlannedTouchdowns, ReportsEachStepOnceAtItsTouchdownTick) {
  pattern::WalkingPattern plan;
  plan.revision = 1;
  plan.start_tick = 5000;
  plan.footsteps = {footstep(3, 0.8), footstep(4, 1.6), footstep(5, 2.4)};
  PlannedTouchdowns touchdowns;
  std::vector<std::pair<uint64_t, uint32_t>> reported;
  for (uint64_t tick = 4000; tick < 9000; ++tick)
    touchdowns.at_tick(plan, tick, [&](const pattern::Footstep& step) {
      reported.emplace_back(tick, step.index);
    });
  ASSERT_EQ(reported.size(), 3u);
  EXPECT_EQ(reported[0], std::make_pair(uint64_t{5800}, 3u));
  EXPECT_EQ(reported[1], std::make_pair(uint64_t{6600}, 4u));
  EXPECT_EQ(reported[2], std::make_pair(uint64_t{7400}, 5u));
}

TEST(PlannedTouchdowns, RoundsTheTouchdownTime) {
  pattern::WalkingPattern plan;
  plan.start_tick = 100;
  plan.footsteps = {footstep(1, 0.2346), footstep(2, 0.5004)};  // 334.6 -> 335, 600.4 -> 600
  PlannedTouchdowns touchdowns;
  int calls = 0;
  for (uint64_t tick : {334u, 336u, 599u, 601u})
    touchdowns.at_tick(plan, tick, [&](const pattern::Footstep&) { ++calls; });
  EXPECT_EQ(calls, 0);
  uint32_t index = 0;
  touchdowns.at_tick(plan, 335, [&](const pattern::Footstep& step) { index = step.index; ++calls; });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(index, 1u);
  touchdowns.at_tick(plan, 600, [&](const pattern::Footstep& step) { index = step.index; ++calls; });
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(index, 2u);
}

TEST(PlannedTouchdowns, NotAgainForALaterRevisionOfTheSameStep) {
  PlannedTouchdowns touchdowns;
  std::vector<uint32_t> reported;
  const auto record = [&](const pattern::Footstep& step) { reported.push_back(step.index); };

  pattern::WalkingPattern first;
  first.revision = 1;
  first.start_tick = 1000;
  first.footsteps = {footstep(7, 0.5), footstep(8, 1.0)};
  touchdowns.at_tick(first, 1500, record);
  touchdowns.at_tick(first, 1500, record);  // the same tick twice: once
  ASSERT_EQ(reported, std::vector<uint32_t>{7});
  EXPECT_EQ(reported.size(), 1u);

  // Revision 2 starts at 1600 and re-plans step 7 (already landed) and 8, and adds 9.
  pattern::WalkingPattern second;
  second.revision = 2;
  second.start_tick = 1600;
  second.footsteps = {footstep(7, 0.0), footstep(8, 0.45), footstep(9, 0.9)};
  for (uint64_t tick = 1600; tick < 3000; ++tick)
    touchdowns.at_tick(second, tick, record);
  ASSERT_EQ(reported, (std::vector<uint32_t>{7, 8, 9}));
  // Step 8 at the revision-2 tick (2050), not at revision 1's (2000): checked directly.
  PlannedTouchdowns fresh;
  int calls = 0;
  fresh.at_tick(second, 2000, [&](const pattern::Footstep&) { ++calls; });
  EXPECT_EQ(calls, 0);
  fresh.at_tick(second, 2050, [&](const pattern::Footstep& step) {
    ++calls;
    EXPECT_EQ(step.index, 8u);
  });
  EXPECT_EQ(calls, 1);
  // A later revision landing 8 again at another tick: not reported.
  pattern::WalkingPattern third = second;
  third.revision = 3;
  third.start_tick = 2100;
  third.footsteps = {footstep(8, 0.1)};
  fresh.at_tick(third, 2200, [&](const pattern::Footstep&) { ++calls; });
  EXPECT_EQ(calls, 1);
}

// Walking with re-anchored plans: each revision moves the following steps to where odometry
// saw the last one land, odometry misses 1 mm of each step, the controllers take every step
// 3 mm long. The world error grows by 1 mm per step; the step error stays at 3 mm.
TEST(StepPlacement, IsTheTakenStepAgainstThePlannedStepFreeOfOdometryDrift) {
  StepPlacement placement;
  const double step_length = 0.24, taken = step_length + 0.003, odometry = taken - 0.001;
  double truth_x = 0.0, odometry_x = 0.0;
  double world_error = 0.0;
  for (uint32_t i = 0; i < 10; ++i) {
    pattern::WalkingPattern plan;  // the revision in force at touchdown i
    plan.revision = i + 1;
    pattern::Footstep previous = footstep(i - 1, 0.0), current = footstep(i, 0.8);
    previous.position.x() = odometry_x;  // re-anchored at the last touchdown
    current.position.x() = odometry_x + step_length;
    plan.footsteps = i == 0 ? std::vector<pattern::Footstep>{current}
                            : std::vector<pattern::Footstep>{previous, current};
    truth_x += i == 0 ? step_length : taken;
    odometry_x += i == 0 ? step_length : odometry;
    const double error = placement.at_touchdown(plan, current, Eigen::Vector2d(truth_x, 0.0));
    world_error = std::abs(truth_x - current.position.x());
    if (i == 0) {
      EXPECT_TRUE(std::isnan(error));
    } else {
      EXPECT_NEAR(error, 0.003, 1e-12) << i;
    }
  }
  EXPECT_NEAR(world_error, 0.003 + 8 * 0.001, 1e-12);  // what foot_placement_error_m measures
}

TEST(StepPlacement, AStepMissingFromTheRevisionIsTakenAsItWasPlanned) {
  StepPlacement placement;
  pattern::WalkingPattern first;
  pattern::Footstep a = footstep(1, 0.8);
  a.position = Eigen::Vector3d(0.0, 0.1, 0.0);
  first.footsteps = {a};
  EXPECT_TRUE(std::isnan(placement.at_touchdown(first, a, Eigen::Vector2d(0.0, 0.1))));
  pattern::WalkingPattern second;  // step 1 no longer in the plan's window
  pattern::Footstep b = footstep(2, 1.6);
  b.position = Eigen::Vector3d(0.2, -0.1, 0.0);
  second.footsteps = {b};
  EXPECT_NEAR(placement.at_touchdown(second, b, Eigen::Vector2d(0.205, -0.1)), 0.005, 1e-12);
}

TEST(PlannedTouchdowns, TwoStepsAtTheSameTickBothReported) {
  pattern::WalkingPattern plan;
  plan.start_tick = 0;
  plan.footsteps = {footstep(1, 0.3), footstep(2, 0.3)};
  PlannedTouchdowns touchdowns;
  std::vector<uint32_t> reported;
  touchdowns.at_tick(plan, 300, [&](const pattern::Footstep& step) { reported.push_back(step.index); });
  EXPECT_EQ(reported, (std::vector<uint32_t>{1, 2}));
}

}  // namespace
}  // namespace lola::scenario
