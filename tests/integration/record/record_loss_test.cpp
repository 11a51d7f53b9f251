// Recording without loss (issue 7), DDS domain 79:
//  - a recorder killed with SIGKILL leaves a readable record.csv up to its last flush: the
//    header, every complete line a whole row, the ticks contiguous, and the last row at most
//    1000 ticks (1 s of the realtime simulator) behind the newest truth tick the test's own
//    reader had when it sent the kill (plus a small allowance for the recorder's receive lag);
//  - 60 s of stepping in place with the whole graph (lockstep: the simulator does not wait for
//    the recorder or the player) leaves every truth tick in record.csv (first to last, no gap,
//    no duplicate) and in the scenario player's log.csv (metrics.json samples_missed == 0).
//    In realtime that is not met on the 2-core machine (see the test).
// Both are RUN_SERIAL: a recorder starved by other tests would be the machine's doing.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/record/record_writer.hpp"
#include "lola/test/compose_run.hpp"
#include "lola/test/files.hpp"
#include "lola/test/json.hpp"
#include "lola/test/process.hpp"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/HealthPubSubTypes.h"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
constexpr int kDomain = 79;


bool is_number(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

/// record.csv as a reader must take it: the complete lines (ending in '\n'); a last line
/// without its '\n' is a write cut by the kill and is left out (counted).
struct RecordFile {
  std::vector<std::string> header;
  std::vector<uint64_t> ticks;  // the tick column of every complete row, in file order
  bool partial_last_line = false;
  std::string problem;  // the first malformed complete line, if any
};

RecordFile read_record(const std::string& text) {
  RecordFile f;
  std::size_t at = 0;
  std::size_t line_no = 0;
  std::size_t tick_column = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) {
      f.partial_last_line = true;
      break;
    }
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    ++line_no;
    const auto fields = lola::test::split_fields(line);
    if (line_no == 1) {
      f.header = fields;
      for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i] == "tick") tick_column = i;
      continue;
    }
    if (fields.size() != f.header.size()) {
      if (f.problem.empty())
        f.problem = "line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                    " fields, the header has " + std::to_string(f.header.size());
      continue;
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!is_number(fields[i])) {  // strtod takes nan, inf, -inf too
        if (f.problem.empty())
          f.problem = "line " + std::to_string(line_no) + ", column " + f.header[i] +
                      ": not a number: '" + fields[i] + "'";
        break;
      }
    }
    f.ticks.push_back(std::strtoull(fields[tick_column].c_str(), nullptr, 10));
  }
  return f;
}

/// "" if `ticks` go up by exactly one from row to row, else where they first do not.
std::string first_gap(const std::vector<uint64_t>& ticks, std::size_t* gaps = nullptr) {
  std::string where;
  std::size_t n = 0;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    if (ticks[i] != ticks[i - 1] + 1) {
      ++n;
      if (where.empty())
        where = "row " + std::to_string(i) + ": tick " + std::to_string(ticks[i - 1]) + " then " +
                std::to_string(ticks[i]);
    }
  }
  if (gaps) *gaps = n;
  return where;
}

int64_t counter(const lola_msgs::msg::Health& h, const std::string& name) {
  for (const auto& c : h.counters())
    if (c.name().to_string() == name) return c.value();
  return -1;
}

