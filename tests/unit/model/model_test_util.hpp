// Shared by the lola_model tests: the paths of the LOLA robot files, a small arm whose poses
// and mass properties are computed by hand, and helpers for configurations.
#pragma once

#include <Eigen/Geometry>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "lola/model/model.hpp"

namespace lola::model::test {

inline const std::string kLolaUrdf = std::string(LOLA_ROBOT_DIR) + "/lola.urdf";
inline const std::string kLolaYaml = std::string(LOLA_ROBOT_DIR) + "/lola.yaml";

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A base, a vertical shoulder 0.5 m above the base origin, an upper arm 0.4 m along x, an elbow
// about y and a forearm with a 0.25 kg tool fixed 0.3 m along its x (lumped into the forearm).
// The elbow hangs on a massless bracket fixed half-way along the upper arm and turned 90 deg,
// which the elbow's origin turns back: the elbow frame is 0.4 m along the upper arm's x.
inline const char* const kArmUrdf = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="bracket_mount" type="fixed">
    <parent link="upper"/>
    <child link="bracket"/>
    <origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="bracket"/>
  <joint name="elbow" type="revolute">
    <parent link="bracket"/>
    <child link="forearm"/>
    <origin xyz="0 -0.2 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="5"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <collision>
      <origin xyz="0.15 0 0"/>
      <geometry><box size="0.3 0.04 0.04"/></geometry>
    </collision>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.3 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
)";

/// Uniformly random joint angles within the limits.
inline Eigen::VectorXd random_q(const Model& model, std::mt19937& rng) {
  Eigen::VectorXd q(model.joint_count());
  for (int j = 0; j < model.joint_count(); ++j) {
    const JointLimits& l = model.joints()[j].limits;
    q[j] = std::uniform_real_distribution<double>(l.lower, l.upper)(rng);
  }
  return q;
}

/// A random base pose within a metre of the origin, any orientation.
inline Eigen::Isometry3d random_pose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  pose.linear() =
      Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  return pose;
}

}  // namespace lola::model::test
