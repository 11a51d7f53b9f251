#pragma once

#include "hal_config.hpp"
#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"

namespace lola::hal {

/// Runs the hal on the bus until shutdown (ports: src/node.cpp); returns the exit code.
int run_hal_node(bus::NodeContext& ctx, const model::Robot& robot, const HalConfig& config);

}  // namespace lola::hal
