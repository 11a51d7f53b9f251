// The hal's output side: what reaches device/command.
//
// Every control/joint_command passes lola::device::CommandChecker (finite, mode, fresh tick,
// position and velocity limits) and a rate-of-change check against the last forwarded set
// point (a jump no drive could follow is a fault upstream, not a command). A rejected
// command is never forwarded.
//
// The controller watchdog runs at each device tick. Before the controller's first command the
// gate answers each tick with a hold of the posture it found (so a lockstep device advances
// and the device's own watchdog is armed). After it, a tick without a command is a miss; for up to `extrapolate_ticks` misses the gate
// forwards the last command extrapolated with its velocity (a late controller rides through),
// then MODE_HOLD, then after `damp_after_s` MODE_DAMP (DESIGN.md section 8).
// No DDS, no allocation per command.
#pragma once

#include <array>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/device/command_check.hpp"

namespace lola::hal {

struct CommandGateConfig {
  device::CommandCheckConfig check;
  double max_step_factor =
      2.0;  // accepted |q_d - q_d,last| <= this x speed limit x elapsed ticks x dt ...
  double max_step_margin = 0.005;  // ... + this [rad]
  int extrapolate_ticks = 5;       // misses ridden through by extrapolation before holding [ticks]
  double damp_after_s = 1.0;       // no controller command for this long: damp [s]
  template <class V>
  void visit(V& v) {
    v.section("check", check, "limits, finiteness, freshness");
    v.field("max_step_factor", max_step_factor, "x speed limit per tick",
            config::Range{1.0, 100.0});
    v.field("max_step_margin", max_step_margin, "[rad]", config::Range{0.0, 0.5});
    v.field("extrapolate_ticks", extrapolate_ticks, "[ticks]", config::Range{0, 1000});
    v.field("damp_after_s", damp_after_s, "[s]", config::Range{0.001, 60.0});
  }
};

/// What the gate does at a device tick without a controller command.
enum class GateMode { kIdle, kForwarding, kExtrapolating, kHolding, kDamping };
const char* gate_mode_name(GateMode mode);

class CommandGate {
 public:
  CommandGate(const model::Model& model, const CommandGateConfig& config, double tick_s);

  /// A controller command at device tick `now` (the tick of the newest device sample + 1).
  /// Returns the check; when ok(), `out` holds what to forward.
  device::CommandCheck accept(const device::JointSetpoints& in, uint64_t now,
                              device::JointSetpoints& out);

  /// At a new device sample of tick `state_tick`: if the controller missed its command for
  /// tick state_tick (its answer to the sample before; the answer to this one comes after
  /// this call), or there is no controller yet, fills `out` with the gate's own command for
  /// state_tick + 1 and returns true. `measured` is the sample's joint position (held while
  /// idle).
  bool on_device_tick(uint64_t state_tick, device::JointSetpoints& out);
  /// The device sample of `state_tick` was rejected: the controller never sees it and does
  /// not answer it, so the gate does, with its own command for state_tick + 1 by the rules
  /// of a miss (extrapolated, then held, then damped; the idle hold before the controller's
  /// first command). A lockstep device thus gets one answer per tick, and a real one is not
  /// left to its own watchdog. False if there is nothing safe to send (no posture known yet).
  bool on_rejected_device_tick(uint64_t state_tick, device::JointSetpoints& out);
  /// The posture held while no controller has commanded yet (the device's measured one at
  /// the first sample; set by the node).
  void set_idle_position(const Eigen::VectorXd& q) { idle_position_ = q; }

  GateMode mode() const { return mode_; }
  uint64_t misses() const { return misses_; }
  /// Forget the controller (e.g. the device restarted): idle until a new first command.
  void reset() { mode_ = GateMode::kIdle; idle_position_.resize(0); }
  bool has_idle_position() const { return idle_position_.size() > 0; }

 private:
  // The gate's own command for state_tick + 1, from the controller's last one (last_).
  void substitute(uint64_t state_tick, device::JointSetpoints& out);

  device::CommandChecker checker_;
  CommandGateConfig config_;
  double tick_s_;
  uint64_t damp_ticks_;
  Eigen::VectorXd velocity_limit_;
  device::JointSetpoints last_;  // last forwarded controller command
  Eigen::VectorXd idle_position_;
  GateMode mode_ = GateMode::kIdle;
  uint64_t misses_ = 0;
  uint64_t answered_rejected_ = 0;  // tick of the last command sent for a rejected sample
};

}  // namespace lola::hal
