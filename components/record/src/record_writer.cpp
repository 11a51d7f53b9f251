// RecordWriter: RecordRow -> one CSV line, flushed in whole rows (see record_writer.hpp).
#include "lola/record/record_writer.hpp"

#include <algorithm>

#include "lola/record/csv_number.hpp"

namespace lola::record {

RecordWriter::RecordWriter(std::ostream& out, FlushPolicy policy) : out_(out), policy_(policy) {
  const std::string first_line = header() + '\n';
  out_.write(first_line.data(), static_cast<std::streamsize>(first_line.size()));
  out_.flush();
  line_.reserve(2048);
  pending_.reserve(std::min<std::size_t>(policy_.max_rows, 4096) * 1600);
}

RecordWriter::~RecordWriter() {
  flush();
}

void RecordWriter::write(const RecordRow& row, Clock::time_point now) {
  line_.clear();
  bool first = true;
  for_each_column(row, [&](const char*, auto value) {
    if (!first) line_.push_back(',');
    first = false;
    append_number(line_, value);
  });
  line_.push_back('\n');
  if (pending_.empty()) oldest_pending_ = now;
  pending_ += line_;
  const uint64_t tick = row.truth.tick;
  if (rows_written_ == 0) {
    first_tick_ = tick;
  } else if (tick > last_tick_ + 1) {
    ticks_missing_ += static_cast<int64_t>(tick - last_tick_ - 1);
  } else if (tick <= last_tick_) {
    ++tick_restarts_;
  }
  last_tick_ = tick;
  ++rows_written_;
  if (rows_buffered() >= policy_.max_rows || now - oldest_pending_ >= policy_.max_age) flush();
}

bool RecordWriter::flush_if_due(Clock::time_point now) {
  if (pending_.empty() || now - oldest_pending_ < policy_.max_age) return false;
  flush();
  return true;
}

void RecordWriter::flush() {
  if (pending_.empty()) return;
  const Clock::time_point start = Clock::now();
  out_.write(pending_.data(), static_cast<std::streamsize>(pending_.size()));
  out_.flush();
  const auto took = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start);
  if (took > max_flush_time_) max_flush_time_ = took;
  pending_.clear();
  rows_flushed_ = rows_written_;
  ++flushes_;
}

std::vector<std::string> RecordWriter::column_names() {
  std::vector<std::string> names;
  const RecordRow row{};
  for_each_column(row, [&](const char* name, auto) { names.emplace_back(name); });
  return names;
}

std::string RecordWriter::header() {
  std::string line;
  for (const std::string& name : column_names()) {
    if (!line.empty()) line.push_back(',');
    line += name;
  }
  return line;
}

}  // namespace lola::record
