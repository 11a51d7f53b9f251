// StabilizerWriter (stabilizer.csv): the header once in the documented order, one line per
// output with its scalars and both u grids (';'-joined), empty grids, exact read-back,
// byte-identical output for identical input.
#include "lola/record/stabilizer_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "lola/test/files.hpp"

namespace {

using lola::record::StabilizerRecord;
using lola::record::StabilizerWriter;

using lola::test::split_fields;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  std::string line;
  while (std::getline(in, line))
    lines.push_back(line);
  return lines;
}

StabilizerRecord known_record() {
  StabilizerRecord r;
  r.tick = 4000;
  r.apply_tick = 4020;
  r.mode = 2;
  r.step_index = 7;
  r.frame_yaw = 0.125;
  r.step_offset = {0.03, -0.04};
  r.foot_rotation = {0.001, -0.002};
  r.foot_height = -0.005;
  r.cost = {1.5, 2.25};
  r.iterations = {12, 9};
  r.solve_time_ms = 3.5;
  r.u_step_s = 0.02;
  r.u_x = {0.1, -0.2, 0.3};
  r.u_y = {1.0 / 3.0, 0.0};
  return r;
}

TEST(StabilizerWriter, WritesTheHeaderOnceInTheDocumentedOrder) {
  std::ostringstream out;
  {
    StabilizerWriter writer(out);
    writer.write(known_record());
    writer.write(StabilizerRecord{});
  }
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 3u);
  const std::vector<std::string> expected = {
      "tick",          "apply_tick",   "mode",         "step_index",    "frame_yaw",
      "step_offset_x", "step_offset_y", "foot_rotation_x", "foot_rotation_y", "foot_height",
      "cost_x",        "cost_y",       "iterations_x", "iterations_y",  "solve_time_ms",
      "u_step_s",      "u_x",          "u_y"};
  EXPECT_EQ(StabilizerWriter::column_names(), expected);
  EXPECT_EQ(lines[0], StabilizerWriter::header());
  EXPECT_EQ(split_fields(lines[0], ','), expected);
  for (std::size_t i = 1; i < lines.size(); ++i)
    EXPECT_EQ(split_fields(lines[i], ',').size(), expected.size()) << "line " << i;
}

TEST(StabilizerWriter, HeaderOnlyWhenNothingIsWritten) {
  std::ostringstream out;
  StabilizerWriter writer(out);
  EXPECT_EQ(out.str(), StabilizerWriter::header() + "\n");
  EXPECT_EQ(writer.rows_written(), 0u);
}

TEST(StabilizerWriter, WritesEveryFieldAndBothGrids) {
  std::ostringstream out;
  StabilizerWriter writer(out);
  writer.write(known_record());
  EXPECT_EQ(writer.rows_written(), 1u);
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1],
            "4000,4020,2,7,0.125,0.03,-0.04,0.001,-0.002,-0.005,1.5,2.25,12,9,3.5,0.02,"
            "0.1;-0.2;0.3,0.3333333333333333;0");
}

TEST(StabilizerWriter, EmptyGridsAreEmptyColumns) {
  std::ostringstream out;
  StabilizerWriter writer(out);
  writer.write(StabilizerRecord{});
  const auto lines = lines_of(out.str());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1], "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,,");
}

TEST(StabilizerWriter, GridValuesReadBackExactly) {
  StabilizerRecord r;
  for (int i = 0; i < 512; ++i) {  // the IDL's bound
    r.u_x.push_back(std::sin(0.37 * i) / 7.0);
    r.u_y.push_back(-1e-7 * i / 3.0);
  }
  std::ostringstream out;
  StabilizerWriter writer(out);
  writer.write(r);
  const auto fields = split_fields(lines_of(out.str())[1], ',');
  ASSERT_EQ(fields.size(), 18u);
  const auto ux = split_fields(fields[16], ';');
  const auto uy = split_fields(fields[17], ';');
  ASSERT_EQ(ux.size(), 512u);
  ASSERT_EQ(uy.size(), 512u);
  for (std::size_t i = 0; i < 512; ++i) {
    EXPECT_EQ(std::stod(ux[i]), r.u_x[i]) << i;
    EXPECT_EQ(std::stod(uy[i]), r.u_y[i]) << i;
  }
}

TEST(StabilizerWriter, IdenticalInputGivesByteIdenticalOutput) {
  auto run = [] {
    std::ostringstream out;
    StabilizerWriter writer(out);
    StabilizerRecord r = known_record();
    for (int k = 0; k < 100; ++k) {
      r.tick = 20u * static_cast<uint64_t>(k);
      r.apply_tick = r.tick + 20;
      r.u_x.assign(static_cast<std::size_t>(k % 40), 0.01 * k / 3.0);
      writer.write(r);
    }
    return out.str();
  };
  const std::string first = run();
  EXPECT_TRUE(first == run());
  EXPECT_EQ(lines_of(first).size(), 101u);
}

}  // namespace
