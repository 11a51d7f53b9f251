// Polling with a deadline, for conditions that have no event to wait on (a file's content).
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace lola::test {

// Evaluates `condition` every `period` until it holds (true) or `timeout` has passed (false).
inline bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds period = std::chrono::milliseconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(period);
  }
}

}  // namespace lola::test
