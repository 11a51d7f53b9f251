#include "lola/planner/robot_stance.hpp"

#include <cmath>

#include "lola/model/kinematics.hpp"

namespace lola::planner {

RobotStance nominal_stance(const model::Robot& robot) {
  model::Data data(robot.model);
  const auto& soles = robot.description.sole_frames;
  model::stance_base_pose(robot.model, data, robot.description.nominal_posture(),
                          soles[model::kLeft], soles[model::kRight]);
  RobotStance stance;
  for (const model::Side side : model::kSides) {
    const Eigen::Isometry3d& sole = data.frame_poses[soles[side]];
    const Eigen::Vector3d x_axis = sole.linear().col(0);
    stance.feet[side].pose = {sole.translation().x(), sole.translation().y(),
                              std::atan2(x_axis.y(), x_axis.x())};
    stance.feet[side].z = sole.translation().z();
  }
  stance.com_height_m = data.com.z() - 0.5 * (stance.feet[0].z + stance.feet[1].z);
  stance.sole = {robot.description.sole.length, robot.description.sole.width};
  return stance;
}

}  // namespace lola::planner
