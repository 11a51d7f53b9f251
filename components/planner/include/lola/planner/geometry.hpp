// Planar geometry of footsteps and support polygons. World frame: x forward, y left, yaw about
// z (unwrapped); a foot's frame: origin at the sole centre, x along its heading.
#pragma once

#include <Eigen/Core>
#include <array>

namespace lola::planner {

/// A pose in the ground plane: position [m] and heading [rad].
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  Eigen::Vector2d position() const { return {x, y}; }
};

/// `b`, given in the frame of `a`, expressed in the frame `a` is given in (a (+) b).
Pose2 compose(const Pose2& a, const Pose2& b);
/// `b` in the frame of `a` (a^-1 (+) b); the yaw difference is not wrapped.
Pose2 relative(const Pose2& a, const Pose2& b);
/// The angle wrapped to (-pi, pi].
double wrap_angle(double angle);

/// Where a foot is: its sole centre pose on the ground and the sole's height [m].
struct FootPose {
  Pose2 pose;
  double z = 0.0;
};

/// The sole rectangle, centred on the sole frame (lola_model SoleGeometry).
struct SoleSize {
  double length = 0.22;  // along the foot's x [m]
  double width = 0.10;   // along its y [m]
};

/// Signed distance [m] of `point` to the boundary of the support polygon, the convex hull of
/// the soles of the `count` (1 or 2) feet: positive inside, negative outside (outside, a lower
/// bound of the distance). No allocation.
double support_margin(const Eigen::Vector2d& point, const std::array<Pose2, 2>& feet, int count,
                      const SoleSize& sole);

}  // namespace lola::planner
