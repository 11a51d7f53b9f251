// The robot as a process on the device topics loads it: config/robot's URDF and description
// (lola_model), and the one check the bus adds, that its joint count is the fixed size of
// every joint array on the bus (lola_msgs RobotConstants JOINT_COUNT).
#pragma once

#include <string>

#include "lola/model/robot_description.hpp"

namespace lola::device {

/// lola::model::load_robot(urdf, description), then the joint count. Throws
/// lola::config::ConfigError naming the file and the problem (as load_robot does).
model::Robot load_bus_robot(const std::string& urdf, const std::string& description);

}  // namespace lola::device
