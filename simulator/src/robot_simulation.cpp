// RobotSimulation: one tick = physics_substeps substeps of
//   drives (PD at the substep's joint state) -> ground contacts -> pushes -> Bullet step,
// with the tick's impulses and momentum changes accumulated for the sensors, then the
// readings and the truth at the end of the tick.
#include "lola/sim/robot_simulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ground_contact.hpp"
#include "joint_drives.hpp"
#include "lola/model/inclination.hpp"
#include "lola/model/kinematics.hpp"
#include "multibody.hpp"
#include "sensors.hpp"
#include "terrain.hpp"

namespace lola::sim {
namespace {

constexpr std::size_t kPushCapacity = 16;  // pushes queued at once without reallocating

Eigen::VectorXd armature_of(const model::RobotDescription& description, int joint_count) {
  Eigen::VectorXd armature(joint_count);
  for (int j = 0; j < joint_count; ++j)
    armature[j] = description.drives.at(j).parameters.armature;
  return armature;
}

const model::Robot& checked(const model::Robot& robot) {
  const model::RobotDescription& d = robot.description;
  const auto frame_ok = [&](model::FrameIndex f) {
    return f >= 0 && f < static_cast<model::FrameIndex>(robot.model.frames().size());
  };
  if (!frame_ok(d.imu_frame)) throw std::invalid_argument("robot description: no IMU frame");
  for (model::Side side : model::kSides) {
    if (!frame_ok(d.fts_frames[side]))
      throw std::invalid_argument("robot description: no force/torque sensor frame");
    if (!frame_ok(d.sole_frames[side]))
      throw std::invalid_argument("robot description: no sole frame");
  }
  if (static_cast<int>(d.drives.size()) != robot.model.joint_count())
    throw std::invalid_argument("robot description: one drive per joint expected");
  return robot;
}

const SimulationConfig& checked(const SimulationConfig& config) {
  if (!(config.tick_s > 0.0) || config.physics_substeps < 1 || !std::isfinite(config.gravity) ||
      !(config.coulomb_smoothing_velocity > 0.0))
    throw std::invalid_argument(
        "simulation config: tick_s, physics_substeps and coulomb_smoothing_velocity must be "
        "positive, gravity finite");
  return config;
}

bool finite(const Eigen::Isometry3d& pose) {
  return pose.matrix().allFinite();
}

}  // namespace

struct RobotSimulation::Impl {
  /// An external force on a body, in the body's link frame, for the ticks [start, end).
  struct ActivePush {
    model::BodyIndex body = model::kBaseBody;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  // link frame [m]
    Eigen::Vector3d force = Eigen::Vector3d::Zero();  // world [N]
    uint64_t start = 0, end = 0;
  };

  /// What the parts below one force/torque sensor go through during a tick.
  struct FootTick {
    model::BodyIndex first = 0, end = 0;  // the sensor body's subtree
    double mass = 0.0;
    Eigen::Vector3d momentum = Eigen::Vector3d::Zero();          // at the tick's start
    Eigen::Vector3d angular_momentum = Eigen::Vector3d::Zero();  // about the origin, at start
    FootContactForce contact;   // ground only: sums over the substeps, then means
    FootContactForce external;  // ground and pushes
    Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();  // sum of m c, then mean
  };

