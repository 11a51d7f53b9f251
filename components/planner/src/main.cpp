// lola_planner: the walking pattern planner on the bus: user/command in, plan out.
#include <optional>

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_planner",
      "Plans the ideal walking pattern w_id from the user's commands: user/command and\n"
      "control/modification in, plan out (see components/planner/README.md).");
  lola::planner::PlannerNodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.cli().add("--tick-topic", "TOPIC", "rt/lola/sensors or rt/lola/device/state",
                 &config.tick_topic);
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  // Flags bypass the file's checks: validate the merged result the same way.
  try {
    lola::config::load_node(lola::config::parse_yaml(lola::config::to_yaml(config), "command line"),
                            "command line", config);
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 2;
  }
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::model::load_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  return node.run([&](lola::bus::NodeContext& ctx) {
    return lola::planner::run_planner_node(ctx, *robot, config);
  });
}
