// RowAssembler: one row per truth tick in tick order, each input the newest with tick <= the
// row's tick, the wait for the row's own sensors (bounded), redeliveries and resets.
#include "lola/record/row_assembler.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace {

using lola::record::kNoSample;
using lola::record::ModificationPart;
using lola::record::RecordRow;
using lola::record::RowAssembler;
using lola::record::SensorPart;
using lola::record::StabilizerPart;
using lola::record::TruthPart;

TruthPart truth(uint64_t tick) {
  TruthPart t;
  t.tick = tick;
  t.com_position[0] = static_cast<double>(tick);
  return t;
}
SensorPart sensors(int64_t tick) {
  SensorPart s;
  s.tick = tick;
  s.inclination[0] = static_cast<double>(tick);
  return s;
}
ModificationPart modification(int64_t tick) {
  ModificationPart m;
  m.tick = tick;
  return m;
}

std::vector<RecordRow> drain(RowAssembler& rows) {
  std::vector<RecordRow> out;
  RecordRow row;
  while (rows.next_row(row))
    out.push_back(row);
  return out;
}

TEST(RowAssembler, HoldsARowUntilItsOwnSensorsArrive) {
  RowAssembler rows(20);
  rows.offer_truth(truth(1));
  EXPECT_TRUE(drain(rows).empty());
  rows.offer_sensors(sensors(1));
  const auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].truth.tick, 1u);
  EXPECT_EQ(out[0].sensors.tick, 1);
  EXPECT_EQ(rows.rows_without_own_sensors(), 0);
}

TEST(RowAssembler, UsesTheNewestSampleNotAfterTheRowTick) {
  RowAssembler rows(20);
  rows.offer_modification(modification(3));  // executed at tick 3: not in rows 1 and 2
  rows.offer_truth(truth(1));
  rows.offer_truth(truth(2));
  rows.offer_truth(truth(3));
  rows.offer_sensors(sensors(1));
  rows.offer_sensors(sensors(2));
  rows.offer_sensors(sensors(4));  // 3 never came
  const auto out = drain(rows);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].sensors.tick, 1);
  EXPECT_EQ(out[0].modification.tick, kNoSample);
  EXPECT_EQ(out[1].sensors.tick, 2);
  EXPECT_EQ(out[1].modification.tick, kNoSample);
  EXPECT_EQ(out[2].sensors.tick, 2);
  EXPECT_EQ(out[2].modification.tick, 3);
  EXPECT_EQ(rows.rows_without_own_sensors(), 1);
}

TEST(RowAssembler, StabilizerJoinsOnItsApplyTick) {
  RowAssembler rows(0);
  StabilizerPart s;
  s.tick = 10;
  s.apply_tick = 14;
  s.foot_height = 0.01;
  rows.offer_stabilizer(s);
  rows.offer_truth(truth(13));
  auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].stabilizer.tick, kNoSample);
  rows.offer_truth(truth(14));
  out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].stabilizer.apply_tick, 14);
  EXPECT_EQ(out[0].stabilizer.tick, 10);
  EXPECT_EQ(out[0].stabilizer.foot_height, 0.01);
}

TEST(RowAssembler, WaitZeroReleasesEachRowWithItsTruth) {
  RowAssembler rows(0);
  rows.offer_truth(truth(5));
  const auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].sensors.tick, kNoSample);
}

TEST(RowAssembler, WithoutSensorsRowsWaitAtMostTheConfiguredTicks) {
  RowAssembler rows(3);
  for (uint64_t k = 1; k <= 3; ++k) {
    rows.offer_truth(truth(k));
    EXPECT_TRUE(drain(rows).empty());
  }
  rows.offer_truth(truth(4));
  const auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].truth.tick, 1u);
  EXPECT_EQ(rows.pending_rows(), 3u);
  rows.finish();
  EXPECT_EQ(drain(rows).size(), 3u);
  EXPECT_EQ(rows.rows_dropped(), 0);
}

TEST(RowAssembler, IgnoresARepeatedTruthTick) {
  RowAssembler rows(0);
  rows.offer_truth(truth(7));
  rows.offer_truth(truth(7));
  EXPECT_EQ(drain(rows).size(), 1u);
  rows.offer_truth(truth(7));
  EXPECT_TRUE(drain(rows).empty());
  EXPECT_EQ(rows.truth_duplicates(), 2);
}

TEST(RowAssembler, AResetReleasesThePendingRowsAndStartsOver) {
  RowAssembler rows(20);
  rows.offer_sensors(sensors(100));
  rows.offer_truth(truth(100));
  rows.offer_truth(truth(101));  // waits for sensors 101
  EXPECT_EQ(drain(rows).size(), 1u);
  rows.offer_truth(truth(0));  // the simulator was reset
  auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].truth.tick, 101u);
  EXPECT_EQ(out[0].sensors.tick, 100);
  rows.offer_sensors(sensors(0));
  out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].truth.tick, 0u);
  EXPECT_EQ(out[0].sensors.tick, 0);
  EXPECT_EQ(rows.truth_restarts(), 1);
}

TEST(RowAssembler, SensorsFarAheadKeepABoundedQueue) {
  RowAssembler rows(20);
  for (int64_t k = 1; k <= 1000; ++k)
    rows.offer_sensors(sensors(k));
  rows.offer_truth(truth(1000));
  const auto out = drain(rows);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].sensors.tick, 1000);
}

}  // namespace
