// RecordWriter: the header once, the documented column order, one row from known samples,
// numbers that read back exactly, byte-identical output for identical input; the flush policy
// (whole rows only, every max_rows rows or max_age, the header at once) and the tick
// accounting (ticks missing between rows, restarts).
#include "lola/record/record_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "lola/test/files.hpp"

namespace {

using lola::record::RecordRow;
using lola::record::RecordWriter;

using lola::test::split_fields;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line))
    lines.push_back(line);
  return lines;
}

RecordRow known_row() {
  RecordRow row;
  row.truth.tick = 1234;
  row.truth.stamp_ns = 1234000000;
  row.truth.inclination = {0.01, -0.02};
  row.truth.inclination_rate = {0.1, 0.2};
  row.truth.com_position = {0.05, -0.01, 0.935};
  row.truth.sole_position[0] = {0.0, 0.1, 0.0};
  row.truth.sole_position[1] = {0.3, -0.1, 0.05};
  row.truth.contact_force[0] = {1.0, 2.0, 588.6};
  row.truth.contact_force[1] = {0.0, 0.0, 0.0};
  row.truth.push_force = {60.0, 0.0, 0.0};
  row.truth.fallen = false;
  row.sensors.tick = 1234;
  row.sensors.inclination = {0.011, -0.019};
  row.sensors.inclination_rate = {0.12, 0.19};
  row.sensors.force[0] = {1.5, 2.5, 580.0};
  row.sensors.torque[0] = {0.5, -0.5, 0.0};
  row.sensors.contact = {true, false};
  row.sensors.total_normal_force = 580.0;
  row.plan.revision = 3;
  row.plan.com_position = {0.04, 0.0, 0.93};
  row.plan.sole_position[0] = {0.0, 0.1, 0.0};
  row.plan.sole_position[1] = {0.31, -0.1, 0.04};
  row.plan.stance = {true, false};
  row.modification.tick = 1234;
  row.modification.com_offset = {0.001, -0.002};
  row.modification.com_velocity_offset = {0.03, -0.04};
  row.modification.swing_foot_offset = {0.01, 0.0, -0.005};
  row.modification.touchdown_count = 7;
  row.modification.touchdown_position = {0.6, 0.1, 0.0};
  row.modification.fade = 0.25;
  row.modification.foot_offsets[0] = {0.011, 0.012, 0.013};
  row.modification.foot_offsets[1] = {-0.021, -0.022, -0.023};
  row.stabilizer.tick = 1230;
  row.stabilizer.apply_tick = 1234;
  row.stabilizer.mode = 2;
  row.stabilizer.step_offset = {0.02, -0.03};
  row.stabilizer.foot_rotation = {0.001, 0.002};
  row.stabilizer.foot_height = -0.004;
  return row;
}

TEST(RecordWriter, WritesTheHeaderOnceInTheDocumentedOrder) {
  std::ostringstream out;
  {
    RecordWriter writer(out);
    writer.write(RecordRow{});
    writer.write(RecordRow{});
  }
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], RecordWriter::header());
  // clang-format off
  const std::vector<std::string> expected = {
      "tick", "time_s", "sensors_tick", "plan_revision", "modification_tick", "stabilizer_tick",
      "stabilizer_apply_tick", "incl_true_x", "incl_true_y", "incl_meas_x", "incl_meas_y",
      "incl_rate_true_x", "incl_rate_true_y", "incl_rate_meas_x", "incl_rate_meas_y",
      "com_plan_x", "com_plan_y", "com_plan_z", "com_true_x", "com_true_y", "com_true_z",
      "foot_l_plan_x", "foot_l_plan_y", "foot_l_plan_z", "foot_r_plan_x", "foot_r_plan_y",
      "foot_r_plan_z", "foot_l_true_x", "foot_l_true_y", "foot_l_true_z", "foot_r_true_x",
      "foot_r_true_y", "foot_r_true_z", "contact_plan_l", "contact_plan_r", "contact_meas_l",
      "contact_meas_r", "force_l_true_x", "force_l_true_y", "force_l_true_z", "force_r_true_x",
      "force_r_true_y", "force_r_true_z", "fts_force_l_x", "fts_force_l_y", "fts_force_l_z",
      "fts_force_r_x", "fts_force_r_y", "fts_force_r_z", "fts_torque_l_x", "fts_torque_l_y",
      "fts_torque_l_z", "fts_torque_r_x", "fts_torque_r_y", "fts_torque_r_z",
      "total_normal_force", "push_x", "push_y", "push_z", "fallen", "com_offset_x",
      "com_offset_y", "com_velocity_offset_x", "com_velocity_offset_y", "swing_offset_x",
      "swing_offset_y", "swing_offset_z", "touchdown_count",
      "touchdown_x", "touchdown_y", "touchdown_z", "fade", "foot_offset_l_x", "foot_offset_l_y",
      "foot_offset_l_z", "foot_offset_r_x", "foot_offset_r_y", "foot_offset_r_z",
      "stabilizer_mode", "step_offset_x",
      "step_offset_y", "foot_rotation_x", "foot_rotation_y", "foot_height"};
  // clang-format on
  EXPECT_EQ(RecordWriter::column_names(), expected);
  EXPECT_EQ(split_fields(lines[0]), expected);
  for (std::size_t i = 1; i < lines.size(); ++i)
    EXPECT_EQ(split_fields(lines[i]).size(), expected.size()) << "line " << i;
}

