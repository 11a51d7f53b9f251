// The prediction model's mass properties from the robot model (lola_model), in the nominal
// posture:
//   M    the robot's total mass;
//   m_f  one foot: the mass the foot's force/torque sensor carries, i.e. the subtree of the
//        body its FTS frame is on (the foot below the ankle roll joint with its toe segment:
//        1.4 + 0.2 = 1.6 kg for config/robot). Chosen so that the sensor reads the model's
//        contact force minus exactly this mass's weight and inertia (inclination_observer.hpp,
//        F_m); the ankle link between the ankle's pitch and roll joints (0.3 kg) is above the
//        sensor and belongs to the upper body mass m_b = M - 2 m_f with the rest of the legs;
//   Theta the upper body's inertia about its own centre of mass: every body except the two
//        feet, each one's own inertia plus m r^2 about their common CoM, about the world's
//        y axis (sagittal direction) and x axis (lateral direction), the robot at the
//        stance pose of its nominal posture (yaw 0).
#pragma once

#include "lola/model/robot_description.hpp"
#include "lola/observer/biped_observer.hpp"

namespace lola::observer {

struct RobotMassProperties {
  double total_mass = 0.0;        // M [kg]
  double foot_mass = 0.0;         // m_f [kg]
  double inertia_sagittal = 0.0;  // Theta about y [kg m^2]
  double inertia_lateral = 0.0;   // Theta about x [kg m^2]
};

/// The figures above; throws std::invalid_argument if the robot has no FTS frames.
RobotMassProperties robot_mass_properties(const model::Robot& robot);

/// Puts them into both directions' ModelParameters (body_mass = M - 2 m_f, foot_mass,
/// body_inertia).
void apply(const RobotMassProperties& properties, DirectionModels& models);

}  // namespace lola::observer
