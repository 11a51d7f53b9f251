// RowAssembler: which inputs go into the row of a truth tick, and when it is released (see
// row_assembler.hpp).
#include "lola/record/row_assembler.hpp"

namespace lola::record {

RowAssembler::RowAssembler(int sensor_wait_ticks)
    : sensor_wait_ticks_(static_cast<std::size_t>(sensor_wait_ticks > 0 ? sensor_wait_ticks : 0)),
      pending_(sensor_wait_ticks_ + 2),
      sensors_(kSensorCapacity, SampleTick{}),
      modifications_(kEventCapacity, SampleTick{}),
      stabilizer_(kEventCapacity, SampleTick{}) {}

void RowAssembler::offer_truth(const TruthPart& truth) {
  if (have_truth_ && truth.tick == last_truth_tick_) {
    ++truth_duplicates_;
    return;
  }
  if (have_truth_ && truth.tick < last_truth_tick_) {
    ++truth_restarts_;
    release_now_ = pending_.size();  // they belong to the run before the reset
    restarted_ = true;
  }
  if (pending_.full()) {  // the caller did not drain: keep the newest
    pending_.pop_front();
    if (release_now_ > 0) --release_now_;
    ++rows_dropped_;
  }
  pending_.push_back(truth);
  have_truth_ = true;
  last_truth_tick_ = truth.tick;
}

bool RowAssembler::next_row(RecordRow& row) {
  if (pending_.empty()) return false;
  const TruthPart& truth = pending_.front();
  const auto tick = static_cast<int64_t>(truth.tick);
  if (restarted_ && release_now_ == 0) {
    sensors_.drop_after(tick);
    modifications_.drop_after(tick);
    stabilizer_.drop_after(tick);
    restarted_ = false;
  }
  const bool ready = finishing_ || release_now_ > 0 || pending_.size() > sensor_wait_ticks_ ||
                     sensors_.newest_tick() >= tick;
  if (!ready) return false;
  row.truth = truth;
  const SensorPart* sensors = sensors_.at(tick);
  row.sensors = sensors ? *sensors : SensorPart{};
  if (!sensors || sensors->tick != tick) ++rows_without_own_sensors_;
  const ModificationPart* modification = modifications_.at(tick);
  row.modification = modification ? *modification : ModificationPart{};
  const StabilizerPart* stabilizer = stabilizer_.at(tick);
  row.stabilizer = stabilizer ? *stabilizer : StabilizerPart{};
  pending_.pop_front();
  if (release_now_ > 0) --release_now_;
  return true;
}

}  // namespace lola::record
