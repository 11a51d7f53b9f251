// lola_observer: the inclination observer (EKF per direction on the prediction model) on the
// bus: sensors, plan and executed modification in, estimate out at every sensor tick.
#include <exception>

#include "lola/bus/node.hpp"
#include "lola/device/robot_loading.hpp"
#include "lola/observer/robot_parameters.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_observer",
      "Estimates the inclination state [z, phi, zdot, phidot, d] per direction with an EKF on\n"
      "the prediction model: sensors, plan and control/modification in, estimate out at every\n"
      "sensor tick (see components/observer/README.md).");
  lola::observer::NodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.add_time_mode_flags(&config.time_mode, "reliable readers (the graph runs in lockstep)",
                           "newest-sample readers (the graph runs in realtime)");
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  try {
    if (config.algorithm.mass_properties_from_robot) {
      const lola::model::Robot robot = lola::device::load_bus_robot(urdf, robot_file);
      lola::observer::apply(lola::observer::robot_mass_properties(robot), config.algorithm.model);
    }
  } catch (const std::exception& e) {  // ConfigError names the file, line and key
    lola::log::error(e.what());
    return 1;
  }
  return node.run(
      [&](lola::bus::NodeContext& ctx) { return lola::observer::run_observer_node(ctx, config); });
}
