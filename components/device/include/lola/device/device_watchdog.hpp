// What a device does when commands stop: hold the last command, then damp (DESIGN.md
// section 8, "hal killed"). Armed by the first accepted command: a device that never got
// one keeps holding its reset posture (standby), so the simulator alone stands.
#pragma once

#include <cstdint>

#include "lola/config/config.hpp"

namespace lola::device {

struct WatchdogConfig {
  double hold_after_s = 0.02;  // no command for this long: hold the last commanded position [s]
  double damp_after_s = 0.5;   // no command for this long: damp (zero stiffness) [s]
  template <class V>
  void visit(V& v) {
    v.field("hold_after_s", hold_after_s, "[s]", config::Range{0.001, 10.0});
    v.field("damp_after_s", damp_after_s, "[s], >= hold_after_s", config::Range{0.001, 60.0});
  }
};

enum class WatchdogState { kStandby, kCommanded, kHolding, kDamping };

class DeviceWatchdog {
 public:
  /// `tick_s`: the device tick [s].
  DeviceWatchdog(const WatchdogConfig& config, double tick_s)
      : hold_ticks_(static_cast<uint64_t>(config.hold_after_s / tick_s + 0.5)),
        damp_ticks_(static_cast<uint64_t>(config.damp_after_s / tick_s + 0.5)) {}

  /// An accepted command arrived at tick `now`.
  void command_accepted(uint64_t now) {
    last_command_ = now;
    armed_ = true;
  }
  /// The state at tick `now`.
  WatchdogState state(uint64_t now) const {
    if (!armed_) return WatchdogState::kStandby;
    const uint64_t silent = now - last_command_;
    if (silent >= damp_ticks_) return WatchdogState::kDamping;
    if (silent >= hold_ticks_) return WatchdogState::kHolding;
    return WatchdogState::kCommanded;
  }
  void reset() { armed_ = false; }

 private:
  uint64_t hold_ticks_;
  uint64_t damp_ticks_;
  uint64_t last_command_ = 0;
  bool armed_ = false;
};

}  // namespace lola::device
