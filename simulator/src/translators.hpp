// Simulator structs -> bus messages (tested in tests/integration/sim through the bus).
#pragma once

#include "lola/sim/robot_simulation.hpp"
#include "lola_msgs/msg/DeviceState.h"
#include "lola_msgs/msg/GroundTruth.h"
#include "lola_msgs/msg/PushCommand.h"

namespace lola::sim {

/// `status` = DeviceState_Constants bits for the device as a whole.
void to_message(const SensorReadings& r, int64_t stamp_ns, uint32_t status,
                uint32_t commands_missed, lola_msgs::msg::DeviceState& m);
void to_message(const TruthState& t, int64_t stamp_ns, lola_msgs::msg::GroundTruth& m);

}  // namespace lola::sim
