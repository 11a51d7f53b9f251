#include "lola/mpc_stabilizer/horizon_builder.hpp"

#include <stdexcept>

#include "lola/model/kinematics.hpp"

namespace lola::mpc_stabilizer {

MassSplit mass_split(const model::Robot& robot, const std::string& foot_link) {
  const auto& bodies = robot.model.bodies();
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (bodies[b].name == foot_link) {
      MassSplit m;
      m.total = robot.model.total_mass();
      m.foot = robot.model.subtree_mass(static_cast<model::BodyIndex>(b));
      m.inertia = upper_body_inertia(robot);
      return m;
    }
  }
  throw std::invalid_argument("foot_mass_link: no link '" + foot_link + "' in " + robot.model.source());
}

std::array<double, 2> upper_body_inertia(const model::Robot& robot) {
  const model::Model& m = robot.model;
  const model::RobotDescription& d = robot.description;
  std::array<model::BodyIndex, 2> foot{};
  for (model::Side side : model::kSides) {
    const model::FrameIndex fts = d.fts_frames[side];
    if (fts == model::kNoIndex)
      throw std::invalid_argument("upper_body_inertia: no FTS frame in " + m.source());
    foot[side] = m.frames()[static_cast<std::size_t>(fts)].body;
  }
  model::Data data(m);
  const Eigen::Isometry3d base =
      model::stance_base_pose(m, data, d.nominal_posture(), d.sole_frames[0], d.sole_frames[1]);
  model::forward_kinematics(m, data, base, d.nominal_posture());
  const auto in_foot = [&](int b) {
    for (model::BodyIndex f : foot)
      if (b >= f && b < m.bodies()[static_cast<std::size_t>(f)].subtree_end) return true;
    return false;
  };
  const int n = static_cast<int>(m.bodies().size());
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  for (int b = 0; b < n; ++b) {
    if (in_foot(b)) continue;
    const double mb = m.bodies()[static_cast<std::size_t>(b)].inertia.mass;
    mass += mb;
    com += mb * data.body_coms[static_cast<std::size_t>(b)];
  }
  com /= mass;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (int b = 0; b < n; ++b) {
    if (in_foot(b)) continue;
    const model::BodyInertia& bi = m.bodies()[static_cast<std::size_t>(b)].inertia;
    const Eigen::Matrix3d R = data.body_poses[static_cast<std::size_t>(b)].rotation();
    const Eigen::Vector3d r = data.body_coms[static_cast<std::size_t>(b)] - com;
    inertia += R * bi.rotational * R.transpose() +
               bi.mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  return {inertia(1, 1), inertia(0, 0)};
}

ModelInputs model_inputs(const pattern::PatternSample& sample, const TFrame& frame, Direction d,
                         const MassSplit& masses,
                         const std::array<Eigen::Vector3d, 2>& foot_offsets) {
  const Eigen::Vector2d axis = frame.axis(d);
  const auto horizontal = [&](const Eigen::Vector3d& v) { return axis.dot(v.head<2>()); };
  ModelInputs in;
  Eigen::Vector3d foot_sum_p = Eigen::Vector3d::Zero(), foot_sum_v = Eigen::Vector3d::Zero(),
                  foot_sum_a = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2; ++i) {
    const pattern::FootSample& f = sample.feet[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p = f.position + foot_offsets[static_cast<std::size_t>(i)];
    MassMotion& m = in.feet[static_cast<std::size_t>(i)];
    m.x = horizontal(p) - axis.dot(frame.origin);
    m.xd = horizontal(f.velocity);
    m.xdd = horizontal(f.acceleration);
    m.zeta = p.z();
    m.zetad = f.velocity.z();
    m.zetadd = f.acceleration.z();
    foot_sum_p += p;
    foot_sum_v += f.velocity;
    foot_sum_a += f.acceleration;
  }
  const double mb = masses.body(), mf = masses.foot, mt = masses.total;
  const Eigen::Vector3d bp = (mt * sample.com_position - mf * foot_sum_p) / mb;
  const Eigen::Vector3d bv = (mt * sample.com_velocity - mf * foot_sum_v) / mb;
  const Eigen::Vector3d ba = (mt * sample.com_acceleration - mf * foot_sum_a) / mb;
  in.body.x = horizontal(bp) - axis.dot(frame.origin);
  in.body.xd = horizontal(bv);
  in.body.xdd = horizontal(ba);
  in.body.zeta = bp.z();
  in.body.zetad = bv.z();
  in.body.zetadd = ba.z();
  return in;
}

void add_equilibrium_torque(const PredictionModel& model, Horizon& horizon) {
  const double h = horizon.step_s;
  double z = horizon.initial[0], zd = horizon.initial[2];
  for (int k = 0; k <= horizon.steps; ++k) {
    ModelInputs& in = horizon.motion[static_cast<std::size_t>(k)];
    const Eigen::Vector4d s(z, 0.0, zd, 0.0);
    const Eigen::Vector2d q0 = model.acceleration(s, in);
    in.external_torque += 1.0;
    const Eigen::Vector2d q1 = model.acceleration(s, in);
    in.external_torque -= 1.0;
    const Eigen::Vector2d slope = q1 - q0;  // d qddot / d tau: M^-1 e_2, phiddot's > 0
    const double tau = -q0[1] / slope[1];
    in.external_torque += tau;
    const double zdd = q0[0] + slope[0] * tau;
    z += h * zd;
    zd += h * zdd;
  }
}

}  // namespace lola::mpc_stabilizer
