// The robot's sensors synthesized from the physics (not truth plus noise): the accelerometer
// from the IMU point's acceleration, the force/torque sensors from the Newton-Euler balance
// of the parts below them; then the seeded noise and bias of model::SensorNoise.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>

#include "lola/model/robot_description.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace lola::sim {

/// Accelerometer: the specific force a - g of the IMU point, in the IMU frame [m/s^2]
/// (+|g| up at rest, 0 in free fall). `acceleration` and `gravity` in the world.
Eigen::Vector3d specific_force(const Eigen::Matrix3d& imu_rotation,
                               const Eigen::Vector3d& acceleration, const Eigen::Vector3d& gravity);

/// What acts on the parts below a force/torque sensor (the sensor's body and the bodies it
/// carries) over one tick, world axes, moments about the world origin.
struct BelowSensorBalance {
  Eigen::Vector3d momentum_rate = Eigen::Vector3d::Zero();          // dP/dt [N]
  Eigen::Vector3d angular_momentum_rate = Eigen::Vector3d::Zero();  // dH/dt [N m]
  Eigen::Vector3d external_force = Eigen::Vector3d::Zero();         // contacts and pushes, mean [N]
  Eigen::Vector3d external_moment = Eigen::Vector3d::Zero();        // their moment, mean [N m]
  double mass = 0.0;                                                // [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                    // mean over the tick [m]
};

/// The sensor's reading: the wrench the parts below exert on the parts above, in the sensor
/// frame X_WS, torque about its origin. Newton-Euler for the parts below, whose only other
/// loads are external and gravity: F = F_ext + m g - dP/dt, M_origin = M_ext + m c x g - dH/dt,
/// i.e. the contact wrench below moved to the sensor minus the weight and the inertia of the
/// parts below.
Wrench force_torque_reading(const BelowSensorBalance& below, const Eigen::Vector3d& gravity,
                            const Eigen::Isometry3d& sensor_pose);

/// Noise and bias of the readings (model::SensorNoise): reading = physics + bias + white
/// Gaussian noise per axis, from one std::mt19937_64 drawn in a fixed order, so the same seed
/// gives the same readings. Disabled: readings = physics.
class SensorNoiseModel {
 public:
  SensorNoiseModel(const model::SensorNoise& noise, uint64_t seed, bool enabled);
  /// Restarts the noise sequence from the seed.
  void reseed();
  /// Adds noise and bias to the physical readings in place.
  void apply(SensorReadings& readings);

 private:
  double gaussian(double standard_deviation) { return standard_deviation * normal_(generator_); }
  Eigen::Vector3d gaussian3(double standard_deviation) {
    const double x = gaussian(standard_deviation);
    const double y = gaussian(standard_deviation);
    return {x, y, gaussian(standard_deviation)};
  }

  model::SensorNoise noise_;
  uint64_t seed_;
  bool enabled_;
  std::mt19937_64 generator_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace lola::sim
