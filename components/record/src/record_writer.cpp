// RecordWriter: RecordRow -> one CSV line (see record_writer.hpp).
#include "lola/record/record_writer.hpp"

#include "lola/record/csv_number.hpp"

namespace lola::record {

RecordWriter::RecordWriter(std::ostream& out) : out_(out) {
  out_ << header() << '\n';
  line_.reserve(2048);
}

void RecordWriter::write(const RecordRow& row) {
  line_.clear();
  bool first = true;
  for_each_column(row, [&](const char*, auto value) {
    if (!first) line_.push_back(',');
    first = false;
    append_number(line_, value);
  });
  line_.push_back('\n');
  out_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  ++rows_written_;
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
