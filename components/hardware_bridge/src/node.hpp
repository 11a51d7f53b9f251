// lola_hardware_bridge on the bus: the robot's wire protocol (docs/hardware_protocol.md) on
// one side, the device topics on the other, with exactly the simulator's QoS and contract, so
// that nothing else in the graph changes when it replaces the simulator (DESIGN.md 2, 5).
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp, as lola_sim):
//   in   udp  listen (47801)         STATE frames from the robot, 1 kHz
//   out  udp  robot (47800)          COMMAND frames, one per device/command sample
//   out  rt/lola/device/state        DeviceState   every fresh STATE frame, once (lola.stream)
//   in   rt/lola/device/command      JointCommand  lola.stream (lockstep) / lola.stream.latest
//   out  rt/lola/health              Health        ~10 Hz: link counters, RTT, latency, robot's
//
// Watchdog: no fresh STATE frame for stale_after_s (lockstep: lockstep_stale_after_s) →
// health STALE; nothing is published meanwhile (only fresh frames ever are).
#pragma once

#include "lola/bus/node.hpp"
#include "lola/hardware_bridge/node_config.hpp"

namespace lola::hardware_bridge {

/// Runs the bridge until shutdown; returns the process exit code.
int run_bridge_node(bus::NodeContext& ctx, const BridgeNodeConfig& config);

}  // namespace lola::hardware_bridge
