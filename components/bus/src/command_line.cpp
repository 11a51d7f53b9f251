#include "lola/bus/command_line.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace lola::bus {

bool parse_value(const std::string& text, std::string& out) {
  out = text;
  return true;
}

bool parse_value(const std::string& text, long& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtol(text.c_str(), &end, 10);
  return *end == '\0' && errno == 0;
}

bool parse_value(const std::string& text, int& out) {
  long value = 0;
  if (!parse_value(text, value) || value < INT32_MIN || value > INT32_MAX) return false;
  out = static_cast<int>(value);
  return true;
}

bool parse_value(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text.c_str(), &end);
  return *end == '\0' && errno == 0 && std::isfinite(out);
}

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void CommandLine::add_switch(const std::string& flag, const std::string& help, bool* target) {
  auto given = std::make_shared<bool>(false);
  flags_.push_back(Flag{flag, "", help,
                        [given](const std::string&) {
                          *given = true;
                          return true;
                        },
                        [given, target] {
                          if (*given) *target = true;
                        }});
}

CommandLine::Status CommandLine::parse(int argc, char** argv, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") return Status::kHelp;
    std::string value;
    bool has_inline_value = false;
    if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_inline_value = true;
    }
    const Flag* flag = nullptr;
    for (const Flag& f : flags_) {
      if (f.name == arg) flag = &f;
    }
    if (!flag) {
      error = "unknown flag '" + arg + "'";
      return Status::kUsageError;
    }
    if (flag->value_name.empty()) {
      if (has_inline_value) {
        error = flag->name + " takes no value";
        return Status::kUsageError;
      }
    } else if (!has_inline_value) {
      if (i + 1 >= argc) {
        error = flag->name + " needs a value (" + flag->value_name + ")";
        return Status::kUsageError;
      }
      value = argv[++i];
    }
    if (!flag->parse(value)) {
      error = flag->name + ": '" + value + "' is not a valid " + flag->value_name;
      return Status::kUsageError;
    }
  }
  return Status::kOk;
}

void CommandLine::apply() const {
  for (const Flag& f : flags_)
    f.apply();
}

std::string CommandLine::usage() const {
  std::ostringstream out;
  out << "usage: " << program_ << " [flags]\n" << summary_ << "\n\nflags:\n";
  out << "  --help                 print this help and exit\n";
  for (const Flag& f : flags_) {
    std::string left = f.name + (f.value_name.empty() ? "" : " " + f.value_name);
    out << "  " << left;
    for (std::size_t n = left.size(); n < 21; ++n)
      out << ' ';
    out << "  " << f.help << "\n";
  }
  return out.str();
}

}  // namespace lola::bus
