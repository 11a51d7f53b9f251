// Config structs loaded from and saved to YAML with one field list (symmetric load/save).
//
// A config struct declares its fields once, with defaults and units beside them:
//
//   struct ProbeConfig {
//     double rate_hz = 1000.0;  // send rate [Hz]
//     std::string role = "ping";
//     template <class V> void visit(V& v) {
//       v.field("rate_hz", rate_hz, "send rate [Hz]", lola::config::Range{1.0, 10000.0});
//       v.choice("role", role, {"ping", "pong"}, "probe side");
//     }
//   };
//
// load_file() reads it (absent keys keep their defaults; wrong type, out-of-range value,
// unknown key, bad YAML and missing file throw ConfigError naming file, line and key),
// to_yaml() writes it back in the same layout. No DDS here: algorithm libraries use it too.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <initializer_list>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace lola::config {

/// A configuration error; what() reads "FILE:LINE: KEY: problem".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, std::string key, const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 1-based, 0 if unknown
  const std::string& key() const { return key_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
};

/// Inclusive numeric bounds of a field.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

/// Parses YAML text into a node; `file` only names the source in errors.
YAML::Node parse_yaml(const std::string& text, const std::string& file);
/// Reads and parses a YAML file; throws ConfigError if it is missing or malformed.
YAML::Node read_yaml_file(const std::string& path);

/// The 1-based line of the dotted key `key_path` ("ik.null_space.comfort_posture") in the
/// YAML file `path`; 0 if the file or the key is not there. For checks that need more than the
/// file (a name looked up in another file) and so run after load_file().
int line_of_key(const std::string& path, const std::string& key_path);

/// Visitor that fills a config struct from a YAML mapping.
class Reader {
 public:
  Reader(YAML::Node node, std::string file, std::string key_path);

  template <class T>
  void field(const char* key, T& value, const char* doc = "", Range range = {}) {
    (void)doc;
    const YAML::Node child = lookup(key);
    if (!child) return;  // absent: keep the default
    T parsed = convert<T>(child, key);
    check_range(child, key, parsed, range);
    value = std::move(parsed);
  }

  /// A field that must be present.
  template <class T>
  void required(const char* key, T& value, const char* doc = "", Range range = {}) {
    if (!lookup(key)) fail(line_of(node_), key, "required key is missing");
    field(key, value, doc, range);
  }

  /// A string field restricted to `choices`.
  void choice(const char* key, std::string& value, std::initializer_list<const char*> choices,
              const char* doc = "");

  /// A nested config struct under `key`.
  template <class S>
  void section(const char* key, S& sub, const char* doc = "") {
    (void)doc;
    const YAML::Node child = lookup(key);
    if (!child) return;
    Reader nested(child, file_, join(key));
    sub.visit(nested);
    nested.finish();
  }

  /// A list of config structs under `key` (a YAML sequence of mappings); replaces the default.
  template <class S>
  void list(const char* key, std::vector<S>& items, const char* doc = "") {
    (void)doc;
    const YAML::Node child = lookup(key);
    if (!child) return;
    if (!child.IsSequence()) fail(line_of(child), key, "expected a list");
    std::vector<S> parsed;
    for (std::size_t i = 0; i < child.size(); ++i) {
      Reader nested(child[i], file_, join(key) + "[" + std::to_string(i) + "]");
      S item;
      item.visit(nested);
      nested.finish();
      parsed.push_back(std::move(item));
    }
    items = std::move(parsed);
  }

  /// Throws for the first key of this mapping no field asked for (a typo would otherwise
  /// silently keep a default).
  void finish() const;

 private:
  YAML::Node lookup(const char* key);
  std::string join(const char* key) const;
  static int line_of(const YAML::Node& node);
  [[noreturn]] void fail(int line, const char* key, const std::string& problem) const;

  template <class T>
  T convert(const YAML::Node& child, const char* key) const {
    try {
      if constexpr (std::is_same_v<T, bool> || std::is_arithmetic_v<T> ||
                    std::is_same_v<T, std::string>) {
        if (!child.IsScalar())
          fail(line_of(child), key,
               std::string("expected ") + type_name<T>() + ", got " +
                   (child.IsMap() ? "a mapping" : "a list"));
      }
      return child.as<T>();
    } catch (const YAML::Exception&) {
      fail(line_of(child), key,
           std::string("expected ") + type_name<T>() + ", got " +
               (child.IsScalar() ? "'" + child.Scalar() + "'" : std::string("a list or mapping")));
    }
  }

  template <class T>
  void check_range(const YAML::Node& child, const char* key, const T& v, Range r) const {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double x = static_cast<double>(v);
      if (!(x >= r.min && x <= r.max)) {  // also rejects NaN
        fail(line_of(child), key,
             "value " + child.Scalar() + " is out of range [" + number(r.min) + ", " +
                 number(r.max) + "]");
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double x : v) {
        if (!(x >= r.min && x <= r.max))
          fail(line_of(child), key,
               "element " + number(x) + " is out of range [" + number(r.min) + ", " +
                   number(r.max) + "]");
      }
    }
  }

  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>)
      return "true or false";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "a number";
    else if constexpr (std::is_same_v<T, std::string>)
      return "a string";
    else
      return "a list";
  }
  static std::string number(double x);

  YAML::Node node_;
  std::string file_;
  std::string key_path_;
  std::set<std::string> visited_;
};

/// Visitor that writes a config struct as YAML (the inverse of Reader).
class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}

  template <class T>
  void field(const char* key, const T& value, const char* doc = "", Range = {}) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (std::is_same_v<T, std::vector<double>>) {
      out_ << YAML::Flow << value;
    } else {
      out_ << value;
    }
    // After the value: yaml-cpp puts a comment on the line it is emitted at, so one emitted
    // before the key would trail the previous key's line.
    if (doc && *doc) out_ << YAML::Comment(doc);
  }
  template <class T>
  void required(const char* key, const T& value, const char* doc = "", Range range = {}) {
    field(key, value, doc, range);
  }
  void choice(const char* key, const std::string& value, std::initializer_list<const char*>,
              const char* doc = "") {
    field(key, value, doc);
  }
  template <class S>
  void list(const char* key, std::vector<S>& items, const char* doc = "") {
    out_ << YAML::Key << key;
    if (doc && *doc) out_ << YAML::Comment(doc);
    out_ << YAML::Value << YAML::BeginSeq;
    for (S& item : items) {
      out_ << YAML::BeginMap;
      item.visit(*this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }
  template <class S>
  void section(const char* key, S& sub, const char* doc = "") {
    out_ << YAML::Key << key;
    if (doc && *doc) out_ << YAML::Comment(doc);
    out_ << YAML::Value << YAML::BeginMap;
    sub.visit(*this);
    out_ << YAML::EndMap;
  }

 private:
  YAML::Emitter& out_;
};

/// Fills `config` from the mapping `node` (keys absent from it keep their defaults).
template <class T>
void load_node(const YAML::Node& node, const std::string& file, T& config) {
  Reader reader(node, file, "");
  config.visit(reader);
  reader.finish();
}

/// Fills `config` from a YAML file; throws ConfigError naming file, line and key.
template <class T>
void load_file(const std::string& path, T& config) {
  load_node(read_yaml_file(path), path, config);
}

/// The YAML text of `config`; load_node(parse_yaml(to_yaml(c))) gives `c` back.
template <class T>
std::string to_yaml(const T& config) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  Writer writer(out);
  const_cast<T&>(config).visit(writer);  // visit() only reads through a Writer
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace lola::config
