// The planner's view of the robot, from lola_model: the nominal posture standing on flat ground.
#pragma once

#include "lola/model/robot_description.hpp"
#include "lola/planner/planner.hpp"

namespace lola::planner {

/// Feet and CoM height of the nominal posture standing with the soles' midpoint at the world
/// origin (model::stance_base_pose), and the sole size.
RobotStance nominal_stance(const model::Robot& robot);

}  // namespace lola::planner
