// Minimal leveled logging to stderr for the node processes.
//
// stdout is reserved for the lines other programs read (READY, results); everything a
// person reads goes to stderr, one line per call, so compose can prefix and store it.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace lola::log {

enum class Level { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

/// Parses "error", "warn", "info", "debug"; nullopt for anything else.
std::optional<Level> parse_level(std::string_view text);
void set_level(Level level);
Level level();
/// Prefix written before every line (the component name).
void set_component(std::string name);

/// Writes one line "<component> <level>: <message>" if `level` is enabled. Thread-safe.
void write(Level level, std::string_view message);

/// True for the 1st, 10th, 100th, ... occurrence of something counted: log those, so a
/// flood of bad input cannot flood the log.
inline bool worth_logging(int64_t count) {
  while (count >= 10 && count % 10 == 0)
    count /= 10;
  return count == 1;
}

namespace detail {
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace detail

template <class... Args>
void error(const Args&... args) {
  write(Level::kError, detail::concat(args...));
}
template <class... Args>
void warn(const Args&... args) {
  if (level() >= Level::kWarn) write(Level::kWarn, detail::concat(args...));
}
/// Counts one more occurrence in `counter` and warns with `args` and the count when it is
/// worth_logging(): for refused input, which may come in floods.
template <class... Args>
void warn_counted(std::atomic<int64_t>& counter, const Args&... args) {
  const int64_t n = counter.fetch_add(1) + 1;
  if (worth_logging(n)) warn(args..., " (", n, " so far)");
}
template <class... Args>
void info(const Args&... args) {
  if (level() >= Level::kInfo) write(Level::kInfo, detail::concat(args...));
}
template <class... Args>
void debug(const Args&... args) {
  if (level() >= Level::kDebug) write(Level::kDebug, detail::concat(args...));
}

}  // namespace lola::log
