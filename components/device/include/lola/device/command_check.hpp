// The device's last line of defence for joint commands (simulator, hardware bridge; the
// hal runs the same checks before forwarding): a command that is malformed never reaches a
// drive. Checked per command, against the device tick it arrives at:
//   - mode is one of position / hold / damp;
//   - every set point is finite;
//   - tick is fresh: not older than max_age_ticks, not more than max_lead_ticks ahead;
//   - positions within the joint limits, or within position_margin outside (then clamped);
//     farther outside: rejected (a wrong unit or joint order, not a rounding error);
//   - velocities within velocity_factor x the joint's speed limit (then clamped to the limit).
// No DDS, no allocation: the bus message is translated to JointSetpoints by the node.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "lola/config/config.hpp"
#include "lola/model/model.hpp"

namespace lola::device {

enum class DriveCommandMode : uint8_t {
  kPosition = 0,
  kHold = 1,
  kDamp = 2
};  // = JointCommand MODE_*

/// A joint command as the device sees it (translated from lola_msgs JointCommand).
struct JointSetpoints {
  uint64_t tick = 0;         // device tick the command is for
  uint64_t state_tick = 0;   // device/state tick it was computed from
  uint8_t mode = 0;          // DriveCommandMode value (checked)
  Eigen::VectorXd position;  // [rad], Model joint order
  Eigen::VectorXd velocity;  // [rad/s]
};

struct CommandCheckConfig {
  double position_margin =
      0.05;  // clamp up to this far outside a joint's range, reject beyond [rad]
  double velocity_factor = 1.5;  // reject |qdot_d| above this x the speed limit, clamp below [-]
  int max_age_ticks = 20;        // reject commands for ticks older than now - this [ticks]
  int max_lead_ticks = 2;        // reject commands for ticks later than now + this [ticks]
  template <class V>
  void visit(V& v) {
    v.field("position_margin", position_margin, "clamp zone outside the joint range [rad]",
            config::Range{0.0, 0.5});
    v.field("velocity_factor", velocity_factor, "reject above this x the speed limit",
            config::Range{1.0, 10.0});
    v.field("max_age_ticks", max_age_ticks, "oldest accepted tick, behind now",
            config::Range{0, 10000});
    v.field("max_lead_ticks", max_lead_ticks, "newest accepted tick, ahead of now",
            config::Range{0, 1000});
  }
};

enum class CommandVerdict { kAccepted, kClamped, kRejected };

/// The outcome of one check. `reason` names the first problem (empty when accepted).
struct CommandCheck {
  CommandVerdict verdict = CommandVerdict::kAccepted;
  std::array<char, 160> reason{};  // NUL-terminated, no allocation
  bool ok() const { return verdict != CommandVerdict::kRejected; }
};

class CommandChecker {
 public:
  CommandChecker(const model::Model& model, const CommandCheckConfig& config);

  /// Checks `in` at device tick `now`; on success writes the set points to apply into `out`
  /// (clamped where needed; sizes must be Model::joint_count()). `out` is untouched when the
  /// command is rejected.
  CommandCheck check(const JointSetpoints& in, uint64_t now, JointSetpoints& out) const;

  int joint_count() const { return static_cast<int>(lower_.size()); }

 private:
  const model::Model& model_;
  CommandCheckConfig config_;
  Eigen::VectorXd lower_, upper_, velocity_limit_;
};

}  // namespace lola::device
