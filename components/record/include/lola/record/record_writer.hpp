// The recorder's CSV writer: the header line once, then one line per RecordRow, columns in the
// order of for_each_column(). Numbers are written in their shortest form that reads back to
// the same double (std::to_chars), so equal inputs give byte-identical files and no digit is
// lost. No DDS.
//
// Flush policy (what a killed recorder leaves): the header is written and flushed at
// construction; rows are collected, whole, in the writer's own buffer and handed to the stream
// in one write() followed by flush() once `max_rows` rows are buffered or the oldest buffered
// row is `max_age` old (checked on every write() and by flush_if_due(), which the owner calls
// periodically), whichever comes first; and by flush(). With the defaults (1000 rows, 1 s) a
// 1 kHz recorder killed with SIGKILL loses at most the last second of rows (plus the time to
// the owner's next flush_if_due() when rows stop coming). The stream sees only whole rows, so
// with an unbuffered file (the process sets one) every flush is one write(2) of complete lines;
// only a write cut by the kill itself (or a full disk) can leave a partial last line, without
// its '\n': readers ignore a last line that does not end in '\n'. No fsync: the rows are in the
// kernel's page cache, which a process kill does not lose (a machine crash can).
// The line and row buffers are reused (no allocation per row once they have grown).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "lola/record/record_row.hpp"

namespace lola::record {

struct FlushPolicy {
  std::size_t max_rows = 1000;  // flush once this many rows are buffered (1 s at 1 kHz)
  std::chrono::nanoseconds max_age = std::chrono::seconds(1);  // or the oldest is this old
};

class RecordWriter {
 public:
  using Clock = std::chrono::steady_clock;

  /// Writes (and flushes) the header line to `out`, which must outlive the writer.
  explicit RecordWriter(std::ostream& out, FlushPolicy policy = {});
  /// Flushes the buffered rows.
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  /// Appends `row` as one line (buffered; flushed as the policy says). `now`: the wall clock.
  void write(const RecordRow& row, Clock::time_point now);
  void write(const RecordRow& row) { write(row, Clock::now()); }
  /// Flushes if the oldest buffered row is max_age old at `now`; true if it flushed.
  bool flush_if_due(Clock::time_point now);
  /// The buffered rows to the stream in one write, then the stream's flush().
  void flush();

  /// False once a write to the stream failed.
  bool ok() const { return static_cast<bool>(out_); }
  /// Rows given to write() (the buffered ones included).
  std::size_t rows_written() const { return rows_written_; }
  /// Rows handed to the stream and flushed (what a killed process leaves in the file).
  std::size_t rows_flushed() const { return rows_flushed_; }
  std::size_t rows_buffered() const { return rows_written_ - rows_flushed_; }
  std::size_t flushes() const { return flushes_; }
  /// The longest flush (write + flush of the stream) so far, wall clock.
  std::chrono::nanoseconds max_flush_time() const { return max_flush_time_; }

  /// Tick accounting over the rows written, in write order: the ticks skipped between two
  /// consecutive rows (row k then row k + n, n > 1: n - 1 missing), and the times the tick
  /// went back or repeated (a simulator reset; not counted as missing).
  int64_t ticks_missing() const { return ticks_missing_; }
  int64_t tick_restarts() const { return tick_restarts_; }
  /// Tick of the first and the last row written (0 before the first).
  uint64_t first_tick() const { return first_tick_; }
  uint64_t last_tick() const { return last_tick_; }

  /// The column names, in order.
  static std::vector<std::string> column_names();
  /// The header line (names joined by ',', without the newline).
  static std::string header();

 private:
  std::ostream& out_;
  const FlushPolicy policy_;
  std::string line_;
  std::string pending_;  // whole lines not yet handed to out_
  Clock::time_point oldest_pending_{};
  std::size_t rows_written_ = 0;
  std::size_t rows_flushed_ = 0;
  std::size_t flushes_ = 0;
  std::chrono::nanoseconds max_flush_time_{0};
  int64_t ticks_missing_ = 0;
  int64_t tick_restarts_ = 0;
  uint64_t first_tick_ = 0;
  uint64_t last_tick_ = 0;
};

}  // namespace lola::record