// The simulator alone in realtime (its truth at 1 kHz, no controllers needed) and a recorder;
// the test reads the same truth. After a few seconds the recorder is SIGKILLed.
TEST(RecordLoss, SigkillLeavesEveryCompleteRowUpToTheLastFlush) {
  lola::test::TempDir dir("record_loss");
  const std::map<std::string, std::string> env{
      {"LOLA_DOMAIN", std::to_string(kDomain)},
      {"LOLA_QOS_FILE", LOLA_SOURCE_DIR "/config/qos/lola_qos.xml"},
      {"SKIP_DEFAULT_XML_FILE", "1"}};
  lola::bus::ShutdownSignal shutdown;
  lola::bus::ParticipantOptions options;
  options.domain_id = kDomain;
  options.qos_file = LOLA_SOURCE_DIR "/config/qos/lola_qos.xml";
  options.name = "record_loss_test";
  lola::bus::Participant participant(options);
  lola::bus::Reader<lola_msgs::msg::GroundTruthPubSubType> truth(
      participant, lola::bus::topics::kTruth, shutdown);
  lola::bus::Reader<lola_msgs::msg::HealthPubSubType> health(participant,
                                                             lola::bus::topics::kHealth, shutdown);

  lola::test::Process sim({{LOLA_SIM, "--realtime", "--seed", "1"}, env});
  ASSERT_TRUE(sim.wait_for_line(
      lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 30000ms))
      << sim.transcript();
  lola::test::Process record({{LOLA_RECORD, "--out", dir.path()}, env});
  ASSERT_TRUE(record.wait_for_line(
      lola::test::Stream::out, [](const std::string& l) { return l == "READY"; }, 30000ms))
      << record.transcript();

  // Record for 4.5 s, following the truth and the recorder's health meanwhile.
  lola_msgs::msg::GroundTruth t{};
  uint64_t newest = 0;
  lola_msgs::msg::Health record_health{};
  auto follow = [&] {
    truth.take_each([&](const lola_msgs::msg::GroundTruth& m) {
      if (m.tick() > newest) newest = m.tick();
    });
    health.take_each([&](const lola_msgs::msg::Health& h) {
      if (h.component_name().to_string() == "lola_record") record_health = h;
    });
  };
  const auto start = Clock::now();
  uint64_t first_seen = 0;
  while (Clock::now() - start < 4500ms) {
    truth.wait(20ms);
    follow();
    if (first_seen == 0) first_seen = newest;
  }
  follow();
  const uint64_t newest_at_kill = newest;
  ASSERT_TRUE(record.send_signal(SIGKILL));
  const auto status = record.wait(10000ms);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->signal, SIGKILL) << status->describe();
  sim.send_signal(SIGINT);
  sim.wait(10000ms);
  ASSERT_GT(newest_at_kill, first_seen + 2500) << "the simulator ran below 0.55 of real time";

  const auto text = lola::test::read_file(dir.path() + "/record.csv");
  ASSERT_TRUE(text) << "no record.csv";
  const RecordFile f = read_record(*text);
  EXPECT_EQ(f.header, lola::record::RecordWriter::column_names());
  EXPECT_EQ(f.problem, "") << "a complete line that is not a row";
  ASSERT_FALSE(f.ticks.empty()) << "nothing flushed in 4.5 s";
  std::size_t gaps = 0;
  EXPECT_EQ(first_gap(f.ticks, &gaps), "") << gaps << " gaps";
  const int64_t lost = static_cast<int64_t>(newest_at_kill) - static_cast<int64_t>(f.ticks.back());
  std::printf(
      "[ figures  ] SIGKILL: %zu complete rows, ticks %llu..%llu, partial last line %s; newest "
      "truth tick at the kill %llu: %lld ticks not in the file; the recorder's last health: "
      "rows_written %lld, rows_flushed %lld, flush_max_us %lld\n",
      f.ticks.size(), static_cast<unsigned long long>(f.ticks.front()),
      static_cast<unsigned long long>(f.ticks.back()), f.partial_last_line ? "yes" : "no",
      static_cast<unsigned long long>(newest_at_kill), static_cast<long long>(lost),
      static_cast<long long>(counter(record_health, "rows_written")),
      static_cast<long long>(counter(record_health, "rows_flushed")),
      static_cast<long long>(counter(record_health, "flush_max_us")));
  // The flush policy keeps fewer than 1000 rows (1 s at 1 kHz) out of the file; 50 ticks more
  // for the recorder's receive lag behind the test's reader (same machine, same writer).
  EXPECT_LE(lost, 1000 + 50);
  // What the recorder reported as flushed (at most 100 ms before the kill) is in the file.
  const int64_t flushed = counter(record_health, "rows_flushed");
  EXPECT_GE(static_cast<int64_t>(f.ticks.size()), flushed);
  EXPECT_GT(flushed, 0) << "no health from lola_record";
  if (HasFailure()) dir.keep();
}

