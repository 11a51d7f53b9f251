// Parameters of the hal process (config/hal.yaml).
#pragma once

#include <string>

#include "lola/config/config.hpp"
#include "lola/hal/command_gate.hpp"
#include "lola/hal/sensor_conversion.hpp"

namespace lola::hal {

struct HalConfig {
  std::string time_mode =
      "realtime";                // realtime: newest-sample readers; lockstep: reliable readers
  double tick_s = 0.001;         // device tick [s]
  double device_stale_s = 0.02;  // no accepted device sample for this long: stale [s]
  SensorCheckConfig sensors;
  CommandGateConfig commands;
  template <class V>
  void visit(V& v) {
    v.choice("time_mode", time_mode, {"realtime", "lockstep"}, "reader QoS (DESIGN.md section 4)");
    v.field("tick_s", tick_s, "device tick [s]", config::Range{1e-4, 0.01});
    v.field("device_stale_s", device_stale_s, "[s]", config::Range{0.002, 10.0});
    v.section("sensors", sensors, "device sample checks and conversion");
    v.section("commands", commands, "joint command checks and the controller watchdog");
  }
};

}  // namespace lola::hal
