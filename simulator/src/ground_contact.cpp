#include "ground_contact.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "lola/model/kinematics.hpp"

namespace lola::sim {
namespace {

constexpr double kToeSplitTolerance = 0.005;  // [m]
constexpr int kCylinderRimPoints = 8;

/// The 4 corners of the sole-frame rectangle x in [x0, x1], |y| <= half_width, z = 0.
std::array<Eigen::Vector3d, 4> corners(double x0, double x1, double half_width) {
  return {Eigen::Vector3d(x0, -half_width, 0.0), Eigen::Vector3d(x0, half_width, 0.0),
          Eigen::Vector3d(x1, -half_width, 0.0), Eigen::Vector3d(x1, half_width, 0.0)};
}

/// Points of a collision shape in its own frame.
std::vector<Eigen::Vector3d> shape_points(const model::CollisionShape& shape) {
  std::vector<Eigen::Vector3d> points;
  switch (shape.type) {
    case model::CollisionShape::Type::kBox: {
      const Eigen::Vector3d h = 0.5 * shape.box_size;
      for (double sx : {-1.0, 1.0})
        for (double sy : {-1.0, 1.0})
          for (double sz : {-1.0, 1.0})
            points.emplace_back(sx * h.x(), sy * h.y(), sz * h.z());
      break;
    }
    case model::CollisionShape::Type::kCylinder:
      for (double sz : {-0.5, 0.5})
        for (int i = 0; i < kCylinderRimPoints; ++i) {
          const double angle = 2.0 * M_PI * i / kCylinderRimPoints;
          points.emplace_back(shape.radius * std::cos(angle), shape.radius * std::sin(angle),
                              sz * shape.length);
        }
      break;
    case model::CollisionShape::Type::kSphere:
      for (int axis = 0; axis < 3; ++axis)
        for (double s : {-1.0, 1.0}) {
          Eigen::Vector3d p = Eigen::Vector3d::Zero();
          p[axis] = s * shape.radius;
          points.push_back(p);
        }
      break;
  }
  return points;
}

}  // namespace

GroundContactModel::GroundContactModel(const model::Robot& robot,
                                       const std::vector<Eigen::Isometry3d>& body_to_link)
    : body_foot_(robot.model.bodies().size(), kNotAFoot),
      friction_(robot.description.contact.friction) {
  add_soles(robot, body_to_link);
  add_shapes(robot, body_to_link);
}

void GroundContactModel::add_soles(const model::Robot& robot,
                                   const std::vector<Eigen::Isometry3d>& body_to_link) {
  const model::Model& model = robot.model;
  const model::RobotDescription& description = robot.description;
  const model::SoleGeometry& sole = description.sole;
  // Sole points are placed with the toes straight (q = 0), where the two segments are flat.
  model::Data data(model);
  model::forward_kinematics(model, data, Eigen::Isometry3d::Identity(),
                            Eigen::VectorXd::Zero(model.joint_count()));

  const double heel_share = sole.heel_length() / sole.length;
  const double x_heel = -0.5 * sole.length;
  const double x_split = x_heel + sole.heel_length();
  for (model::Side side : model::kSides) {
    const model::FrameIndex sole_frame = description.sole_frames[side];
    if (sole_frame == model::kNoIndex)
      throw std::invalid_argument("robot description: no sole frame for the " +
                                  std::string(side == model::kLeft ? "left" : "right") + " foot");
    const model::BodyIndex foot = model.frames()[sole_frame].body;
    const model::Body& foot_body = model.bodies()[foot];
    for (model::BodyIndex b = foot; b < foot_body.subtree_end; ++b)
      body_foot_[b] = side;
    const Eigen::Isometry3d& world_sole = data.frame_poses[sole_frame];

    model::BodyIndex toe = model::kNoIndex;
    if (sole.toe_length > 0.0) {
      if (foot_body.subtree_end != foot + 2)
        throw std::invalid_argument("sole '" + model.frames()[sole_frame].name +
                                    "': expected exactly one toe body on '" + foot_body.name + "'");
      toe = foot + 1;
      const double joint_x =
          (world_sole.inverse(Eigen::Isometry) * data.body_poses[toe]).translation().x();
      if (std::abs(joint_x - x_split) > kToeSplitTolerance)
        throw std::invalid_argument("sole '" + model.frames()[sole_frame].name +
                                    "': the toe joint is at x = " + std::to_string(joint_x) +
                                    " m of the sole frame, the toe segment begins at " +
                                    std::to_string(x_split) + " m");
    }

    const auto add_segment = [&](model::BodyIndex body, double x0, double x1, double share) {
      const Eigen::Isometry3d link_from_sole = body_to_link[body].inverse(Eigen::Isometry) *
                                               data.body_poses[body].inverse(Eigen::Isometry) *
                                               world_sole;
      for (const Eigen::Vector3d& corner : corners(x0, x1, 0.5 * sole.width)) {
        ContactPoint point;
        point.body = body;
        point.position = link_from_sole * corner;
        point.stiffness = 0.25 * share * description.contact.stiffness;
        point.damping = 0.25 * share * description.contact.damping;
        point.foot = side;
        points_.push_back(point);
      }
    };
    if (toe == model::kNoIndex) {
      add_segment(foot, x_heel, -x_heel, 1.0);
    } else {
      add_segment(foot, x_heel, x_split, heel_share);
      add_segment(toe, x_split, -x_heel, 1.0 - heel_share);
    }
  }
  sole_point_count_ = points_.size();
}

void GroundContactModel::add_shapes(const model::Robot& robot,
                                    const std::vector<Eigen::Isometry3d>& body_to_link) {
  const model::SoleContact& contact = robot.description.contact;
  const std::vector<model::Body>& bodies = robot.model.bodies();
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    if (body_foot_[b] != kNotAFoot) continue;
    const Eigen::Isometry3d link_from_body = body_to_link[b].inverse(Eigen::Isometry);
    for (const model::CollisionShape& shape : bodies[b].collisions) {
      ShapeGroup group;
      group.body = static_cast<model::BodyIndex>(b);
      group.centre = link_from_body * shape.placement.translation();
      group.begin = points_.size();
      for (const Eigen::Vector3d& local : shape_points(shape)) {
        ContactPoint point;
        point.body = group.body;
        point.position = link_from_body * (shape.placement * local);
        point.stiffness = 0.25 * contact.stiffness;
        point.damping = 0.25 * contact.damping;
        group.radius = std::max(group.radius, (point.position - group.centre).norm());
        points_.push_back(point);
      }
      group.end = points_.size();
      shapes_.push_back(group);
    }
  }
}

