#include "lola/planner/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace lola::planner {

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.yaw + b.yaw};
}

Pose2 relative(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, b.yaw - a.yaw};
}

double wrap_angle(double angle) {
  const double wrapped = std::remainder(angle, 2.0 * M_PI);
  return wrapped <= -M_PI ? wrapped + 2.0 * M_PI : wrapped;
}

namespace {

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

double support_margin(const Eigen::Vector2d& point, const std::array<Pose2, 2>& feet, int count,
                      const SoleSize& sole) {
  std::array<Eigen::Vector2d, 8> corners;
  int n = 0;
  for (int f = 0; f < std::min(count, 2); ++f) {
    for (const double cx : {-0.5, 0.5}) {
      for (const double cy : {-0.5, 0.5}) {
        const Pose2 corner = compose(feet[f], {cx * sole.length, cy * sole.width, 0.0});
        corners[n++] = corner.position();
      }
    }
  }
  // Convex hull, counter-clockwise (Andrew's monotone chain).
  // Insertion sort by (x, y): at most 8 points.
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0; --j) {
      const Eigen::Vector2d& a = corners[j - 1];
      const Eigen::Vector2d& b = corners[j];
      if (a.x() < b.x() || (a.x() == b.x() && a.y() <= b.y())) break;
      std::swap(corners[j - 1], corners[j]);
    }
  }
  std::array<Eigen::Vector2d, 2 * 8 + 1> hull;  // the chain holds at most 2n points
  int h = 0;
  for (int i = 0; i < n; ++i) {
    while (h >= 2 && cross(hull[h - 2], hull[h - 1], corners[i]) <= 0.0)
      --h;
    hull[h++] = corners[i];
  }
  for (int i = n - 2, lower = h + 1; i >= 0; --i) {
    while (h >= lower && cross(hull[h - 2], hull[h - 1], corners[i]) <= 0.0)
      --h;
    hull[h++] = corners[i];
  }
  --h;  // the last point repeats the first
  // For a convex polygon, the distance to the boundary from inside is the smallest distance to
  // an edge's line.
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < h; ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % h];
    const double length = (b - a).norm();
    margin = std::min(margin, cross(a, b, point) / length);
  }
  return margin;
}

}  // namespace lola::planner
