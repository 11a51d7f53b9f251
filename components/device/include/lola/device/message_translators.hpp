// Bus message <-> device struct translators (no DDS entities, only the generated types).
#pragma once

#include "lola/device/command_check.hpp"
#include "lola_msgs/msg/JointCommand.h"

namespace lola::device {

/// Copies a JointCommand into preallocated set points (sizes = the message's 24 joints).
inline void from_message(const lola_msgs::msg::JointCommand& m, JointSetpoints& out) {
  out.tick = m.tick();
  out.state_tick = m.state_tick();
  out.mode = m.mode();
  out.position = Eigen::Map<const Eigen::VectorXd>(m.position().data(), m.position().size());
  out.velocity = Eigen::Map<const Eigen::VectorXd>(m.velocity().data(), m.velocity().size());
}

}  // namespace lola::device
