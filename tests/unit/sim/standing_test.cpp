// The robot standing on its drives: contact forces carry its weight, the force/torque sensors
// read that minus the feet, the CoM stays over the soles, nothing drifts; the soles have the
// configured stiffness on every terrain.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "sim_test_util.hpp"

namespace lola::sim::test {
namespace {

using Point2 = Eigen::Vector2d;

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

/// Convex hull, counter-clockwise (Andrew's monotone chain).
std::vector<Point2> convex_hull(std::vector<Point2> points) {
  std::sort(points.begin(), points.end(), [](const Point2& a, const Point2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Point2> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0)
      --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i > 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0)
      --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

/// Distance from p to the hull's boundary, > 0 inside.
double inside_margin(const std::vector<Point2>& hull, const Point2& p) {
  double margin = 1e9;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2& a = hull[i];
    const Point2& b = hull[(i + 1) % hull.size()];
    margin = std::min(margin, cross(a, b, p) / (b - a).norm());
  }
  return margin;
}

/// The sole rectangles' corners in the world, projected on the ground.
std::vector<Point2> sole_corners(const RobotSimulation& sim, const model::Data& data) {
  const model::RobotDescription& d = sim.robot().description;
  std::vector<Point2> corners;
  for (model::Side side : model::kSides)
    for (double sx : {-0.5, 0.5})
      for (double sy : {-0.5, 0.5})
        corners.push_back((data.frame_poses[d.sole_frames[side]] *
                           Eigen::Vector3d(sx * d.sole.length, sy * d.sole.width, 0.0))
                              .head<2>());
  return corners;
}

TEST(Standing, TheSolesCarryTheWeightTheSensorsReadItTheBaseStays) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  const model::Model& model = sim.robot().model;
  const model::RobotDescription& description = sim.robot().description;
  const Eigen::Vector3d gravity(0.0, 0.0, -sim.config().gravity);
  run_for(sim, 1.0);  // settling

  const TruthState& truth = sim.truth();
  const SensorReadings& readings = sim.readings();
  const double vertical =
      truth.contact_force[model::kLeft].z() + truth.contact_force[model::kRight].z();
  EXPECT_NEAR(vertical / weight(sim), 1.0, 0.01);
  RecordProperty("contact_force_error", figure(vertical / weight(sim) - 1.0));

  model::Data data(model);
  model::forward_kinematics(model, data, truth.base_pose, readings.joint_position);
  for (model::Side side : model::kSides) {
    // Contact force minus the weight of the foot, torque about the sensor.
    const Eigen::Isometry3d& sensor = data.frame_poses[description.fts_frames[side]];
    const model::MassProperties below =
        model::subtree_mass_properties(model, data, description.fts_frames[side]);
    const Eigen::Vector3d o = sensor.translation();
    const Eigen::Vector3d& f_contact = truth.contact_force[side];
    const Eigen::Vector3d expected_force = f_contact + below.mass * gravity;
    const Eigen::Vector3d expected_torque = truth.contact_torque[side] +
                                            (truth.sole_position[side] - o).cross(f_contact) +
                                            (below.com - o).cross(below.mass * gravity);
    const Eigen::Vector3d force = sensor.linear() * readings.foot_wrench[side].force;
    const Eigen::Vector3d torque = sensor.linear() * readings.foot_wrench[side].torque;
    EXPECT_LT((force - expected_force).norm(), 0.01 * expected_force.norm()) << "side " << side;
    // 1% of the force on a lever of the sole's half length.
    EXPECT_LT((torque - expected_torque).norm(), 0.01 * expected_force.norm() * 0.11)
        << "side " << side;
    RecordProperty("fts_force_error_" + std::to_string(side),
                   figure((force - expected_force).norm() / expected_force.norm()));
  }

  const std::vector<Point2> polygon = convex_hull(sole_corners(sim, data));
  EXPECT_GT(inside_margin(polygon, truth.com.head<2>()), 0.02);  // [m]

