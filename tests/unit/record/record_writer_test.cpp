// RecordWriter: the header once, the documented column order, one row from known samples,
// numbers that read back exactly, byte-identical output for identical input.
#include "lola/record/record_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace {

using lola::record::RecordRow;
using lola::record::RecordWriter;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ','))
    fields.push_back(field);
  return fields;
}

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
  EXPECT_EQ(split(lines[0]), expected);
  for (std::size_t i = 1; i < lines.size(); ++i)
    EXPECT_EQ(split(lines[i]).size(), expected.size()) << "line " << i;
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
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 2u);
  const auto names = split(lines[0]);
  const auto values = split(lines[1]);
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
  const auto values = split(lines_of(out.str())[1]);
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
  const auto lines = lines_of(out.str());
  const auto names = split(lines[0]);
  std::size_t column = 0;
  while (names[column] != "com_true_x")
    ++column;
  for (std::size_t i = 0; i < std::size(values); ++i)
    EXPECT_EQ(std::stod(split(lines[i + 1])[column]), values[i]) << "row " << i;
}

TEST(RecordWriter, NotFiniteNumbersAreWrittenAsWords) {
  RecordRow row;
  row.truth.com_position = {std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::quiet_NaN()};
  std::ostringstream out;
  RecordWriter writer(out);
  writer.write(row);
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
    return out.str();
  };
  const std::string first = run();
  const std::string second = run();
  EXPECT_EQ(first.size(), second.size());
  EXPECT_TRUE(first == second);
  EXPECT_EQ(lines_of(first).size(), 501u);
}

}  // namespace