  Impl(const model::Robot& robot_in, const SimulationConfig& config_in)
      : robot(checked(robot_in)),
        config(checked(config_in)),
        gravity(0.0, 0.0, -config.gravity),
        substep(config.tick_s / config.physics_substeps),
        data(robot.model),
        terrain(config.terrain),
        multibody(robot.model, armature_of(robot.description, robot.model.joint_count()), gravity),
        drives(robot, config.coulomb_smoothing_velocity, config.tick_s),
        contacts(robot, body_to_link()),
        noise(robot.description.noise, config.seed, config.sensor_noise) {
    const int n = robot.model.joint_count();
    const std::size_t body_count = robot.model.bodies().size();
    q.setZero(n);
    qdot.setZero(n);
    motor.setZero(n);
    joint_torque.setZero(n);
    substep_at_limit.setConstant(n, false);
    motor_sum.setZero(n);
    at_limit.setConstant(n, false);
    contact_forces.body_wrenches.resize(body_count);
    push_wrenches.resize(body_count);
    pushes.reserve(kPushCapacity);
    readings.joint_position.setZero(n);
    readings.joint_velocity.setZero(n);
    readings.joint_torque.setZero(n);
    readings.joint_at_limit.setConstant(n, false);
    for (model::Side side : model::kSides) {
      const model::BodyIndex body = robot.model.frames()[robot.description.fts_frames[side]].body;
      feet[side].first = body;
      feet[side].end = robot.model.bodies()[body].subtree_end;
      feet[side].mass = robot.model.subtree_mass(body);
    }
    nominal_base_height = stance_pose(robot.description.nominal_posture()).translation().z();
  }

  std::vector<Eigen::Isometry3d> body_to_link() const {
    std::vector<Eigen::Isometry3d> x;
    for (std::size_t b = 0; b < robot.model.bodies().size(); ++b)
      x.push_back(multibody.body_to_link(static_cast<model::BodyIndex>(b)));
    return x;
  }

  Eigen::Isometry3d stance_pose(const Eigen::VectorXd& posture) {
    return model::stance_base_pose(robot.model, data, posture,
                                   robot.description.sole_frames[model::kLeft],
                                   robot.description.sole_frames[model::kRight]);
  }

  /// Lowers the stance pose by the soles' static sinkage under the weight, so that the robot
  /// starts in equilibrium instead of dropping onto its soles.
  Eigen::Isometry3d resting_pose(const Eigen::VectorXd& posture) {
    Eigen::Isometry3d pose = stance_pose(posture);
    multibody.set_state(pose, posture);
    double stiffness = 0.0;
    for (std::size_t i = 0; i < contacts.sole_point_count(); ++i) {
      const ContactPoint& point = contacts.points()[i];
      const Eigen::Vector3d p = multibody.links()[point.body].point(point.position);
      stiffness += point.stiffness * terrain.stiffness_scale(p.x(), p.y());
    }
    pose.translation().z() -= robot.model.total_mass() * config.gravity / stiffness;
    return pose;
  }

  void reset(const Eigen::Ref<const Eigen::VectorXd>& posture, const Eigen::Isometry3d& base_pose) {
    multibody.set_state(base_pose, posture);
    contacts.reset();
    pushes.clear();
    tick = 0;
    multibody.read_joints(q, qdot);
    drives.set_targets(DriveMode::kPosition, posture, Eigen::VectorXd::Zero(q.size()), q);
    since_set_point = 0.0;
    noise.reseed();
    // Tick 0's readings: the instantaneous forces of the initial state, at rest.
    begin_tick();
    compute_substep_forces();
    for (FootTick& foot : feet)
      foot_momentum(foot, foot.momentum, foot.angular_momentum);
    imu_velocity = imu_point_velocity();
    finish_tick(1);
  }

  void check_joint_vector(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what) const {
    if (v.size() != robot.model.joint_count() || !v.allFinite())
      throw std::invalid_argument(std::string(what) + ": " +
                                  std::to_string(robot.model.joint_count()) +
                                  " finite values expected");
  }

  void begin_tick() {
    motor_sum.setZero();
    at_limit.setConstant(false);
    for (FootTick& foot : feet) {
      foot.contact = FootContactForce{};
      foot.external = FootContactForce{};
      foot.first_moment.setZero();
    }
    non_foot_contact = false;
    push_force.setZero();
  }

