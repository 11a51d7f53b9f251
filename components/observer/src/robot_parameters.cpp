#include "lola/observer/robot_parameters.hpp"

#include <stdexcept>

#include "lola/model/kinematics.hpp"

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

  model::Data data(m);
  const Eigen::Isometry3d base =
      model::stance_base_pose(m, data, d.nominal_posture(), d.sole_frames[0], d.sole_frames[1]);
  model::forward_kinematics(m, data, base, d.nominal_posture());
  const auto in_foot = [&](int b) {
    for (model::BodyIndex f : foot)
      if (b >= f && b < m.bodies()[static_cast<std::size_t>(f)].subtree_end) return true;
    return false;
  };
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (int b = 0; b < static_cast<int>(m.bodies().size()); ++b) {
    if (in_foot(b)) continue;
    const double mb = m.bodies()[static_cast<std::size_t>(b)].inertia.mass;
    mass += mb;
    com += mb * data.body_coms[static_cast<std::size_t>(b)];
  }
  com /= mass;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int b = 0; b < static_cast<int>(m.bodies().size()); ++b) {
    if (in_foot(b)) continue;
    const model::BodyInertia& bi = m.bodies()[static_cast<std::size_t>(b)].inertia;
    const Eigen::Matrix3d R = data.body_poses[static_cast<std::size_t>(b)].rotation();
    const Eigen::Vector3d r = data.body_coms[static_cast<std::size_t>(b)] - com;
    inertia += R * bi.rotational * R.transpose() +
               bi.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  out.inertia_sagittal = inertia(1, 1);
  out.inertia_lateral = inertia(0, 0);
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
