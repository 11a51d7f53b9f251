#include "lola/test/json.hpp"

#include <cstdlib>
#include <stdexcept>

namespace lola::test {

// Recursive descent over RFC 8259 JSON. \u escapes are decoded to UTF-8 (surrogate pairs
// included); nesting is bounded so hostile input cannot overflow the stack.
class JsonParser {
 public:
  explicit JsonParser(std::string_view text) : text_(text) {}

  Json document() {
    Json value = parse_value(0);
    skip_space();
    if (position_ != text_.size()) fail("unexpected text after the JSON value");
    return value;
  }

 private:
  static constexpr int kMaxDepth = 256;

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(position_));
  }

  void skip_space() {
    while (position_ < text_.size() && (text_[position_] == ' ' || text_[position_] == '\t' ||
                                        text_[position_] == '\n' || text_[position_] == '\r')) {
      ++position_;
    }
  }

  bool consume(std::string_view word) {
    if (text_.substr(position_, word.size()) != word) return false;
    position_ += word.size();
    return true;
  }

  void expect(char c) {
    skip_space();
    if (position_ >= text_.size() || text_[position_] != c)
      fail(std::string("expected '") + c + "'");
    ++position_;
  }

  Json parse_value(int depth) {
    if (depth > kMaxDepth) fail("nesting too deep");
    skip_space();
    if (position_ >= text_.size()) fail("unexpected end");
    Json value;
    const char c = text_[position_];
    if (c == '{') {
      value.type_ = Json::Type::object;
      ++position_;
      skip_space();
      if (consume("}")) return value;
      do {
        skip_space();
        std::string key = parse_string();
        expect(':');
        value.object_.emplace_back(std::move(key), parse_value(depth + 1));
        skip_space();
      } while (consume(","));
      expect('}');
    } else if (c == '[') {
      value.type_ = Json::Type::array;
      ++position_;
      skip_space();
      if (consume("]")) return value;
      do {
        value.array_.push_back(parse_value(depth + 1));
        skip_space();
      } while (consume(","));
      expect(']');
    } else if (c == '"') {
      value.type_ = Json::Type::string;
      value.string_ = parse_string();
    } else if (consume("true")) {
      value.type_ = Json::Type::boolean;
      value.boolean_ = true;
    } else if (consume("false")) {
      value.type_ = Json::Type::boolean;
    } else if (consume("null")) {
      value.type_ = Json::Type::null;
    } else {
      value.type_ = Json::Type::number;
      value.number_ = parse_number();
    }
    return value;
  }

  double parse_number() {
    const std::string rest(text_.substr(position_, 64));
    char* end = nullptr;
    const double number = std::strtod(rest.c_str(), &end);
    if (end == rest.c_str()) fail("expected a value");
    position_ += static_cast<std::size_t>(end - rest.c_str());
    return number;
  }

  unsigned parse_hex4() {
    if (position_ + 4 > text_.size()) fail("short \\u escape");
    const std::string digits(text_.substr(position_, 4));
    char* end = nullptr;
    const unsigned long code = std::strtoul(digits.c_str(), &end, 16);
    if (end != digits.c_str() + 4) fail("bad \\u escape");
    position_ += 4;
    return static_cast<unsigned>(code);
  }

  static void append_utf8(std::string& out, unsigned code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (code >> 18));
      out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  std::string parse_string() {
    if (position_ >= text_.size() || text_[position_] != '"') fail("expected a string");
    ++position_;
    std::string out;
    while (position_ < text_.size() && text_[position_] != '"') {
      char c = text_[position_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (position_ >= text_.size()) break;
      c = text_[position_++];
      switch (c) {
        case '"':
        case '\\':
        case '/':
          out += c;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned code = parse_hex4();
          if (code >= 0xD800 && code < 0xDC00 && consume("\\u")) {
            code = 0x10000 + ((code - 0xD800) << 10) + (parse_hex4() - 0xDC00);
          }
          append_utf8(out, code);
          break;
        }
        default:
          fail("bad escape");
      }
    }
    if (position_ >= text_.size()) fail("unterminated string");
    ++position_;
    return out;
  }

  std::string_view text_;
  std::size_t position_ = 0;
};

Json Json::parse(std::string_view text) {
  return JsonParser(text).document();
}

void Json::expect(Type type, const char* what) const {
  if (type_ != type) throw std::runtime_error(std::string("JSON value is not ") + what);
}

bool Json::contains(const std::string& key) const {
  if (type_ != Type::object) return false;
  for (const auto& entry : object_) {
    if (entry.first == key) return true;
  }
  return false;
}

bool Json::as_bool() const {
  expect(Type::boolean, "a boolean");
  return boolean_;
}

double Json::as_number() const {
  expect(Type::number, "a number");
  return number_;
}

long long Json::as_int() const {
  return static_cast<long long>(as_number());
}

const std::string& Json::as_string() const {
  expect(Type::string, "a string");
  return string_;
}

const std::vector<Json>& Json::as_array() const {
  expect(Type::array, "an array");
  return array_;
}

const std::vector<std::pair<std::string, Json>>& Json::as_object() const {
  expect(Type::object, "an object");
  return object_;
}

const Json& Json::operator[](const std::string& key) const {
  for (const auto& entry : as_object()) {
    if (entry.first == key) return entry.second;
  }
  throw std::runtime_error("JSON object has no key '" + key + "'");
}

const Json& Json::operator[](std::size_t index) const {
  const auto& array = as_array();
  if (index >= array.size()) {
    throw std::runtime_error("JSON array index " + std::to_string(index) + " out of range");
  }
  return array[index];
}

}  // namespace lola::test
