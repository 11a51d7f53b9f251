// Shared by the lola_sim_physics tests: the LOLA robot, configurations, and short ways to run
// the simulation.
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <string>

#include "lola/model/kinematics.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::sim::test {

inline const model::Robot& lola_robot() {
  static const model::Robot robot = model::load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                                                      std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  return robot;
}

/// Ideal sensors (physics only), everything else as configured.
inline SimulationConfig ideal_sensors() {
  SimulationConfig config;
  config.sensor_noise = false;
  return config;
}

inline int ticks(const RobotSimulation& sim, double seconds) {
  return static_cast<int>(seconds / sim.config().tick_s + 0.5);
}

inline void run_for(RobotSimulation& sim, double seconds) {
  for (int k = ticks(sim, seconds); k > 0; --k)
    sim.step();
}

/// The nominal stance pose lifted by `height` [m] (e.g. into the air, far from the ground).
inline Eigen::Isometry3d lifted_stance(const RobotSimulation& sim, double height) {
  const model::Model& model = sim.robot().model;
  model::Data data(model);
  Eigen::Isometry3d pose =
      model::stance_base_pose(model, data, sim.robot().description.nominal_posture(),
                              sim.robot().description.sole_frames[model::kLeft],
                              sim.robot().description.sole_frames[model::kRight]);
  pose.translation().z() += height;
  return pose;
}

/// Ideal sensors and no gravity (with the robot in the air: no contact, nothing but the
/// drives and what the test applies).
inline SimulationConfig weightless() {
  SimulationConfig config = ideal_sensors();
  config.gravity = 0.0;
  return config;
}

/// Back to the nominal posture, `height` above its stance [m].
inline void put_in_air(RobotSimulation& sim, double height = 1.0) {
  sim.reset(sim.robot().description.nominal_posture(), lifted_stance(sim, height));
}

/// Position control on `q`, zero velocity.
inline void command_posture(RobotSimulation& sim, const Eigen::VectorXd& q) {
  sim.set_targets(DriveMode::kPosition, q, Eigen::VectorXd::Zero(q.size()));
}

/// A measured figure for RecordProperty (the README's numbers come from these).
inline std::string figure(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

inline double weight(const RobotSimulation& sim) {
  return sim.robot().model.total_mass() * sim.config().gravity;
}

}  // namespace lola::sim::test
