// lola_sim: the Bullet simulator of the LOLA-like biped as the device on the bus.
#include <optional>

#include "lola/bus/node.hpp"
#include "lola/device/robot_loading.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_sim",
      "Simulates the robot (Bullet) and serves the device topics: device/state out,\n"
      "device/command in; sim/push, sim/control in; sim/truth out.");
  lola::sim::SimNodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  long seed = -1;
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.add_time_mode_flags(&config.device.time_mode,
                           "advance a tick only once its command arrived (deterministic)",
                           "pace ticks at 1 kHz of wall time");
  node.cli().add("--seed", "N", "sensor noise seed (overrides physics.seed)", &seed);
  // The simulator as the robot's embedded controller (docs/hardware_protocol.md).
  auto& link = config.device.link;
  node.cli().add("--device", "dds|udp://HOST:PORT",
                 "serve the device topics (dds, default) or the wire protocol, receiving COMMAND "
                 "frames on HOST:PORT (device.link.device)",
                 &link.device);
  node.cli().add("--controller", "HOST:PORT",
                 "udp: where the STATE frames go (device.link.controller)", &link.controller);
  node.cli().add("--link-drop", "X", "udp: fraction of STATE frames dropped", &link.faults.drop);
  node.cli().add("--link-corrupt", "X", "udp: fraction with one bit flipped", &link.faults.corrupt);
  node.cli().add("--link-duplicate", "X", "udp: fraction sent twice", &link.faults.duplicate);
  node.cli().add("--link-reorder", "X", "udp: fraction sent after the next", &link.faults.reorder);
  node.cli().add("--link-delay-ms", "MS", "udp: added delay of every STATE frame [ms]",
                 &link.faults.delay_ms);
  long link_seed = -1;
  node.cli().add("--link-seed", "N", "udp: seed of the injected faults", &link_seed);
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  if (seed >= 0) config.physics.seed = static_cast<uint64_t>(seed);
  if (link_seed >= 0) link.faults.seed = static_cast<uint64_t>(link_seed);
  if (link.device != "dds") {
    try {
      lola::hardware_protocol::parse_udp_address(link.device);
      lola::hardware_protocol::parse_udp_address(link.controller);
    } catch (const std::invalid_argument& e) {
      lola::log::error("--device / --controller: ", e.what());
      return 2;
    }
    for (double f : {link.faults.drop, link.faults.corrupt, link.faults.duplicate,
                     link.faults.reorder})
      if (!(f >= 0.0 && f <= 1.0)) {
        lola::log::error("--link-*: a fraction must be in [0, 1]");
        return 2;
      }
  }
  if (config.device.watchdog.damp_after_s < config.device.watchdog.hold_after_s) {
    lola::log::error(node.options().config_file,
                     ": device.watchdog.damp_after_s is below hold_after_s");
    return 1;
  }
  // The robot files are checked before anything runs: a bad file exits 1 with its name.
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::device::load_bus_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  return node.run([&](lola::bus::NodeContext& ctx) {
    return lola::sim::run_simulator_node(ctx, *robot, config);
  });
}
