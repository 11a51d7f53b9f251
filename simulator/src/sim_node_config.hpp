// Parameters of the lola_sim process (config/lola_sim.yaml): the physics and the device
// behaviour on the bus.
#pragma once

#include <string>

#include "lola/config/config.hpp"
#include "lola/device/command_check.hpp"
#include "lola/device/device_watchdog.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::sim {

/// The simulator as the robot's embedded controller (docs/hardware_protocol.md): the wire
/// protocol over UDP instead of the DDS device topics (`--device udp://HOST:PORT`).
struct DeviceLinkConfig {
  std::string device = "dds";  // "dds": the device topics; "udp://HOST:PORT": receive COMMAND frames there
  std::string controller = "127.0.0.1:47801";  // where STATE frames go (HOST:PORT)
  // Lockstep over UDP: STATE(k) is sent again after this long without the command answering
  // it (a lost frame costs this, not the lockstep timeout) [s].
  double lockstep_resend_s = 0.02;
  hardware_protocol::UdpFaultConfig faults;  // injected into the STATE frames sent (tests)
  template <class V>
  void visit(V& v) {
    v.field("device", device, "dds, or udp://HOST:PORT to serve the wire protocol on");
    v.field("controller", controller, "HOST:PORT the STATE frames go to");
    v.field("lockstep_resend_s", lockstep_resend_s, "[s]", config::Range{0.001, 10.0});
    v.section("faults", faults, "faults injected into the STATE frames sent (tests)");
  }
};

struct DeviceNodeConfig {
  // realtime: 1 kHz wall clock; lockstep: tick k+1 once the command for it is there.
  std::string time_mode = "realtime";
  double lockstep_timeout_s = 5.0;    // lockstep: advance anyway after this long without a command [s]
  bool publish_truth = true;          // publish sim/truth (tests and metrics only)
  bool start_paused = false;          // hold tick 0 until a sim/control RUN (a scenario starts the clock)
  double max_push_force = 5000.0;     // pushes above this |force| are rejected [N]
  double max_push_duration_s = 10.0;  // pushes longer than this are rejected [s]
  device::CommandCheckConfig commands;
  device::WatchdogConfig watchdog;
  DeviceLinkConfig link;
  template <class V>
  void visit(V& v) {
    v.choice("time_mode", time_mode, {"realtime", "lockstep"},
             "how ticks advance (DESIGN.md section 4)");
    v.field("lockstep_timeout_s", lockstep_timeout_s, "[s]", config::Range{0.001, 60.0});
    v.field("publish_truth", publish_truth, "publish sim/truth");
    v.field("start_paused", start_paused, "wait at tick 0 for a sim/control RUN");
    v.field("max_push_force", max_push_force, "[N]", config::Range{0.0, 1e5});
    v.field("max_push_duration_s", max_push_duration_s, "[s]", config::Range{0.0, 600.0});
    v.section("commands", commands, "checks of device/command");
    v.section("watchdog", watchdog, "no commands: hold, then damp");
    v.section("link", link, "the device as the wire protocol over UDP (default: DDS)");
  }
};

struct SimNodeConfig {
  SimulationConfig physics;
  DeviceNodeConfig device;
  template <class V>
  void visit(V& v) {
    v.section("physics", physics, "the simulated robot and world");
    v.section("device", device, "the device on the bus");
  }
};

}  // namespace lola::sim
