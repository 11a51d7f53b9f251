// lola_sim: the Bullet simulator of the LOLA-like biped as the device on the bus.
#include <iostream>
#include <optional>

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "node.hpp"

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_sim",
      "Simulates the robot (Bullet) and serves the device topics: device/state out,\n"
      "device/command in; sim/push, sim/control in; sim/truth out.");
  lola::sim::SimNodeConfig config;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot_file = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  bool lockstep = false;
  bool realtime = false;
  long seed = -1;
  node.cli().add("--urdf", "FILE", "robot URDF (default config/robot/lola.urdf)", &urdf);
  node.cli().add("--robot", "FILE", "robot description YAML (default config/robot/lola.yaml)",
                 &robot_file);
  node.cli().add_switch("--lockstep",
                        "advance a tick only once its command arrived (deterministic)", &lockstep);
  node.cli().add_switch("--realtime", "pace ticks at 1 kHz of wall time", &realtime);
  node.cli().add("--seed", "N", "sensor noise seed (overrides physics.seed)", &seed);
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  if (lockstep && realtime) {
    std::cerr << "lola_sim: --lockstep and --realtime exclude each other\n" << node.cli().usage();
    return 2;
  }
  if (lockstep) config.device.time_mode = "lockstep";
  if (realtime) config.device.time_mode = "realtime";
  if (seed >= 0) config.physics.seed = static_cast<uint64_t>(seed);
  if (config.device.watchdog.damp_after_s < config.device.watchdog.hold_after_s) {
    lola::log::error(node.options().config_file,
                     ": device.watchdog.damp_after_s is below hold_after_s");
    return 1;
  }
  // The robot files are checked before anything runs: a bad file exits 1 with its name.
  std::optional<lola::model::Robot> robot;
  try {
    robot.emplace(lola::model::load_robot(urdf, robot_file));
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  if (robot->model.joint_count() != 24) {
    lola::log::error(urdf, ": ", robot->model.joint_count(),
                     " actuated joints; the bus carries exactly 24");
    return 1;
  }
  return node.run([&](lola::bus::NodeContext& ctx) {
    return lola::sim::run_simulator_node(ctx, *robot, config);
  });
}