  /// Forces of one substep at the current state (drives, ground, pushes), accumulated for the
  /// tick's readings; apply_substep_forces() hands them to Bullet.
  void compute_substep_forces() {
    multibody.read_joints(q, qdot);
    drives.compute(q, qdot, since_set_point, motor, joint_torque, substep_at_limit);
    contacts.compute(multibody.links(), terrain, contact_forces);
    motor_sum += motor;
    at_limit = at_limit || substep_at_limit;
    non_foot_contact = non_foot_contact || contact_forces.non_foot_contact;
    const std::vector<LinkState>& links = multibody.links();
    for (model::Side side : model::kSides) {
      FootTick& foot = feet[side];
      const FootContactForce& ground = contact_forces.feet[side];
      foot.contact.force += ground.force;
      foot.contact.moment_at_origin += ground.moment_at_origin;
      foot.external.force += ground.force;
      foot.external.moment_at_origin += ground.moment_at_origin;
      for (model::BodyIndex b = foot.first; b < foot.end; ++b)
        foot.first_moment += multibody.mass(b) * links[b].com;
    }
    for (BodyWrench& wrench : push_wrenches)
      wrench = BodyWrench{};
    for (const ActivePush& push : pushes) {
      if (tick < push.start || tick >= push.end) continue;
      const LinkState& link = links[push.body];
      const Eigen::Vector3d p = link.point(push.point);
      push_wrenches[push.body].add_force_at(link, push.force, p);
      const int side = contacts.foot_of(push.body);
      if (side != kNotAFoot) {
        feet[side].external.force += push.force;
        feet[side].external.moment_at_origin += p.cross(push.force);
      }
    }
  }

  void apply_substep_forces() {
    for (model::JointIndex j = 0; j < q.size(); ++j)
      multibody.add_joint_torque(j, joint_torque[j]);
    for (std::size_t b = 0; b < push_wrenches.size(); ++b) {
      BodyWrench wrench = contact_forces.body_wrenches[b];
      wrench.force += push_wrenches[b].force;
      wrench.torque += push_wrenches[b].torque;
      multibody.add_wrench(static_cast<model::BodyIndex>(b), wrench);
    }
  }

  void step() {
    pushes.erase(std::remove_if(pushes.begin(), pushes.end(),
                                [&](const ActivePush& p) { return p.end <= tick; }),
                 pushes.end());
    begin_tick();
    for (const ActivePush& push : pushes)
      if (tick >= push.start) push_force += push.force;
    for (int s = 0; s < config.physics_substeps; ++s) {
      compute_substep_forces();
      apply_substep_forces();
      multibody.step(substep);
      since_set_point += substep;
    }
    ++tick;
    finish_tick(config.physics_substeps);
  }

  /// Momentum of the parts below a force/torque sensor. The rotor of the drive above the
  /// sensor (the ankle's, folded into the foot for Bullet) turns in the leg, not in the foot:
  /// the sensor does not carry it.
  void foot_momentum(const FootTick& foot, Eigen::Vector3d& linear,
                     Eigen::Vector3d& angular) const {
    multibody.momentum(foot.first, foot.end, linear, angular);
    angular -= multibody.armature_momentum(foot.first);
  }

  Eigen::Vector3d imu_point_velocity() const {
    const model::FrameIndex imu = robot.description.imu_frame;
    const model::Frame& frame = robot.model.frames()[imu];
    const LinkState& link = multibody.links()[frame.body];
    const Eigen::Isometry3d x_wb = body_pose(frame.body);
    return link.velocity_at(x_wb * frame.placement.translation());
  }

  Eigen::Isometry3d body_pose(model::BodyIndex body) const {
    const LinkState& link = multibody.links()[body];
    Eigen::Isometry3d x_wl = Eigen::Isometry3d::Identity();
    x_wl.linear() = link.rotation;
    x_wl.translation() = link.com;
    return x_wl * multibody.body_to_link(body).inverse(Eigen::Isometry);
  }

