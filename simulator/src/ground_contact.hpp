// Compliant contact of the robot with the ground: a fixed set of points per body, each a
// unilateral spring-damper along the ground normal and a tangential spring-damper ("bristle")
// with Coulomb's limit, computed here and applied to the multibody as external forces.
//
// Soles: each sole rectangle (SoleGeometry, centred on the sole frame) is split by the toe
// joint into the heel segment, on the foot body, and the toe segment, on the toe body; each
// segment has a point at each of its 4 corners. A corner carries a quarter of its segment's
// area share of the sole's stiffness and damping (SoleContact), so a flat sole has exactly
// the configured stiffness, the support polygon is the sole rectangle, and the contact
// count never changes with the pose (no jumps in stiffness, no creeping feet).
//
// Other bodies: the corners of their collision boxes, 8 points on each end circle of their
// cylinders, the 6 axis points of their spheres, each with the stiffness and damping of one
// sole corner (a quarter of the sole's). A fallen robot lies on the ground instead of passing
// through it, and any such point in the ground is a non-foot contact (TruthState). The feet's
// own collision boxes are represented by the sole points.
//
// Friction per point: when a point enters the ground, an anchor is set where it is; the
// tangential force is -k (p - anchor)_t - d v_t with the point's normal stiffness k and
// damping d (the rubber sole assumed as stiff in shear as in compression), limited to
// mu * f_n. When the limit is reached the point slides and the anchor follows, so the spring
// holds exactly the limit force. A sticking foot therefore stays put under any tangential load
// below the friction limit (no drift, unlike velocity-based friction), with a deflection of
// f_t / k (0.1 mm at 30 N on a sole).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "link_state.hpp"
#include "lola/model/robot_description.hpp"
#include "terrain.hpp"

namespace lola::sim {

inline constexpr int kNotAFoot = -1;

/// A point of the robot that can touch the ground.
struct ContactPoint {
  model::BodyIndex body = model::kBaseBody;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in the body's link frame [m]
  double stiffness = 0.0;                              // normal and tangential [N/m]
  double damping = 0.0;                                // normal and tangential [N s/m]
  int foot = kNotAFoot;                                // model::Side of the sole it belongs to
  // Friction state: where the tangential spring is attached while the point is in contact.
  bool anchored = false;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // world [m]
};

/// The ground's total force on one foot: force, and its moment about the world origin.
struct FootContactForce {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();             // world [N]
  Eigen::Vector3d moment_at_origin = Eigen::Vector3d::Zero();  // world [N m]
};

/// The contact forces at one instant.
struct ContactForces {
  std::vector<BodyWrench> body_wrenches;  // per body, to apply to the multibody
  std::array<FootContactForce, 2> feet;   // [kLeft, kRight]
  bool non_foot_contact = false;          // a point of another body is in the ground
};

class GroundContactModel {
 public:
  /// `body_to_link`: X_BL of each body (Multibody::body_to_link). Throws
  /// std::invalid_argument if a sole frame is missing or the toe joint does not split the
  /// sole where SoleGeometry says (within 5 mm).
  GroundContactModel(const model::Robot& robot, const std::vector<Eigen::Isometry3d>& body_to_link);

  /// Releases every anchor (the robot was placed anew).
  void reset();
  /// Forces of the ground on the robot at the current state; updates the friction anchors.
  void compute(const std::vector<LinkState>& links, const Terrain& terrain, ContactForces& forces);

  const std::vector<ContactPoint>& points() const { return points_; }
  /// Whether the body belongs to a foot (the sole body or what it carries), and which.
  int foot_of(model::BodyIndex body) const { return body_foot_[body]; }
  /// The first sole_point_count() points are the sole corners (both feet).
  std::size_t sole_point_count() const { return sole_point_count_; }

 private:
  /// The points of one collision shape, skipped as a whole while the shape's bounding sphere
  /// is above the highest ground.
  struct ShapeGroup {
    model::BodyIndex body = model::kBaseBody;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // link frame [m]
    double radius = 0.0;                               // [m]
    std::size_t begin = 0, end = 0;                    // range in points_
    bool touching = false;                             // a point was in the ground last time
  };

  void add_soles(const model::Robot& robot, const std::vector<Eigen::Isometry3d>& body_to_link);
  void add_shapes(const model::Robot& robot, const std::vector<Eigen::Isometry3d>& body_to_link);
  /// Force on one point (0 if not in the ground); true if it touches.
  bool point_force(ContactPoint& point, const LinkState& link, const Terrain& terrain,
                   Eigen::Vector3d& p, Eigen::Vector3d& force) const;

  std::vector<ContactPoint> points_;
  std::size_t sole_point_count_ = 0;  // points_[0, sole_point_count_) are sole corners
  std::vector<ShapeGroup> shapes_;
  std::vector<int> body_foot_;
  double friction_ = 0.0;
};

}  // namespace lola::sim