TEST(RecordWriter, HeaderOnlyWhenNothingIsWritten) {
  std::ostringstream out;
  RecordWriter writer(out);
  EXPECT_EQ(out.str(), RecordWriter::header() + "\n");
  EXPECT_EQ(writer.rows_written(), 0u);
}

TEST(RecordWriter, WritesARowFromKnownSamples) {
  std::ostringstream out;
  RecordWriter writer(out);
  writer.write(known_row());
  EXPECT_EQ(writer.rows_written(), 1u);
  writer.flush();
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const auto names = split_fields(lines[0]);
  const auto values = split_fields(lines[1]);
  ASSERT_EQ(values.size(), names.size());
  auto value = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return values[i];
    ADD_FAILURE() << "no column " << name;
    return std::string();
  };
  EXPECT_EQ(value("tick"), "1234");
  EXPECT_EQ(value("time_s"), "1.234");
  EXPECT_EQ(value("sensors_tick"), "1234");
  EXPECT_EQ(value("plan_revision"), "3");
  EXPECT_EQ(value("stabilizer_tick"), "1230");
  EXPECT_EQ(value("stabilizer_apply_tick"), "1234");
  EXPECT_EQ(value("incl_true_x"), "0.01");
  EXPECT_EQ(value("incl_true_y"), "-0.02");
  EXPECT_EQ(value("incl_meas_x"), "0.011");
  EXPECT_EQ(value("incl_rate_meas_y"), "0.19");
  EXPECT_EQ(value("com_plan_z"), "0.93");
  EXPECT_EQ(value("com_true_z"), "0.935");
  EXPECT_EQ(value("foot_r_plan_x"), "0.31");
  EXPECT_EQ(value("foot_r_true_z"), "0.05");
  EXPECT_EQ(value("contact_plan_l"), "1");
  EXPECT_EQ(value("contact_plan_r"), "0");
  EXPECT_EQ(value("contact_meas_l"), "1");
  EXPECT_EQ(value("force_l_true_z"), "588.6");
  EXPECT_EQ(value("fts_force_l_z"), "580");
  EXPECT_EQ(value("fts_torque_l_y"), "-0.5");
  EXPECT_EQ(value("push_x"), "60");
  EXPECT_EQ(value("fallen"), "0");
  EXPECT_EQ(value("com_offset_y"), "-0.002");
  EXPECT_EQ(value("com_velocity_offset_x"), "0.03");
  EXPECT_EQ(value("com_velocity_offset_y"), "-0.04");
  EXPECT_EQ(value("swing_offset_z"), "-0.005");
  EXPECT_EQ(value("touchdown_count"), "7");
  EXPECT_EQ(value("touchdown_x"), "0.6");
  EXPECT_EQ(value("fade"), "0.25");
  EXPECT_EQ(value("foot_offset_l_x"), "0.011");
  EXPECT_EQ(value("foot_offset_l_z"), "0.013");
  EXPECT_EQ(value("foot_offset_r_y"), "-0.022");
  EXPECT_EQ(value("foot_offset_r_z"), "-0.023");
  EXPECT_EQ(value("stabilizer_mode"), "2");
  EXPECT_EQ(value("step_offset_y"), "-0.03");
  EXPECT_EQ(value("foot_rotation_y"), "0.002");
  EXPECT_EQ(value("foot_height"), "-0.004");
}

