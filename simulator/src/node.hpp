// lola_sim on the bus: the simulated robot as the device (DESIGN.md sections 2-4).
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/device/command  JointCommand    set points for tick k+1, answering state k
//   in   rt/lola/sim/push        PushCommand     external force on a link
//   in   rt/lola/sim/control     SimControl      RUN / PAUSE / RESET / SHUTDOWN
//   out  rt/lola/device/state    DeviceState     1 kHz (sim time), noisy sensors
//   out  rt/lola/sim/truth       GroundTruth     1 kHz, exact state (tests, metrics)
//   out  rt/lola/health          Health          ~10 Hz, command and push counters
//
// Time (device.time_mode): realtime paces ticks at 1 kHz of wall time; a command that is not
// there at the tick is a miss (counted) and the last one is held. Lockstep advances tick k to
// k+1 once the command for k+1 arrived, or after lockstep_timeout_s (logged and counted).
// Commands pass lola::device::CommandChecker; rejected ones never reach the physics.
#pragma once

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "sim_node_config.hpp"

namespace lola::sim {

/// Runs the simulator on the bus until shutdown; returns the process exit code.
int run_simulator_node(bus::NodeContext& ctx, const model::Robot& robot,
                       const SimNodeConfig& config);

}  // namespace lola::sim
