// The ground: flat, a step up or down, or flat with a soft patch (TerrainConfig). Answers the
// one question the contact model asks: how deep is a point inside the ground, along which
// surface normal, and how soft is the ground there.
#pragma once

#include <Eigen/Core>

#include "lola/sim/robot_simulation.hpp"

namespace lola::sim {

/// Where a point is inside the ground.
struct GroundContact {
  double depth = 0.0;                                 // penetration, > 0 inside [m]
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // outward surface normal, world
  double stiffness_scale = 1.0;                       // contact stiffness and damping factor [-]
};

/// The step is a vertical edge at x = step_distance across the whole y range; the floor is
/// at z = 0 before it and at z = step_height beyond it. A point inside the raised block is
/// pushed out through the nearer face (top or riser), so a toe that runs into the riser is
/// stopped by it instead of being lifted onto the step.
class Terrain {
 public:
  /// Throws std::invalid_argument if the soft patch is empty (soft_end <= soft_begin).
  explicit Terrain(const TerrainConfig& config);

  /// Ground height under (x, y) [m].
  double height(double x, double y) const;
  /// The highest ground anywhere [m] (bounds the contact search).
  double max_height() const;
  /// Factor on the contact stiffness and damping at (x, y) [-] (soft patch).
  double stiffness_scale(double x, double y) const;
  /// True and the contact if p (world) is inside the ground.
  bool contact(const Eigen::Vector3d& p, GroundContact& contact) const;

 private:
  enum class Type { kFlat, kStep, kSoft };
  Type type_ = Type::kFlat;
  TerrainConfig config_;
};

}  // namespace lola::sim
