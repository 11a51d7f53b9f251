#include "lola/observer/robot_parameters.hpp"

#include <stdexcept>

#include "lola/mpc_stabilizer/horizon_builder.hpp"

namespace lola::observer {

RobotMassProperties robot_mass_properties(const model::Robot& robot) {
  const model::Model& m = robot.model;
  const model::RobotDescription& d = robot.description;
  RobotMassProperties out;
  out.total_mass = m.total_mass();
  std::array<model::BodyIndex, 2> foot{};
  for (model::Side side : model::kSides) {
    const model::FrameIndex fts = d.fts_frames[side];
    if (fts == model::kNoIndex) throw std::invalid_argument("robot_mass_properties: no FTS frame");
    foot[side] = m.frames()[static_cast<std::size_t>(fts)].body;
  }
  out.foot_mass = 0.5 * (m.subtree_mass(foot[0]) + m.subtree_mass(foot[1]));

  const std::array<double, 2> inertia = mpc_stabilizer::upper_body_inertia(robot);
  out.inertia_sagittal = inertia[0];
  out.inertia_lateral = inertia[1];
  return out;
}

void apply(const RobotMassProperties& p, DirectionModels& models) {
  for (mpc_stabilizer::ModelParameters* d : {&models.sagittal, &models.lateral}) {
    d->foot_mass = p.foot_mass;
    d->body_mass = p.total_mass - 2.0 * p.foot_mass;
  }
  models.sagittal.body_inertia = p.inertia_sagittal;
  models.lateral.body_inertia = p.inertia_lateral;
}

}  // namespace lola::observer