  /// Readings and truth at the end of a tick of `samples` substeps (sums -> means).
  void finish_tick(int samples) {
    const double t = config.tick_s;
    multibody.read_joints(q, qdot);
    const Eigen::Isometry3d base_pose = multibody.base_pose();
    model::forward_kinematics(robot.model, data, base_pose, q);
    const std::vector<LinkState>& links = multibody.links();
    const model::RobotDescription& description = robot.description;

    readings.tick = tick;
    readings.joint_position = q;
    readings.joint_velocity = qdot;
    readings.joint_torque = motor_sum / samples;
    readings.joint_at_limit = at_limit;

    const Eigen::Isometry3d& x_wi = data.frame_poses[description.imu_frame];
    const LinkState& imu_link = links[robot.model.frames()[description.imu_frame].body];
    const Eigen::Vector3d imu_velocity_end = imu_point_velocity();
    readings.imu_orientation = Eigen::Quaterniond(x_wi.linear());
    readings.imu_angular_velocity = x_wi.linear().transpose() * imu_link.angular_velocity;
    readings.imu_linear_acceleration =
        specific_force(x_wi.linear(), (imu_velocity_end - imu_velocity) / t, gravity);
    imu_velocity = imu_velocity_end;

    for (model::Side side : model::kSides) {
      FootTick& foot = feet[side];
      foot.contact.force /= samples;
      foot.contact.moment_at_origin /= samples;
      BelowSensorBalance below;
      Eigen::Vector3d momentum, angular_momentum;
      foot_momentum(foot, momentum, angular_momentum);
      below.momentum_rate = (momentum - foot.momentum) / t;
      below.angular_momentum_rate = (angular_momentum - foot.angular_momentum) / t;
      below.external_force = foot.external.force / samples;
      below.external_moment = foot.external.moment_at_origin / samples;
      below.mass = foot.mass;
      below.com = foot.first_moment / (samples * foot.mass);
      readings.foot_wrench[side] =
          force_torque_reading(below, gravity, data.frame_poses[description.fts_frames[side]]);
      foot.momentum = momentum;
      foot.angular_momentum = angular_momentum;
    }
    noise.apply(readings);

    truth.tick = tick;
    truth.base_pose = base_pose;
    truth.base_linear_velocity = links[model::kBaseBody].velocity_at(base_pose.translation());
    truth.base_angular_velocity = links[model::kBaseBody].angular_velocity;
    multibody.momentum(0, static_cast<model::BodyIndex>(links.size()), truth.linear_momentum,
                       angular_momentum_scratch);
    truth.com = data.com;
    truth.com_velocity = truth.linear_momentum / robot.model.total_mass();
    const Eigen::Vector3d z_base = base_pose.linear().col(2);
    truth.inclination = model::inclination(z_base);
    truth.inclination_rate = model::inclination_rate(z_base, truth.base_angular_velocity);
    for (model::Side side : model::kSides) {
      const Eigen::Vector3d sole = data.frame_poses[description.sole_frames[side]].translation();
      truth.sole_position[side] = sole;
      truth.contact_force[side] = feet[side].contact.force;
      truth.contact_torque[side] =
          feet[side].contact.moment_at_origin - sole.cross(feet[side].contact.force);
    }
    truth.push_force = push_force;
    truth.kinetic_energy = multibody.kinetic_energy();
    truth.non_foot_contact = non_foot_contact;
    const Eigen::Vector3d& base = base_pose.translation();
    const bool too_low = base.z() - terrain.height(base.x(), base.y()) <
                         config.fall.height_ratio * nominal_base_height;
    const bool tilted = truth.inclination.cwiseAbs().maxCoeff() > config.fall.inclination_limit;
    truth.fallen = too_low || tilted || non_foot_contact;
  }

