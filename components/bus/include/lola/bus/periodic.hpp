// Absolute-time periodic wake-up on CLOCK_MONOTONIC (no drift, no allocation), the
// realtime loop's clock (the ros2_control pattern: read, update, write, sleep until next).
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>

namespace lola::bus {

/// Nanoseconds on CLOCK_MONOTONIC.
inline int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::chrono::nanoseconds period)
      : period_ns_(period.count()), next_ns_(monotonic_ns() + period_ns_) {}

  /// Sleeps until the next period boundary. A period already past is an overrun: it is
  /// counted and the schedule restarts from now (no burst of catch-up ticks).
  void wait_next() {
    const int64_t now = monotonic_ns();
    if (now > next_ns_ + period_ns_) {
      ++overruns_;
      next_ns_ = now;
    }
    timespec ts{static_cast<time_t>(next_ns_ / 1000000000),
                static_cast<long>(next_ns_ % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
    next_ns_ += period_ns_;
  }
  uint64_t overruns() const { return overruns_; }

 private:
  int64_t period_ns_;
  int64_t next_ns_;
  uint64_t overruns_ = 0;
};

}  // namespace lola::bus
