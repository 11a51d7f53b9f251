// lola_hal: the boundary between the device (simulator or hardware bridge) and the controllers.
#include <optional>

#include "lola/bus/node.hpp"
#include "lola/device/robot_loading.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_hal",
      "Checks device samples and publishes calibrated sensors; checks joint commands\n"
      "and forwards them to the device; holds then damps when the controller stops.");
  lola::hal::HalConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.add_time_mode_flags(&config.time_mode, "reliable readers (the graph runs in lockstep)",
                           "newest-sample readers (the graph runs in realtime)");
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  if (config.sensors.contact_off_force > config.sensors.contact_on_force) {
    lola::log::error(node.options().config_file,
                     ": sensors.contact_off_force is above contact_on_force");
    return 1;
  }
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::device::load_bus_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  return node.run(
      [&](lola::bus::NodeContext& ctx) { return lola::hal::run_hal_node(ctx, *robot, config); });
}