TEST(RecordWriter, AbsentInputsAreMinusOneTicksAndZeros) {
  std::ostringstream out;
  RecordWriter writer(out);
  writer.write(RecordRow{});
  writer.flush();
  const auto values = split_fields(lines_of(out.str())[1]);
  const auto names = RecordWriter::column_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const bool source_tick = names[i] == "sensors_tick" || names[i] == "plan_revision" ||
                             names[i] == "modification_tick" || names[i] == "stabilizer_tick" ||
                             names[i] == "stabilizer_apply_tick";
    EXPECT_EQ(values[i], source_tick ? "-1" : "0") << names[i];
  }
}

TEST(RecordWriter, NumbersReadBackExactly) {
  RecordRow row;
  const double values[] = {0.1 + 0.2, 1.0 / 3.0, -1e-300, 6.02214076e23, std::nextafter(1.0, 2.0)};
  std::ostringstream out;
  RecordWriter writer(out);
  for (double v : values) {
    row.truth.com_position[0] = v;
    writer.write(row);
  }
  writer.flush();
  const auto lines = lines_of(out.str());
  const auto names = split_fields(lines[0]);
  std::size_t column = 0;
  while (names[column] != "com_true_x")
    ++column;
  for (std::size_t i = 0; i < std::size(values); ++i)
    EXPECT_EQ(std::stod(split_fields(lines[i + 1])[column]), values[i]) << "row " << i;
}

TEST(RecordWriter, NotFiniteNumbersAreWrittenAsWords) {
  RecordRow row;
  row.truth.com_position = {std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  std::ostringstream out;
  RecordWriter writer(out);
  writer.write(row);
  writer.flush();
  const std::string text = out.str();
  EXPECT_NE(text.find(",inf,-inf,nan,"), std::string::npos) << text;
}

TEST(RecordWriter, IdenticalInputGivesByteIdenticalOutput) {
  auto run = [] {
    std::ostringstream out;
    RecordWriter writer(out);
    RecordRow row = known_row();
    for (int k = 0; k < 500; ++k) {
      row.truth.tick = static_cast<uint64_t>(k);
      row.truth.stamp_ns = static_cast<int64_t>(k) * 1000000;
      row.truth.com_position[0] = 0.001 * std::sin(0.01 * k);
      row.sensors.inclination[1] = 1e-5 * k / 3.0;
      writer.write(row);
    }
    writer.flush();
    return out.str();
  };
  const std::string first = run();
  const std::string second = run();
  EXPECT_EQ(first.size(), second.size());
  EXPECT_TRUE(first == second);
  EXPECT_EQ(lines_of(first).size(), 501u);
}

// The stream sees only whole rows: nothing until max_rows rows are buffered, then exactly
// those rows, each line complete; the rest at flush().
TEST(RecordWriter, FlushesWholeRowsEveryMaxRows) {
  std::ostringstream out;
  lola::record::FlushPolicy policy;
  policy.max_rows = 10;
  policy.max_age = std::chrono::hours(1);
  RecordWriter writer(out, policy);
  const std::string header_line = RecordWriter::header() + "\n";
  EXPECT_EQ(out.str(), header_line) << "the header is flushed at once";
  const auto t0 = RecordWriter::Clock::time_point{} + std::chrono::seconds(100);
  RecordRow row = known_row();
  for (uint64_t k = 0; k < 25; ++k) {
    row.truth.tick = k;
    writer.write(row, t0);
    const std::size_t expected_flushed = (k + 1) / 10 * 10;
    EXPECT_EQ(writer.rows_flushed(), expected_flushed) << "after row " << k;
    const std::string text = out.str();
    ASSERT_EQ(text.back(), '\n') << "a partial line reached the stream after row " << k;
    EXPECT_EQ(lines_of(text).size(), 1 + expected_flushed) << "after row " << k;
  }
  EXPECT_EQ(writer.flushes(), 2u);
  EXPECT_EQ(writer.rows_buffered(), 5u);
  writer.flush();
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 26u);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto fields = split_fields(lines[i]);
    ASSERT_EQ(fields.size(), RecordWriter::column_names().size());
    EXPECT_EQ(fields[0], std::to_string(i - 1));
  }
  EXPECT_EQ(writer.rows_flushed(), 25u);
  EXPECT_EQ(writer.flushes(), 3u);
  writer.flush();  // nothing buffered: no write, no flush counted
  EXPECT_EQ(writer.flushes(), 3u);
}

