// Wire frames <-> DDS device messages (docs/hardware_protocol.md section 9). No DDS entities,
// only the generated types; no allocation (fixed-size arrays on both sides). Used by the
// bridge (STATE -> DeviceState, JointCommand -> COMMAND) and by the simulator when it plays
// the robot (DeviceState -> STATE, COMMAND -> JointCommand).
#pragma once

#include "lola/hardware_protocol/frames.hpp"
#include "lola_msgs/msg/DeviceState.h"
#include "lola_msgs/msg/JointCommand.h"

namespace lola::hardware_bridge {

/// Every DeviceState field into its frame field (the header's session and sequence, the
/// motor current, the echo and the link counters are left as they are).
void to_frame(const lola_msgs::msg::DeviceState& m, hardware_protocol::StateFrame& f);
/// The frame's DeviceState fields into `m`.
void to_message(const hardware_protocol::StateFrame& f, lola_msgs::msg::DeviceState& m);

/// Every JointCommand field into its frame field (session and sequence left as they are).
/// A mode outside 0-2 is copied as is: the robot's decode() rejects it (bad_field).
void to_frame(const lola_msgs::msg::JointCommand& m, hardware_protocol::CommandFrame& f);
void to_message(const hardware_protocol::CommandFrame& f, lola_msgs::msg::JointCommand& m);

}  // namespace lola::hardware_bridge
