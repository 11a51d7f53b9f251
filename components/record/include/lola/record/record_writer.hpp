// The recorder's CSV writer: the header line once, then one line per RecordRow, columns in the
// order of for_each_column(). Numbers are written in their shortest form that reads back to
// the same double (std::to_chars), so equal inputs give byte-identical files and no digit is
// lost. No DDS; the line buffer is reused (no allocation per row once it has grown).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "lola/record/record_row.hpp"

namespace lola::record {

class RecordWriter {
 public:
  /// Writes the header line to `out`, which must outlive the writer.
  explicit RecordWriter(std::ostream& out);

  /// Appends `row` as one line.
  void write(const RecordRow& row);
  void flush() { out_.flush(); }

  /// False once a write to the stream failed.
  bool ok() const { return static_cast<bool>(out_); }
  std::size_t rows_written() const { return rows_written_; }

  /// The column names, in order.
  static std::vector<std::string> column_names();
  /// The header line (names joined by ',', without the newline).
  static std::string header();

 private:
  std::ostream& out_;
  std::string line_;
  std::size_t rows_written_ = 0;
};

}  // namespace lola::record