// Slow rows (lockstep slower than real time, or the end of a run): a row is never held longer
// than max_age, by the next write() or by flush_if_due() when no row comes.
TEST(RecordWriter, FlushesOnceTheOldestRowIsMaxAgeOld) {
  using std::chrono::milliseconds;
  std::ostringstream out;
  lola::record::FlushPolicy policy;  // the defaults: 1000 rows, 1 s
  EXPECT_EQ(policy.max_rows, 1000u);
  EXPECT_EQ(policy.max_age, std::chrono::seconds(1));
  RecordWriter writer(out, policy);
  const auto t0 = RecordWriter::Clock::time_point{} + std::chrono::seconds(100);
  RecordRow row;
  row.truth.tick = 1;
  writer.write(row, t0);
  row.truth.tick = 2;
  writer.write(row, t0 + milliseconds(600));
  EXPECT_EQ(writer.rows_flushed(), 0u);
  EXPECT_FALSE(writer.flush_if_due(t0 + milliseconds(999)));
  EXPECT_EQ(writer.rows_flushed(), 0u);
  EXPECT_TRUE(writer.flush_if_due(t0 + milliseconds(1000)));
  EXPECT_EQ(writer.rows_flushed(), 2u);
  EXPECT_EQ(lines_of(out.str()).size(), 3u);
  EXPECT_FALSE(writer.flush_if_due(t0 + milliseconds(5000))) << "nothing buffered";
  // The age counts from the oldest buffered row: the write that finds it 1 s old flushes.
  row.truth.tick = 3;
  writer.write(row, t0 + milliseconds(6000));
  row.truth.tick = 4;
  writer.write(row, t0 + milliseconds(6999));
  EXPECT_EQ(writer.rows_flushed(), 2u);
  row.truth.tick = 5;
  writer.write(row, t0 + milliseconds(7000));
  EXPECT_EQ(writer.rows_flushed(), 5u);
  EXPECT_EQ(lines_of(out.str()).size(), 6u);
}

// At 1 kHz with the defaults the file is at most 1000 rows behind the rows written.
TEST(RecordWriter, AtOneKilohertzAtMostOneSecondIsBuffered) {
  std::ostringstream out;
  RecordWriter writer(out);
  const auto t0 = RecordWriter::Clock::time_point{} + std::chrono::seconds(100);
  RecordRow row;
  std::size_t max_buffered = 0;
  for (uint64_t k = 0; k < 5500; ++k) {
    row.truth.tick = k;
    writer.write(row, t0 + std::chrono::microseconds(1000 * k));
    max_buffered = std::max(max_buffered, writer.rows_buffered());
  }
  EXPECT_LT(max_buffered, 1000u);
  EXPECT_EQ(writer.rows_flushed(), 5000u);
  EXPECT_EQ(writer.flushes(), 5u);
}

TEST(RecordWriter, DestructionFlushes) {
  std::ostringstream out;
  {
    RecordWriter writer(out);
    writer.write(RecordRow{});
    EXPECT_EQ(lines_of(out.str()).size(), 1u);
  }
  EXPECT_EQ(lines_of(out.str()).size(), 2u);
}

TEST(RecordWriter, CountsTicksMissingBetweenRowsAndRestarts) {
  std::ostringstream out;
  RecordWriter writer(out);
  RecordRow row;
  EXPECT_EQ(writer.ticks_missing(), 0);
  for (uint64_t tick : {5u, 6u, 7u, 10u, 11u, 15u, 3u, 4u, 6u}) {
    row.truth.tick = tick;
    writer.write(row);
  }
  EXPECT_EQ(writer.first_tick(), 5u);
  EXPECT_EQ(writer.last_tick(), 6u);
  EXPECT_EQ(writer.ticks_missing(), 2 + 3 + 1);  // 8, 9; 12-14; after the reset 5
  EXPECT_EQ(writer.tick_restarts(), 1);
  EXPECT_EQ(writer.rows_written(), 9u);
}

}  // namespace
