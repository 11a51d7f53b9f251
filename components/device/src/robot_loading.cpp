#include "lola/device/robot_loading.hpp"

#include "lola_msgs/msg/RobotConstants.h"

namespace lola::device {

model::Robot load_bus_robot(const std::string& urdf, const std::string& description) {
  model::Robot robot = model::load_robot(urdf, description);
  const auto bus_joints = static_cast<int>(lola_msgs::msg::RobotConstants_Constants::JOINT_COUNT);
  if (robot.model.joint_count() != bus_joints)
    throw config::ConfigError(urdf, 0, "",
                              std::to_string(robot.model.joint_count()) +
                                  " actuated joints; the bus carries exactly " +
                                  std::to_string(bus_joints));
  return robot;
}

}  // namespace lola::device
