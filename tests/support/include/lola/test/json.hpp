// A small JSON reader for tests that check files written by the programs under test
// (state.json of compose, the probe's result). Not for production parsing: no streaming, and
// numbers are doubles.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lola::test {

class Json {
 public:
  enum class Type { null, boolean, number, string, array, object };

  // Throws std::runtime_error naming the offset of the first error.
  static Json parse(std::string_view text);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::null; }
  bool contains(const std::string& key) const;

  // The accessors throw std::runtime_error when the value has another type or the key or
  // index is missing, naming what was asked for.
  bool as_bool() const;
  double as_number() const;
  long long as_int() const;
  const std::string& as_string() const;
  const std::vector<Json>& as_array() const;
  const std::vector<std::pair<std::string, Json>>& as_object() const;
  const Json& operator[](const std::string& key) const;
  const Json& operator[](std::size_t index) const;

 private:
  friend class JsonParser;

  void expect(Type type, const char* what) const;

  Type type_ = Type::null;
  bool boolean_ = false;
  double number_ = 0.0;
  std::string string_;
  std::vector<Json> array_;
  std::vector<std::pair<std::string, Json>> object_;  // in file order
};

}  // namespace lola::test
