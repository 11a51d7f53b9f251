#include "lola/config/config.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace lola::config {
namespace {
std::string format(const std::string& file, int line, const std::string& key,
                   const std::string& problem) {
  std::ostringstream out;
  out << file;
  if (line > 0) out << ":" << line;
  out << ": ";
  if (!key.empty()) out << key << ": ";
  out << problem;
  return out.str();
}
}  // namespace

ConfigError::ConfigError(std::string file, int line, std::string key, const std::string& problem)
    : std::runtime_error(format(file, line, key, problem)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)) {}

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  try {
    YAML::Node node = YAML::Load(text);
    if (node.IsNull()) return YAML::Node(YAML::NodeType::Map);  // an empty file: all defaults
    if (!node.IsMap())
      throw ConfigError(file, node.Mark().line + 1, "", "expected a mapping of keys");
    return node;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
}

YAML::Node read_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, 0, "", "cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_yaml(text.str(), path);
}

int line_of_key(const std::string& path, const std::string& key_path) {
  YAML::Node node;
  try {
    node = read_yaml_file(path);
  } catch (const ConfigError&) {
    return 0;
  }
  int line = 0;
  std::size_t begin = 0;
  while (begin <= key_path.size()) {
    const std::size_t end = std::min(key_path.find('.', begin), key_path.size());
    const std::string part = key_path.substr(begin, end - begin);
    if (!node.IsMap()) return 0;
    bool found = false;
    for (const auto& entry : node) {
      if (entry.first.Scalar() == part) {
        line = entry.first.Mark().line + 1;
        node = entry.second;
        found = true;
        break;
      }
    }
    if (!found) return 0;
    begin = end + 1;
  }
  return line;
}

Reader::Reader(YAML::Node node, std::string file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {
  if (!node_.IsMap()) fail(line_of(node_), "", "expected a mapping of keys");
}

YAML::Node Reader::lookup(const char* key) {
  visited_.insert(key);
  const YAML::Node& map = node_;  // const: lookup must not insert the key
  YAML::Node child = map[key];
  if (child && child.IsNull()) {
    // A null value's mark is where the next token starts: report the key's line instead.
    for (const auto& entry : map) {
      if (entry.first.Scalar() == key) fail(line_of(entry.first), key, "has no value");
    }
  }
  return child;
}

void Reader::choice(const char* key, std::string& value, std::initializer_list<const char*> choices,
                    const char* doc) {
  std::string parsed = value;
  field(key, parsed, doc);
  std::string list;
  for (const char* c : choices) {
    if (parsed == c) {
      value = parsed;
      return;
    }
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  const YAML::Node& map = node_;
  fail(line_of(map[key]), key, "'" + parsed + "' is not one of " + list);
}

void Reader::finish() const {
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (!visited_.count(key)) fail(line_of(entry.first), key.c_str(), "unknown key");
  }
}

std::string Reader::join(const char* key) const {
  return key_path_.empty() ? std::string(key) : key_path_ + "." + key;
}

int Reader::line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

void Reader::fail(int line, const char* key, const std::string& problem) const {
  throw ConfigError(file_, line, (key && *key) ? join(key) : key_path_, problem);
}

std::string Reader::number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace lola::config
