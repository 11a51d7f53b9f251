// Parameters of the lola_hardware_bridge process (config/hardware_bridge.yaml).
#pragma once

#include <string>

#include "lola/config/config.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"

namespace lola::hardware_bridge {

struct BridgeNodeConfig {
  // realtime: newest-sample device/command reader; lockstep: reliable reader (DESIGN.md 4).
  std::string time_mode = "realtime";
  std::string listen = "127.0.0.1:47801";  // STATE frames arrive here (HOST:PORT, bound)
  std::string robot = "127.0.0.1:47800";   // COMMAND frames go here; STATE frames only from it
  double stale_after_s = 0.1;              // realtime: no fresh STATE frame for this long: stale [s]
  double lockstep_stale_after_s = 2.0;     // lockstep: the same (the controller paces the robot) [s]
  double late_after_s = 0.002;             // realtime: arrival jitter beyond this is late [s]
  // After publishing STATE(k) as device/state, how long the bridge waits for the command for
  // k + 1 before it reads the link again (a later command is still sent when it comes) [s].
  double command_wait_s = 0.0009;
  double lockstep_command_wait_s = 4.0;    // the same in lockstep [s]
  // Realtime: a command for a tick up to this much older than the one wanted (it answers an
  // earlier STATE frame: the loop took longer than a tick) is still forwarded if it is newer
  // than the last one sent; the robot takes commands up to its own max_age_ticks (20) old.
  // 0: only the command for the tick wanted [ticks].
  int command_max_age_ticks = 20;
  // A STATE frame of the tick published last (the robot re-sent it) is published again only
  // this long after that tick's last publication [s].
  double republish_after_s = 0.09;
  hardware_protocol::UdpFaultConfig faults;  // injected into the COMMAND frames sent (tests)
  template <class V>
  void visit(V& v) {
    v.choice("time_mode", time_mode, {"realtime", "lockstep"},
             "how the device/command reader works (DESIGN.md section 4)");
    v.field("listen", listen, "HOST:PORT the STATE frames arrive on");
    v.field("robot", robot, "HOST:PORT of the robot's command port");
    v.field("stale_after_s", stale_after_s, "[s]", config::Range{0.001, 60.0});
    v.field("lockstep_stale_after_s", lockstep_stale_after_s, "[s]", config::Range{0.001, 600.0});
    v.field("late_after_s", late_after_s, "[s], 0: not counted", config::Range{0.0, 10.0});
    v.field("command_wait_s", command_wait_s, "[s]", config::Range{0.0, 1.0});
    v.field("lockstep_command_wait_s", lockstep_command_wait_s, "[s]", config::Range{0.0, 10.0});
    v.field("command_max_age_ticks", command_max_age_ticks, "[ticks]", config::Range{0, 1000});
    v.field("republish_after_s", republish_after_s, "[s]", config::Range{0.0, 10.0});
    v.section("faults", faults, "faults injected into the COMMAND frames sent (tests)");
  }
};

}  // namespace lola::hardware_bridge
