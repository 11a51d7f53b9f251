// Parameters of the lola_sim process (config/lola_sim.yaml): the physics and the device
// behaviour on the bus.
#pragma once

#include <string>

#include "lola/config/config.hpp"
#include "lola/device/command_check.hpp"
#include "lola/device/device_watchdog.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::sim {

struct DeviceNodeConfig {
  // realtime: 1 kHz wall clock; lockstep: tick k+1 once the command for it is there.
  std::string time_mode = "realtime";
  double lockstep_timeout_s = 0.5;    // lockstep: advance anyway after this long without a command [s]
  bool publish_truth = true;          // publish sim/truth (tests and metrics only)
  bool start_paused = false;          // hold tick 0 until a sim/control RUN (a scenario starts the clock)
  double max_push_force = 5000.0;     // pushes above this |force| are rejected [N]
  double max_push_duration_s = 10.0;  // pushes longer than this are rejected [s]
  device::CommandCheckConfig commands;
  device::WatchdogConfig watchdog;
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
