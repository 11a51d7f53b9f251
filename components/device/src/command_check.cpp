#include "lola/device/command_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lola::device {

CommandChecker::CommandChecker(const model::Model& model, const CommandCheckConfig& config)
    : model_(model), config_(config) {
  const int n = model.joint_count();
  lower_.resize(n);
  upper_.resize(n);
  velocity_limit_.resize(n);
  for (int j = 0; j < n; ++j) {
    const auto& limits = model.joints()[j].limits;
    lower_[j] = limits.lower;
    upper_[j] = limits.upper;
    velocity_limit_[j] = limits.velocity;
  }
}

namespace {
template <class... Args>
CommandCheck reject(const char* format, Args... args) {
  CommandCheck c;
  c.verdict = CommandVerdict::kRejected;
  std::snprintf(c.reason.data(), c.reason.size(), format, args...);
  return c;
}
}  // namespace

CommandCheck CommandChecker::check(const JointSetpoints& in, uint64_t now,
                                   JointSetpoints& out) const {
  const int n = joint_count();
  if (in.position.size() != n || in.velocity.size() != n)
    return reject("%d joint values, the robot has %d", static_cast<int>(in.position.size()), n);
  if (in.mode > static_cast<uint8_t>(DriveCommandMode::kDamp))
    return reject("unknown mode %u", static_cast<unsigned>(in.mode));
  if (in.tick + static_cast<uint64_t>(config_.max_age_ticks) < now)
    return reject("stale: command for tick %llu at tick %llu",
                  static_cast<unsigned long long>(in.tick), static_cast<unsigned long long>(now));
  if (in.tick > now + static_cast<uint64_t>(config_.max_lead_ticks))
    return reject("from the future: command for tick %llu at tick %llu",
                  static_cast<unsigned long long>(in.tick), static_cast<unsigned long long>(now));
  bool clamped = false;
  for (int j = 0; j < n; ++j) {
    const char* name = model_.joints()[j].name.c_str();
    const double q = in.position[j];
    const double qd = in.velocity[j];
    if (!std::isfinite(q)) return reject("position of %s is not finite", name);
    if (!std::isfinite(qd)) return reject("velocity of %s is not finite", name);
    if (q < lower_[j] - config_.position_margin || q > upper_[j] + config_.position_margin)
      return reject("position of %s %.4f rad is outside [%.4f, %.4f]", name, q, lower_[j],
                    upper_[j]);
    if (std::abs(qd) > config_.velocity_factor * velocity_limit_[j])
      return reject("velocity of %s %.3f rad/s is above %.1f x its limit %.3f", name, qd,
                    config_.velocity_factor, velocity_limit_[j]);
  }
  out.tick = in.tick;
  out.state_tick = in.state_tick;
  out.mode = in.mode;
  for (int j = 0; j < n; ++j) {
    const double q = std::clamp(in.position[j], lower_[j], upper_[j]);
    const double qd = std::clamp(in.velocity[j], -velocity_limit_[j], velocity_limit_[j]);
    clamped = clamped || q != in.position[j] || qd != in.velocity[j];
    out.position[j] = q;
    out.velocity[j] = qd;
  }
  CommandCheck c;
  if (clamped) {
    c.verdict = CommandVerdict::kClamped;
    std::snprintf(c.reason.data(), c.reason.size(), "set points clamped to the joint limits");
  }
  return c;
}

}  // namespace lola::device
