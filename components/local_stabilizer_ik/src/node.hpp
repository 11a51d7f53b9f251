#pragma once

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/local_stabilizer_ik/node_config.hpp"

namespace lola::local_stabilizer_ik {

/// The process's body: runs until shutdown; the exit code.
int run_local_stabilizer_ik_node(bus::NodeContext& ctx, const model::Robot& robot,
                                 const NodeConfig& config);

}  // namespace lola::local_stabilizer_ik
