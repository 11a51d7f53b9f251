#pragma once

#include "lola/bus/node.hpp"
#include "lola/observer/node_config.hpp"

namespace lola::observer {

/// The process's body (ports: src/node.cpp): runs until shutdown; the exit code.
/// `config.algorithm.model` holds the robot's mass properties already.
int run_observer_node(bus::NodeContext& ctx, const NodeConfig& config);

}  // namespace lola::observer
