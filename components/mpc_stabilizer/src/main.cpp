// lola_mpc_stabilizer: the predictive stabilizer (paper section IV) as a process.
#include <optional>

#include "lola/bus/node.hpp"
#include "lola/device/robot_loading.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_mpc_stabilizer",
      "Predictive stabilization every 20 ms: sensors, plan and control/modification in,\n"
      "stabilizer (Gamma, u_x, u_y) out (see components/mpc_stabilizer/README.md).");
  lola::mpc_stabilizer::NodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)", &robot_file);
  node.cli().add("--mode", "MODE", "off | heuristic | mpc (overrides the file's mode)", &config.algorithm.mode);
  node.cli().add("--horizon-s", "S", "prediction horizon [s] (overrides the file's horizon_s)", &config.algorithm.horizon_s);
  node.add_time_mode_flags(&config.time_mode, "reliable readers (the graph runs in lockstep)",
                           "newest-sample readers (the graph runs in realtime)");
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  // The flags override the file after its checks: check them the same way.
  lola::mpc_stabilizer::StabilizerMode parsed;
  if (!lola::mpc_stabilizer::parse_mode(config.algorithm.mode, parsed)) {
    lola::log::error("--mode: '", config.algorithm.mode, "' is not one of off, heuristic, mpc");
    return 2;
  }
  if (!(config.algorithm.horizon_s >= 0.05 && config.algorithm.horizon_s <= 2.0)) {
    lola::log::error("--horizon-s: ", config.algorithm.horizon_s, " is outside [0.05, 2] s");
    return 2;
  }
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::device::load_bus_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  try {
    return node.run([&](lola::bus::NodeContext& ctx) {
      return lola::mpc_stabilizer::run_mpc_stabilizer_node(ctx, *robot, config);
    });
  } catch (const std::exception& e) {
    lola::log::error(node.options().config_file, ": ", e.what());
    return 1;
  }
}
