// Command-line flags of a node: typed, validated at parse time, applied after the config
// file so that a flag overrides the file.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace lola::bus {

/// Parses `text` into `out`; false if it is not a valid value of the type.
bool parse_value(const std::string& text, std::string& out);
bool parse_value(const std::string& text, int& out);
bool parse_value(const std::string& text, long& out);
bool parse_value(const std::string& text, double& out);

class CommandLine {
 public:
  enum class Status { kOk, kHelp, kUsageError };

  CommandLine(std::string program, std::string summary);

  /// A flag with a value: `--flag VALUE` or `--flag=VALUE`.
  template <class T>
  void add(const std::string& flag, const std::string& value_name, const std::string& help,
           T* target) {
    auto parsed = std::make_shared<std::optional<T>>();
    flags_.push_back(Flag{flag, value_name, help,
                          [parsed](const std::string& text) {
                            T value{};
                            if (!parse_value(text, value)) return false;
                            *parsed = value;
                            return true;
                          },
                          [parsed, target] {
                            if (*parsed) *target = **parsed;
                          }});
  }
  /// A switch without a value.
  void add_switch(const std::string& flag, const std::string& help, bool* target);

  /// Parses argv; on kUsageError `error` says what was wrong. Values are not yet applied.
  Status parse(int argc, char** argv, std::string& error);
  /// Writes the parsed values into their targets (flags not given leave them alone).
  void apply() const;
  std::string usage() const;

 private:
  struct Flag {
    std::string name;
    std::string value_name;  // empty for a switch
    std::string help;
    std::function<bool(const std::string&)> parse;
    std::function<void()> apply;
  };
  std::string program_;
  std::string summary_;
  std::vector<Flag> flags_;
};

}  // namespace lola::bus