void GroundContactModel::reset() {
  for (ContactPoint& point : points_)
    point.anchored = false;
  for (ShapeGroup& shape : shapes_)
    shape.touching = false;
}

bool GroundContactModel::point_force(ContactPoint& point, const LinkState& link,
                                     const Terrain& terrain, Eigen::Vector3d& p,
                                     Eigen::Vector3d& force) const {
  p = link.point(point.position);
  GroundContact ground;
  if (!terrain.contact(p, ground)) {
    point.anchored = false;
    return false;
  }
  const Eigen::Vector3d& n = ground.normal;
  const Eigen::Vector3d v = link.velocity_at(p);
  const double k = ground.stiffness_scale * point.stiffness;
  const double d = ground.stiffness_scale * point.damping;
  const double v_normal = v.dot(n);
  const double f_normal = std::max(0.0, k * ground.depth - d * v_normal);  // pushes, never pulls

  if (!point.anchored) {
    point.anchor = p;
    point.anchored = true;
  }
  const Eigen::Vector3d stretch = p - point.anchor;
  const Eigen::Vector3d stretch_t = stretch - stretch.dot(n) * n;
  Eigen::Vector3d f_t = -k * stretch_t - d * (v - v_normal * n);
  const double limit = friction_ * f_normal;
  const double f_t_norm = f_t.norm();
  if (f_t_norm > limit) {  // sliding: the anchor follows, the spring holds the limit force
    f_t *= limit / f_t_norm;
    point.anchor = p + f_t / k;
  }
  force = f_normal * n + f_t;
  return true;
}

void GroundContactModel::compute(const std::vector<LinkState>& links, const Terrain& terrain,
                                 ContactForces& forces) {
  for (BodyWrench& wrench : forces.body_wrenches)
    wrench = BodyWrench{};
  for (FootContactForce& foot : forces.feet)
    foot = FootContactForce{};
  forces.non_foot_contact = false;

  Eigen::Vector3d p, f;
  for (std::size_t i = 0; i < sole_point_count_; ++i) {
    ContactPoint& point = points_[i];
    const LinkState& link = links[point.body];
    if (!point_force(point, link, terrain, p, f)) continue;
    forces.body_wrenches[point.body].add_force_at(link, f, p);
    forces.feet[point.foot].force += f;
    forces.feet[point.foot].moment_at_origin += p.cross(f);
  }
  const double highest_ground = terrain.max_height();
  for (ShapeGroup& shape : shapes_) {
    const LinkState& link = links[shape.body];
    if (link.point(shape.centre).z() - shape.radius > highest_ground) {
      if (shape.touching) {
        for (std::size_t i = shape.begin; i < shape.end; ++i)
          points_[i].anchored = false;
        shape.touching = false;
      }
      continue;
    }
    shape.touching = false;
    for (std::size_t i = shape.begin; i < shape.end; ++i) {
      if (!point_force(points_[i], link, terrain, p, f)) continue;
      forces.body_wrenches[shape.body].add_force_at(link, f, p);
      shape.touching = true;
      forces.non_foot_contact = true;
    }
  }
}

}  // namespace lola::sim
