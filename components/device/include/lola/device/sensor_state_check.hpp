// What every consumer of rt/lola/sensors checks before it takes a sample: the hal publishes
// only checked, calibrated values (components/hal), so a sample that fails here did not come
// from it (a second writer, a corrupted or replayed sample: tests/fault/bad_input). Checked
// before the sample's tick counts (TickSequence), so a refused sample of the current tick
// does not make the hal's own sample of that tick look like a duplicate. No robot model: the
// bounds are physical, not the joints' limits (the hal checks those).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "lola/device/tick_sequence.hpp"
#include "lola_msgs/msg/SensorState.h"

namespace lola::device {

/// Why `m` cannot be a sample of the hal, or nullptr: a non-finite value anywhere, or
/// |inclination| > pi/2, |inclination rate| > 50 rad/s, |q| > 2 pi, |qdot| > 100 rad/s,
/// an IMU quaternion (VALID_IMU set) whose norm is off 1 by more than 0.01, a total normal force
/// outside
/// [-1e3, 1e5] N.
const char* sensor_state_problem(const lola_msgs::msg::SensorState& m);

/// What every consumer of rt/lola/sensors does first with a sample, in this order: its
/// content (sensor_state_problem), then its tick (TickSequence: refused if it does not
/// continue the hal's count). Content first, so a refused sample of the current tick does not
/// make the hal's own sample of that tick look like a duplicate. A refusal names the
/// consumer's health counter it belongs to; the consumer counts and logs it (log::warn_counted:
/// this library has no logger). No allocation.
class SensorsIntake {
 public:
  struct Result {
    TickSequence::Verdict tick = TickSequence::Verdict::kFirst;  // kStray if refused
    std::atomic<int64_t>* refused_by = nullptr;  // the refusal's counter, or nullptr: taken
    const char* reason = "";                     // why refused
    bool taken() const { return refused_by == nullptr; }
  };
  /// `invalid`: the counter of bad content, `stray`: of ticks that do not continue the count.
  SensorsIntake(std::atomic<int64_t>& invalid, std::atomic<int64_t>& stray)
      : invalid_(invalid), stray_(stray) {}
  /// The result stays valid until the next offer().
  const Result& offer(const lola_msgs::msg::SensorState& m);
  uint64_t last_tick() const { return ticks_.last(); }

 private:
  std::atomic<int64_t>& invalid_;
  std::atomic<int64_t>& stray_;
  TickSequence ticks_;
  Result result_;
  std::array<char, 64> stray_reason_{};
};

}  // namespace lola::device