  const Eigen::Vector3d base = truth.base_pose.translation();
  run_for(sim, 5.0);
  const double drift = (sim.truth().base_pose.translation() - base).norm();
  EXPECT_LT(drift, 1e-3);
  RecordProperty("base_drift_5s_m", figure(drift));
  EXPECT_FALSE(sim.truth().fallen);
}

TEST(Standing, TheSolesSinkByTheWeightOverTheConfiguredStiffness) {
  const double stiffness = lola_robot().description.contact.stiffness;  // per sole
  RobotSimulation flat(lola_robot(), ideal_sensors());
  SimulationConfig soft_config = ideal_sensors();
  soft_config.terrain.type = "soft";
  soft_config.terrain.soft_begin = -1.0;
  soft_config.terrain.soft_end = 1.0;
  soft_config.terrain.soft_stiffness_scale = 0.2;
  RobotSimulation soft(lola_robot(), soft_config);
  run_for(flat, 1.0);
  run_for(soft, 1.0);
  for (model::Side side : model::kSides) {
    // The stiffness centre of the sole corners is the sole centre: a rigid sole sinks there by
    // F / k. The toe joint (600 N m/rad) gives a little under the toe segment's load and
    // shifts some of it to the heel: the sole centre sinks 3% more on hard ground.
    const double force = flat.truth().contact_force[side].z();
    EXPECT_NEAR(-flat.truth().sole_position[side].z(), force / stiffness, 0.04 * force / stiffness);
    const double soft_force = soft.truth().contact_force[side].z();
    EXPECT_NEAR(-soft.truth().sole_position[side].z(), soft_force / (0.2 * stiffness),
                0.02 * soft_force / (0.2 * stiffness));
    RecordProperty("sinkage_error_" + std::to_string(side),
                   figure(-flat.truth().sole_position[side].z() * stiffness / force - 1.0));
  }
  EXPECT_FALSE(soft.truth().fallen);
}

/// The robot placed at x on the raised (or lowered) side of a step stands there.
void stand_beyond_step(double step_height) {
  SimulationConfig config = ideal_sensors();
  config.terrain.type = "step";
  config.terrain.step_distance = 0.3;
  config.terrain.step_height = step_height;
  RobotSimulation sim(lola_robot(), config);
  Eigen::Isometry3d pose = lifted_stance(sim, step_height);
  pose.translation().x() += 0.6;
  sim.reset(sim.robot().description.nominal_posture(), pose);
  run_for(sim, 1.0);
  const TruthState& truth = sim.truth();
  EXPECT_NEAR((truth.contact_force[0].z() + truth.contact_force[1].z()) / weight(sim), 1.0, 0.01);
  for (model::Side side : model::kSides)
    EXPECT_NEAR(truth.sole_position[side].z(), step_height, 2e-3);
  EXPECT_FALSE(truth.fallen);
}

TEST(Standing, OnTheUpperSideOfAStep) {
  stand_beyond_step(0.1);
}
TEST(Standing, OnTheLowerSideOfAStep) {
  stand_beyond_step(-0.1);
}

TEST(Standing, ALateralPushBelowTheFrictionLimitMovesNoFoot) {
  RobotSimulation sim(lola_robot(), ideal_sensors());
  run_for(sim, 0.5);
  const std::array<Eigen::Vector3d, 2> soles = sim.truth().sole_position;
  Push push;
  push.link = "torso";
  push.point = Eigen::Vector3d(0.0, 0.0, 0.2);
  // 15 N at the torso (1.35 m up) tilts 112 N of weight from one foot to the other; 40 N
  // would lift the inner sole edge of one foot.
  push.force = Eigen::Vector3d(0.0, 15.0, 0.0);
  push.start_tick = sim.tick();
  push.duration_ticks = ticks(sim, 2.0);
  sim.add_push(push);
  run_for(sim, 2.0);
  for (model::Side side : model::kSides) {
    // The tangential springs deflect by f / k (0.03 mm), the feet stick.
    EXPECT_LT((sim.truth().sole_position[side] - soles[side]).head<2>().norm(), 0.1e-3);
  }
  EXPECT_FALSE(sim.truth().fallen);
}

}  // namespace
}  // namespace lola::sim::test
