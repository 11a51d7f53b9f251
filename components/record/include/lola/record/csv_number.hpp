// The recorder's number format, shared by record.csv and stabilizer.csv: integers in decimal,
// bools as 0/1, doubles in their shortest form that reads back to the same double
// (std::to_chars; "nan", "inf", "-inf" when not finite). No allocation once `line` has grown.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <type_traits>

namespace lola::record {

/// Appends `value` to `line` in the recorder's number format.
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

}  // namespace lola::record
