#pragma once

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/node_config.hpp"

namespace lola::mpc_stabilizer {

/// The process's body: runs until shutdown; the exit code.
int run_mpc_stabilizer_node(bus::NodeContext& ctx, const model::Robot& robot, const NodeConfig& config);

}  // namespace lola::mpc_stabilizer