  model::Robot robot;
  SimulationConfig config;
  Eigen::Vector3d gravity;  // world [m/s^2]
  double substep;           // [s]
  model::Data data;
  Terrain terrain;
  Multibody multibody;
  JointDrives drives;
  GroundContactModel contacts;
  SensorNoiseModel noise;
  double nominal_base_height = 0.0;  // base above the soles in the nominal stance [m]

  uint64_t tick = 0;
  double since_set_point = 0.0;  // time since the last set_targets() [s]
  std::vector<ActivePush> pushes;
  // Per substep (preallocated).
  Eigen::VectorXd q, qdot, motor, joint_torque;
  Eigen::Array<bool, Eigen::Dynamic, 1> substep_at_limit;
  ContactForces contact_forces;
  std::vector<BodyWrench> push_wrenches;  // per body
  // Per tick.
  Eigen::VectorXd motor_sum;
  Eigen::Array<bool, Eigen::Dynamic, 1> at_limit;
  std::array<FootTick, 2> feet;
  Eigen::Vector3d imu_velocity = Eigen::Vector3d::Zero();  // IMU point, end of the last tick
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_momentum_scratch = Eigen::Vector3d::Zero();
  bool non_foot_contact = false;

  SensorReadings readings;
  TruthState truth;
};

RobotSimulation::RobotSimulation(const model::Robot& robot, const SimulationConfig& config)
    : impl_(std::make_unique<Impl>(robot, config)) {
  reset(impl_->robot.description.nominal_posture());
}

RobotSimulation::~RobotSimulation() = default;

void RobotSimulation::reset(const Eigen::Ref<const Eigen::VectorXd>& q) {
  impl_->check_joint_vector(q, "reset posture");
  const Eigen::VectorXd posture = q;
  impl_->reset(posture, impl_->resting_pose(posture));
}

void RobotSimulation::reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Isometry3d& base_pose) {
  impl_->check_joint_vector(q, "reset posture");
  if (!finite(base_pose)) throw std::invalid_argument("reset base pose: not finite");
  impl_->reset(q, base_pose);
}

void RobotSimulation::set_targets(DriveMode mode, const Eigen::Ref<const Eigen::VectorXd>& position,
                                  const Eigen::Ref<const Eigen::VectorXd>& velocity) {
  impl_->check_joint_vector(position, "set_targets position");
  impl_->check_joint_vector(velocity, "set_targets velocity");
  impl_->multibody.read_joints(impl_->q, impl_->qdot);
  impl_->drives.set_targets(mode, position, velocity, impl_->q);
  impl_->since_set_point = 0.0;
}

void RobotSimulation::add_push(const Push& push) {
  const model::Model& model = impl_->robot.model;
  const std::optional<model::FrameIndex> frame = model.find_frame(push.link);
  if (!frame) throw std::invalid_argument("push: unknown link '" + push.link + "'");
  if (!push.point.allFinite() || !push.force.allFinite())
    throw std::invalid_argument("push on '" + push.link + "': point and force must be finite");
  const model::Frame& f = model.frames()[*frame];
  Impl::ActivePush active;
  active.body = f.body;
  active.point =
      impl_->multibody.body_to_link(f.body).inverse(Eigen::Isometry) * (f.placement * push.point);
  active.force = push.force;
  active.start = push.start_tick;
  active.end = push.duration_ticks > std::numeric_limits<uint64_t>::max() - push.start_tick
                   ? std::numeric_limits<uint64_t>::max()
                   : push.start_tick + push.duration_ticks;
  impl_->pushes.push_back(active);
}

void RobotSimulation::step() {
  impl_->step();
}

uint64_t RobotSimulation::tick() const {
  return impl_->tick;
}
const SensorReadings& RobotSimulation::readings() const {
  return impl_->readings;
}
const TruthState& RobotSimulation::truth() const {
  return impl_->truth;
}
const model::Robot& RobotSimulation::robot() const {
  return impl_->robot;
}
const SimulationConfig& RobotSimulation::config() const {
  return impl_->config;
}

}  // namespace lola::sim