// The scenario graph stepping in place for 60 s of sim time in lockstep. The simulator waits
// for the controllers, not for the recorder or the scenario player: both must keep up with the
// loop (on this machine about 1 kHz of ticks) or lose truth samples. In realtime this is not
// met on the 2-core machine: a 60 s `stand` run at load 3-8 lost 12666 samples in the player
// and 24241 in the recorder, both too slow beside the SCHED_FIFO loop (README, Numbers); the
// realtime form is `deploy/compose run --scenario stand --set duration_s=60 --realtime`.
TEST(RecordLoss, NoTickLostOverSixtySecondsOfStepping) {
  lola::test::TempDir out("record_loss");
  const auto start = Clock::now();
  const auto run = lola::test::compose_run_in(
      LOLA_SOURCE_DIR, LOLA_BIN_DIR, out, "step_in_place_60s",
      {"--scenario", "step_in_place", "--set", "duration_s=60", "--no-plots"}, kDomain, 400s);
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_TRUE(run.result.status) << run.result.out << run.result.err;
  const lola::test::Json m = lola::test::metrics_of(run);
  const int64_t ticks = m["ticks"].as_int();
  std::printf(
      "[ figures  ] 60 s lockstep: %lld scenario ticks, samples_missed %lld, device "
      "commands missed %lld, fell %s, %.0f s wall\n",
      static_cast<long long>(ticks), static_cast<long long>(m["samples_missed"].as_int()),
      static_cast<long long>(m["missed_ticks"].as_int()), m["fell"].as_bool() ? "yes" : "no",
      wall_s);
  // The recording criterion needs the whole 60 s: a fall ends the scenario early.
  EXPECT_FALSE(m["fell"].as_bool()) << "the robot fell: the run ended before 60 s";
  EXPECT_EQ(ticks, 60000);
  // The scenario player's log: every tick from 1 to the end, as metrics.json says.
  EXPECT_EQ(m["samples_missed"].as_int(), 0);
  const auto log = lola::test::read_file(run.dir + "/log.csv");
  ASSERT_TRUE(log) << "no log.csv";
  {
    std::vector<uint64_t> log_ticks;
    std::stringstream in(*log);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line))
      log_ticks.push_back(static_cast<uint64_t>(std::llround(std::stod(lola::test::split_fields(line)[0]) * 1000.0)));
    EXPECT_EQ(static_cast<int64_t>(log_ticks.size()), ticks);
    EXPECT_EQ(first_gap(log_ticks), "") << "log.csv";
  }
  // record.csv: every truth tick the simulator published from its start (tick 0, paused,
  // before the recorder's READY) to the scenario's end.
  const auto text = lola::test::read_file(run.dir + "/record.csv");
  ASSERT_TRUE(text) << "no record.csv";
  const RecordFile f = read_record(*text);
  EXPECT_EQ(f.problem, "");
  EXPECT_FALSE(f.partial_last_line) << "a clean stop leaves whole rows";
  ASSERT_FALSE(f.ticks.empty());
  std::size_t gaps = 0;
  EXPECT_EQ(first_gap(f.ticks, &gaps), "") << gaps << " gaps or duplicates in record.csv";
  EXPECT_EQ(f.ticks.front(), 0u);
  EXPECT_GE(f.ticks.back(), static_cast<uint64_t>(ticks)) << "the recorder stopped before the "
                                                             "scenario's last tick";
  // The recorder's own count agrees (its summary line at exit, which compose passes on).
  std::string summary;
  {
    std::stringstream in(run.result.out + run.result.err);
    std::string line;
    while (std::getline(in, line))
      if (line.find("record summary:") != std::string::npos) summary = line;
  }
  std::printf("[ figures  ] record.csv: %zu rows, ticks %llu..%llu; %s\n", f.ticks.size(),
              static_cast<unsigned long long>(f.ticks.front()),
              static_cast<unsigned long long>(f.ticks.back()), summary.c_str());
  EXPECT_NE(summary.find("ticks_missing 0,"), std::string::npos) << summary;
  if (HasFailure()) {
    // What the recorder and compose said (its drain at the stop, warnings), and when.
    std::stringstream in(run.result.out + run.result.err);
    std::string line;
    while (std::getline(in, line))
      if (line.find("[record]") != std::string::npos || line.find("[compose]") != std::string::npos ||
          line.find("warn") != std::string::npos)
        std::printf("%s\n", line.c_str());
    out.keep();
  }
}

}  // namespace
