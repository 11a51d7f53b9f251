// RecordWriter: RecordRow -> one CSV line (see record_writer.hpp).
#include "lola/record/record_writer.hpp"

#include <charconv>
#include <cstdint>
#include <type_traits>

namespace lola::record {
namespace {

/// Appends `value` to `line`: integers in decimal, bools as 0/1, doubles in their shortest
/// round-trip form ("nan", "inf", "-inf" when not finite).
template <class T>
void append_number(std::string& line, T value) {
  char buffer[32];
  std::to_chars_result result{};
  if constexpr (std::is_same_v<T, bool>) {
    buffer[0] = value ? '1' : '0';
    result.ptr = buffer + 1;
  } else if constexpr (std::is_same_v<T, uint8_t>) {
    result = std::to_chars(buffer, buffer + sizeof buffer, static_cast<unsigned>(value));
  } else {
    result = std::to_chars(buffer, buffer + sizeof buffer, value);
  }
  line.append(buffer, result.ptr);
}

}  // namespace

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
