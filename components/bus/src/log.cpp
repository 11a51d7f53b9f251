#include "lola/bus/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace lola::log {
namespace {
std::atomic<Level> g_level{Level::kInfo};
std::mutex g_mutex;
std::string g_component;  // guarded by g_mutex

const char* level_name(Level level) {
  switch (level) {
    case Level::kError:
      return "error";
    case Level::kWarn:
      return "warn";
    case Level::kInfo:
      return "info";
    case Level::kDebug:
      return "debug";
  }
  return "?";
}
}  // namespace

std::optional<Level> parse_level(std::string_view text) {
  for (Level l : {Level::kError, Level::kWarn, Level::kInfo, Level::kDebug}) {
    if (text == level_name(l)) return l;
  }
  return std::nullopt;
}

void set_level(Level level) {
  g_level.store(level);
}
Level level() {
  return g_level.load(std::memory_order_relaxed);
}

void set_component(std::string name) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_component = std::move(name);
}

void write(Level level, std::string_view message) {
  if (level > g_level.load(std::memory_order_relaxed)) return;
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s%s%s: %.*s\n", g_component.c_str(), g_component.empty() ? "" : " ",
               level_name(level), static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
}

}  // namespace lola::log
