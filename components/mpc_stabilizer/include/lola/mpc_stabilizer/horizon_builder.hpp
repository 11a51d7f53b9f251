// From the walking pattern w_id (world frame) to the prediction model's inputs (T frame, one
// direction), and the horizon of one MPC solve. Shared by the mpc_stabilizer and the
// observer, so both see the same model.
//
// T frame (DESIGN.md section 6): origin on the ground (z = 0) under the planned CoM at the
// horizon start, x along the stance foot's heading `yaw`. Direction kSagittal uses the
// frame's x axis, kLateral its y axis (to the left). A world vector v has the coordinate
// axis(d) . v in direction d.
//
// Masses: the model's body point is placed so that the three masses have the plan's CoM:
//   r_body = (M c - m_f (r_foot0 + r_foot1)) / m_b,   M = m_b + 2 m_f,
// with r_foot the sole centres (the plan's feet plus the executed offsets). Heights are the
// world z (the ground at 0).
//
// Inclination: the world inclination [about x, about y] (lola/model/inclination.hpp) leans
// the body's top towards the world direction (theta_y, -theta_x); its component along
// axis(d) is the model's phi of direction d (positive: falling towards +axis):
// model::lean_along(); model::inclination_of_lean() is the inverse.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

#include "lola/model/inclination.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/mpc_solver.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::mpc_stabilizer {

enum class Direction : int { kSagittal = 0, kLateral = 1 };
inline constexpr int direction_index(Direction d) { return static_cast<int>(d); }

struct TFrame {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // world xy [m]
  double yaw = 0.0;                                  // heading of x [rad]
  Eigen::Vector2d axis(Direction d) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return d == Direction::kSagittal ? Eigen::Vector2d(c, s) : Eigen::Vector2d(-s, c);
  }
  /// A world vector (xy) from its T-frame coordinates [sagittal, lateral].
  Eigen::Vector2d to_world(const Eigen::Vector2d& t) const {
    return t[0] * axis(Direction::kSagittal) + t[1] * axis(Direction::kLateral);
  }
  Eigen::Vector2d to_frame(const Eigen::Vector2d& world) const {
    return {axis(Direction::kSagittal).dot(world), axis(Direction::kLateral).dot(world)};
  }
};

/// phi of direction d from the world inclination [about x, about y] [rad].
inline double direction_inclination(const Eigen::Vector2d& inclination, const TFrame& frame, Direction d) {
  return model::lean_along(inclination, frame.axis(d));
}

/// The model's mass properties (from the robot model: M total, m_f one foot, Theta).
struct MassSplit {
  double total = 60.0;  // M [kg]
  double foot = 3.0;    // m_f [kg]
  // Theta of the upper body m_b about its own CoM, per Direction: [about y (sagittal),
  // about x (lateral)] [kg m^2].
  std::array<double, 2> inertia{6.0, 6.0};
  double body() const { return total - 2.0 * foot; }
};
/// M = the robot's total mass, m_f = the subtree mass of link `foot_link`, Theta =
/// upper_body_inertia(robot); throws std::invalid_argument naming an unknown link.
MassSplit mass_split(const model::Robot& robot, const std::string& foot_link);

/// Theta of the upper body, [about y, about x] [kg m^2]: every body except the two feet (the
/// subtrees of the bodies the force/torque sensor frames are on), each one's own inertia plus
/// m r^2 about their common CoM, the robot at the stance pose of its nominal posture (yaw 0).
/// The observer's model takes the same (lola/observer/robot_parameters.hpp). Throws
/// std::invalid_argument if the robot has no FTS frames.
std::array<double, 2> upper_body_inertia(const model::Robot& robot);

/// The model inputs of direction d at one instant of the plan, the feet moved by
/// `foot_offsets` (world, [left, right], constant: no velocity). Foot i of the model is
/// pattern::Foot i (0 left, 1 right).
ModelInputs model_inputs(const pattern::PatternSample& sample, const TFrame& frame, Direction d,
                         const MassSplit& masses,
                         const std::array<Eigen::Vector3d, 2>& foot_offsets);

/// Adds to each grid point's external torque the torque that holds the model upright on the
/// unmodified plan (phi = phidot = 0, dx_b = 0, u = 0, the modified foot where it is going):
/// the moment the local stabilizer's force control puts on the ground to realize the plan's
/// ZMP. Without it two grounded point contacts share the load by their compression alone, so
/// upright the model cannot follow a ZMP that moves between the feet (walking) and tips
/// under the plan. z, zdot follow the model from the horizon's initial state. phiddot is
/// affine in the torque (contacts and saturation do not depend on it at phi = phidot = 0), so
/// two evaluations per grid point solve for it exactly. No allocation.
void add_equilibrium_torque(const PredictionModel& model, Horizon& horizon);

}  // namespace lola::mpc_stabilizer
