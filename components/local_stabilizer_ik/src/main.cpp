// lola_local_stabilizer_ik: w_id + Delta w (stabilizer) -> local stabilization -> whole-body IK ->
// joint commands.
#include <optional>
#include <stdexcept>

#include "lola/bus/node.hpp"
#include "lola/device/robot_loading.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_local_stabilizer_ik",
      "Follows the walking plan, modified by the predictive stabilizer, with hybrid\n"
      "force/position control and whole-body IK: sensors, plan and (optional) stabilizer\n"
      "and estimate in, control/joint_command and control/modification out\n"
      "(see components/local_stabilizer_ik/README.md).");
  lola::local_stabilizer_ik::NodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.add_time_mode_flags(&config.time_mode, "reliable readers (the graph runs in lockstep)",
                           "newest-sample readers (the graph runs in realtime)");
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::device::load_bus_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  // The comfort posture is a name of the robot description: check it here, before any DDS
  // entity exists, with the config's file, line and key (the IK would throw it later).
  try {
    robot->description.posture(config.algorithm.ik.null_space.comfort_posture);
  } catch (const std::out_of_range& e) {
    const std::string& file = node.options().config_file;
    const char* key = "ik.null_space.comfort_posture";
    lola::log::error(
        lola::config::ConfigError(file, lola::config::line_of_key(file, key), key, e.what())
            .what());
    return 1;
  }
  try {
    return node.run([&](lola::bus::NodeContext& ctx) {
      return lola::local_stabilizer_ik::run_local_stabilizer_ik_node(ctx, *robot, config);
    });
  } catch (const std::exception& e) {  // the controller refuses its config (e.g. K tick > 1)
    // or the modification its mass ratio
    lola::log::error(node.options().config_file, ": ", e.what());
    return 1;
  }
}
