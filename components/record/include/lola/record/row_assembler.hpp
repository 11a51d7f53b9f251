// Joins the recorder's inputs into rows, one per ground-truth tick k, each input part taken
// from the newest sample of that input whose tick is <= k (the stabilizer's on its
// apply_tick: the output in force at k). No DDS.
//
// When row k is released: the hal's sensors of tick k arrive shortly after the truth of tick k
// (one hop more), so a row released on the truth's arrival would hold the sensors of k or of
// k - 1 depending on thread timing, and two identical lockstep runs would differ. Row k is
// therefore held until a sensors sample with tick >= k has arrived, or until
// `sensor_wait_ticks` newer truth ticks are waiting (no hal in the graph), or finish() is
// called; sensor_wait_ticks = 0 releases every row when its truth sample arrives.
//
// Memory is bounded: the pending truth ticks (sensor_wait_ticks + 2) and, per input, a fixed
// number of samples newer than the last released row (when full, the oldest is promoted).
//
//   RowAssembler rows(20);
//   rows.offer_truth(truth);        // from the callbacks of each input
//   rows.offer_sensors(sensors);
//   while (rows.next_row(row)) write(row);   // after every offer
//   rows.finish(); while (rows.next_row(row)) write(row);   // at the end
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "lola/record/record_row.hpp"

namespace lola::record {

/// A fixed-capacity FIFO (circular buffer): no allocation after construction.
template <class T>
class Ring {
 public:
  explicit Ring(std::size_t capacity) : items_(capacity > 0 ? capacity : 1) {}
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == items_.size(); }
  std::size_t size() const { return size_; }
  const T& front() const { return items_[head_]; }
  T& back() { return items_[(head_ + size_ - 1) % items_.size()]; }
  const T& back() const { return items_[(head_ + size_ - 1) % items_.size()]; }
  /// Appends `item`; the caller makes room first (full() is a precondition violation).
  void push_back(const T& item) {
    items_[(head_ + size_) % items_.size()] = item;
    ++size_;
  }
  void pop_front() {
    head_ = (head_ + 1) % items_.size();
    --size_;
  }
  void pop_back() { --size_; }
  void clear() { head_ = size_ = 0; }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// The samples of one input, to look up "the newest with tick <= k" for growing k. A sample
/// whose tick is below the newest one held means the input restarted (a simulator reset):
/// what is held is dropped. A sample with the newest tick again replaces it (a redelivery).
/// `TickOf` maps a Sample to its join tick (int64_t).
template <class Sample, class TickOf>
class LatestAtTick {
 public:
  LatestAtTick(std::size_t capacity, TickOf tick_of) : queue_(capacity), tick_of_(tick_of) {}

  void offer(const Sample& sample) {
    const int64_t tick = tick_of_(sample);
    if (newest_tick() != kNoSample && tick < newest_tick()) {
      queue_.clear();
      has_current_ = false;
      ++restarts_;
    }
    if (!queue_.empty() && tick_of_(queue_.back()) == tick) {
      queue_.back() = sample;
      return;
    }
    if (queue_.empty() && has_current_ && tick_of_(current_) == tick) {
      current_ = sample;
      return;
    }
    if (queue_.full()) promote();
    queue_.push_back(sample);
  }

  /// The newest sample with tick <= `tick`, or nullptr. Ticks asked for must not decrease
  /// (samples up to `tick` are consumed), except after a restart of the row clock.
  const Sample* at(int64_t tick) {
    while (!queue_.empty() && tick_of_(queue_.front()) <= tick)
      promote();
    return has_current_ && tick_of_(current_) <= tick ? &current_ : nullptr;
  }

  /// Drops the samples with tick > `tick` (after a reset of the row clock: the old run's).
  void drop_after(int64_t tick) {
    while (!queue_.empty() && tick_of_(queue_.back()) > tick)
      queue_.pop_back();
    if (queue_.empty() && has_current_ && tick_of_(current_) > tick) has_current_ = false;
  }

  /// The newest tick received, kNoSample if none.
  int64_t newest_tick() const {
    if (!queue_.empty()) return tick_of_(queue_.back());
    return has_current_ ? tick_of_(current_) : kNoSample;
  }
  int64_t restarts() const { return restarts_; }

 private:
  void promote() {
    current_ = queue_.front();
    has_current_ = true;
    queue_.pop_front();
  }

  Ring<Sample> queue_;  // newer than current_, in tick order
  TickOf tick_of_;
  Sample current_{};
  bool has_current_ = false;
  int64_t restarts_ = 0;
};

class RowAssembler {
 public:
  /// Samples kept per input beyond the last released row.
  static constexpr std::size_t kSensorCapacity = 256;
  static constexpr std::size_t kEventCapacity = 32;

  explicit RowAssembler(int sensor_wait_ticks);

  /// A truth sample: queued as a row to release, unless its tick is the last one queued (a
  /// redelivery, e.g. a paused simulator republishing its state; counted, ignored). A tick
  /// below the last one (a simulator reset) releases the rows still pending first, then
  /// drops the input samples newer than the new tick (they are the old run's).
  void offer_truth(const TruthPart& truth);
  void offer_sensors(const SensorPart& sensors) { sensors_.offer(sensors); }
  void offer_modification(const ModificationPart& m) { modifications_.offer(m); }
  void offer_stabilizer(const StabilizerPart& s) { stabilizer_.offer(s); }

  /// Releases every pending row from now on, whatever arrived (the end of the recording).
  void finish() { finishing_ = true; }

  /// The next row that may be written, in truth tick order: its truth, sensors, modification
  /// and stabilizer parts (row.plan is left as it is: the caller evaluates the plan at
  /// row.truth.tick). False if none is ready.
  bool next_row(RecordRow& row);

  std::size_t pending_rows() const { return pending_.size(); }
  int64_t truth_duplicates() const { return truth_duplicates_; }
  /// Rows written without the sensors sample of their own tick.
  int64_t rows_without_own_sensors() const { return rows_without_own_sensors_; }
  /// Truth samples dropped because next_row() was not called often enough.
  int64_t rows_dropped() const { return rows_dropped_; }
  /// Times the row clock went back (simulator resets).
  int64_t truth_restarts() const { return truth_restarts_; }

 private:
  struct SampleTick {
    int64_t operator()(const SensorPart& s) const { return s.tick; }
    int64_t operator()(const ModificationPart& m) const { return m.tick; }
    int64_t operator()(const StabilizerPart& s) const { return s.apply_tick; }
  };

  const std::size_t sensor_wait_ticks_;
  Ring<TruthPart> pending_;
  std::size_t release_now_ = 0;  // pending rows (from the front) to release regardless
  bool restarted_ = false;       // drop old inputs once the release_now_ rows are out
  bool finishing_ = false;
  bool have_truth_ = false;
  uint64_t last_truth_tick_ = 0;
  LatestAtTick<SensorPart, SampleTick> sensors_;
  LatestAtTick<ModificationPart, SampleTick> modifications_;
  LatestAtTick<StabilizerPart, SampleTick> stabilizer_;
  int64_t truth_duplicates_ = 0;
  int64_t rows_without_own_sensors_ = 0;
  int64_t rows_dropped_ = 0;
  int64_t truth_restarts_ = 0;
};

}  // namespace lola::record
