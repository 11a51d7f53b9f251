#include "lola/hal/command_gate.hpp"

#include <cmath>
#include <cstdio>

namespace lola::hal {

const char* gate_mode_name(GateMode mode) {
  switch (mode) {
    case GateMode::kIdle:
      return "idle";
    case GateMode::kForwarding:
      return "forwarding";
    case GateMode::kExtrapolating:
      return "extrapolating";
    case GateMode::kHolding:
      return "holding";
    case GateMode::kDamping:
      return "damping";
  }
  return "?";
}

CommandGate::CommandGate(const model::Model& model, const CommandGateConfig& config, double tick_s)
    : checker_(model, config.check),
      config_(config),
      tick_s_(tick_s),
      damp_ticks_(static_cast<uint64_t>(std::llround(config.damp_after_s / tick_s))) {
  const int n = model.joint_count();
  velocity_limit_.resize(n);
  for (int j = 0; j < n; ++j)
    velocity_limit_[j] = model.joints()[j].limits.velocity;
  last_.position = Eigen::VectorXd::Zero(n);
  last_.velocity = Eigen::VectorXd::Zero(n);
  idle_position_ = Eigen::VectorXd::Zero(0);
}

device::CommandCheck CommandGate::accept(const device::JointSetpoints& in, uint64_t now,
                                         device::JointSetpoints& out) {
  device::CommandCheck check = checker_.check(in, now, out);
  if (!check.ok()) return check;
  if (mode_ == GateMode::kForwarding || mode_ == GateMode::kExtrapolating) {
    // Only against a command the drives are still following; after a hold or damp the
    // controller resynchronizes to the measured posture, which the device checks.
    const double ticks = static_cast<double>(out.tick > last_.tick ? out.tick - last_.tick : 1);
    for (int j = 0; j < out.position.size(); ++j) {
      const double step = std::abs(out.position[j] - last_.position[j]);
      const double allowed =
          config_.max_step_factor * velocity_limit_[j] * tick_s_ * ticks + config_.max_step_margin;
      if (step > allowed) {
        device::CommandCheck c;
        c.verdict = device::CommandVerdict::kRejected;
        std::snprintf(c.reason.data(), c.reason.size(),
                      "joint %d jumps %.4f rad in %.0f ticks (at most %.4f)", j, step, ticks,
                      allowed);
        return c;
      }
    }
  }
  last_ = out;
  mode_ = GateMode::kForwarding;
  misses_ = 0;
  return check;
}

bool CommandGate::on_device_tick(uint64_t state_tick, device::JointSetpoints& out) {
  out.tick = state_tick + 1;
  out.state_tick = state_tick;
  if (mode_ == GateMode::kIdle) {
    // No controller yet: answer every tick with a hold of the current posture, so that the
    // device's watchdog is armed and a lockstep device advances.
    out.mode = static_cast<uint8_t>(device::DriveCommandMode::kHold);
    out.position = idle_position_;
    out.velocity.setZero();
    return true;
  }
  // The controller answers sample k with the command for k + 1 after this call, so sample k
  // checks the command for tick k (the answer to sample k - 1): a miss only if that is absent.
  // (Or the gate answered the rejected sample before: that answer is the command for tick.)
  if (last_.tick >= state_tick || answered_rejected_ == state_tick) return false;
  substitute(state_tick, out);
  return true;
}

bool CommandGate::on_rejected_device_tick(uint64_t state_tick, device::JointSetpoints& out) {
  out.tick = state_tick + 1;
  out.state_tick = state_tick;
  if (mode_ == GateMode::kIdle) {
    if (!has_idle_position()) return false;  // no posture known yet: nothing safe to send
    out.mode = static_cast<uint8_t>(device::DriveCommandMode::kHold);
    out.position = idle_position_;
    out.velocity.setZero();
    return true;
  }
  substitute(state_tick, out);
  answered_rejected_ = out.tick;
  return true;
}

void CommandGate::substitute(uint64_t state_tick, device::JointSetpoints& out) {
  const uint64_t silent = state_tick + 1 - last_.tick;  // ticks since the last command
  ++misses_;
  out.velocity = last_.velocity;
  if (silent <= static_cast<uint64_t>(config_.extrapolate_ticks)) {
    mode_ = GateMode::kExtrapolating;
    out.mode = static_cast<uint8_t>(device::DriveCommandMode::kPosition);
    out.position = last_.position + last_.velocity * (tick_s_ * static_cast<double>(silent));
  } else {
    mode_ = silent >= damp_ticks_ ? GateMode::kDamping : GateMode::kHolding;
    out.mode = static_cast<uint8_t>(mode_ == GateMode::kDamping ? device::DriveCommandMode::kDamp
                                                                : device::DriveCommandMode::kHold);
    out.position = last_.position;
    out.velocity.setZero();
  }
}

}  // namespace lola::hal
