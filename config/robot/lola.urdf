<?xml version="1.0"?>
<!--
  LOLA-like biped (TUM's LOLA: 60 kg, 1.8 m, 24 actuated joints, IMU on the upper body,
  a 6-axis force/torque sensor per foot, actuated toe joints). Kinematics, masses,
  inertias and limits are this project's reconstruction: config/robot/README.md gives the
  source of every figure (public LOLA facts) or states the assumption made.

  Conventions
  - SI units. World and every frame: x forward, y left, z up. At q = 0 all frames are
    aligned with the pelvis (legs straight, arms hanging, feet flat).
  - Root link = pelvis: the floating base, carrying the IMU.
  - Every joint axis is a unit axis of its frame; positive rotation by the right-hand rule
    (knee positive = flexion, hip/ankle pitch negative = thigh/toes up, left hip roll
    positive = abduction, toe negative = toe bent up as in toe-off).
  - Inertias: <origin> at the link's CoM, tensor about the CoM in link axes (solid boxes and
    cylinders of the link's mass, so positive definite and within the triangle inequality).
  - Collision geometry: boxes, cylinders, spheres. Each foot is two boxes that form the sole
    (0.22 m x 0.10 m): the heel segment (0.16 m) on <l|r>_foot and the toe segment (0.06 m)
    on <l|r>_toe_segment, split at the toe joint; their bottom faces are the sole at q = 0.
  - Frames (massless links on fixed joints): imu, <l|r>_fts (force/torque sensor, at the
    ankle), <l|r>_sole (sole centre on its bottom surface, z up), <l|r>_hand, camera.
  - Limits: <limit effort> and velocity are the drive's torque and speed limits; lower/upper
    the joint's range. The joint order of the bus is in lola.yaml, not here.
-->
<robot name="lola">

  <!-- ===== Upper body: the floating base ===== -->
  <!-- Floating base: pelvis structure with the hip yaw drives, the waist drives, the central computer and the IMU. -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="11.4"/>
      <inertia ixx="0.10982" ixy="0" ixz="0" iyy="0.0551" iyz="0" izz="0.11628"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.18 0.3 0.16"/></geometry>
    </collision>
  </link>
  <joint name="imu_mount" type="fixed">
    <parent link="pelvis"/>
    <child link="imu"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <!-- IMU frame (fiber-optic gyros + MEMS accelerometers), on the pelvis. -->
  <link name="imu"/>

  <!-- ===== Left leg (7 joints): hip yaw, roll, pitch; knee; ankle pitch, roll; toe. ===== -->
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.09 -0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="120" velocity="6"/>
  </joint>
  <!-- Hip yaw output: housing of the hip roll drive. -->
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000925" ixy="0" ixz="0" iyy="0.000925" iyz="0" izz="0.00125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.6" effort="250" velocity="6"/>
  </joint>
  <!-- Hip roll output: hip pitch drive and the hip cross. -->
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00406667" iyz="0" izz="0.00406667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="250" velocity="7"/>
  </joint>
  <!-- Thigh with the knee drive mounted close to the hip (LOLA's mass concentration near the hip). -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.05345" ixy="0" ixz="0" iyy="0.05345" iyz="0" izz="0.0169"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.38"/></geometry>
    </collision>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="300" velocity="8"/>
  </joint>
  <!-- Shank with the two ankle drives mounted close to the knee. -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0191533" ixy="0" ixz="0" iyy="0.0191533" iyz="0" izz="0.00433333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.38"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.7" effort="200" velocity="8"/>
  </joint>
  <!-- Ankle cross between the ankle pitch and roll axes. -->
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="120" velocity="8"/>
  </joint>
  <!-- Foot (heel segment): ankle roll output, force/torque sensor, sole plate behind the toe joint. Its collision box is the heel part of the sole. -->
  <link name="l_foot">
    <inertial>
      <origin xyz="-0.01 0 -0.055" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00173833" ixy="0" ixz="0" iyy="0.00355833" iyz="0" izz="0.00415333"/>
    </inertial>
    <collision>
      <origin xyz="-0.03 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.16 0.1 0.04"/></geometry>
    </collision>
  </link>
  <joint name="l_toe" type="revolute">
    <parent link="l_foot"/>
    <child link="l_toe_segment"/>
    <origin xyz="0.05 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.2" effort="50" velocity="10"/>
  </joint>
  <!-- Toe segment in front of the toe joint; its collision box is the toe part of the sole. -->
  <link name="l_toe_segment">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000181667" ixy="0" ixz="0" iyy="7.5e-05" iyz="0" izz="0.000226667"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.1 0.04"/></geometry>
    </collision>
  </link>
  <joint name="l_fts_mount" type="fixed">
    <parent link="l_foot"/>
    <child link="l_fts"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
  </joint>
  <!-- 6-axis force/torque sensor frame at the ankle (measures the wrench the ankle applies to the foot). -->
  <link name="l_fts"/>
  <joint name="l_sole_mount" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.09" rpy="0 0 0"/>
  </joint>
  <!-- Sole frame: centre of the whole sole rectangle, on its bottom surface, z up. -->
  <link name="l_sole"/>

  <!-- ===== Right leg: the mirror image of the left (y -> -y, roll limits mirrored). ===== -->
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.09 -0.04" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6" upper="0.6" effort="120" velocity="6"/>
  </joint>
  <!-- Hip yaw output: housing of the hip roll drive. -->
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.000925" ixy="0" ixz="0" iyy="0.000925" iyz="0" izz="0.00125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.35" effort="250" velocity="6"/>
  </joint>
  <!-- Hip roll output: hip pitch drive and the hip cross. -->
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00333333" ixy="0" ixz="0" iyy="0.00406667" iyz="0" izz="0.00406667"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.12 0.1 0.1"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="0.6" effort="250" velocity="7"/>
  </joint>
  <!-- Thigh with the knee drive mounted close to the hip (LOLA's mass concentration near the hip). -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.05345" ixy="0" ixz="0" iyy="0.05345" iyz="0" izz="0.0169"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><box size="0.12 0.12 0.38"/></geometry>
    </collision>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.2" effort="300" velocity="8"/>
  </joint>
  <!-- Shank with the two ankle drives mounted close to the knee. -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0191533" ixy="0" ixz="0" iyy="0.0191533" iyz="0" izz="0.00433333"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.21" rpy="0 0 0"/>
      <geometry><box size="0.1 0.1 0.38"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.42" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.9" upper="0.7" effort="200" velocity="8"/>
  </joint>
  <!-- Ankle cross between the ankle pitch and roll axes. -->
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="120" velocity="8"/>
  </joint>
  <!-- Foot (heel segment): ankle roll output, force/torque sensor, sole plate behind the toe joint. Its collision box is the heel part of the sole. -->
  <link name="r_foot">
    <inertial>
      <origin xyz="-0.01 0 -0.055" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00173833" ixy="0" ixz="0" iyy="0.00355833" iyz="0" izz="0.00415333"/>
    </inertial>
    <collision>
      <origin xyz="-0.03 0 -0.07" rpy="0 0 0"/>
      <geometry><box size="0.16 0.1 0.04"/></geometry>
    </collision>
  </link>
  <joint name="r_toe" type="revolute">
    <parent link="r_foot"/>
    <child link="r_toe_segment"/>
    <origin xyz="0.05 0 -0.07" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="0.2" effort="50" velocity="10"/>
  </joint>
  <!-- Toe segment in front of the toe joint; its collision box is the toe part of the sole. -->
  <link name="r_toe_segment">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000181667" ixy="0" ixz="0" iyy="7.5e-05" iyz="0" izz="0.000226667"/>
    </inertial>
    <collision>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.1 0.04"/></geometry>
    </collision>
  </link>
  <joint name="r_fts_mount" type="fixed">
    <parent link="r_foot"/>
    <child link="r_fts"/>
    <origin xyz="0 0 -0.035" rpy="0 0 0"/>
  </joint>
  <!-- 6-axis force/torque sensor frame at the ankle (measures the wrench the ankle applies to the foot). -->
  <link name="r_fts"/>
  <joint name="r_sole_mount" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.09" rpy="0 0 0"/>
  </joint>
  <!-- Sole frame: centre of the whole sole rectangle, on its bottom surface, z up. -->
  <link name="r_sole"/>

  <!-- ===== Waist (2 joints): torso yaw and roll w.r.t. the pelvis. ===== -->
  <joint name="waist_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="waist_link"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.8" upper="0.8" effort="100" velocity="5"/>
  </joint>
  <!-- Between the waist yaw and roll axes. -->
  <link name="waist_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000666667" ixy="0" ixz="0" iyy="0.000666667" iyz="0" izz="0.001"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="waist_roll" type="revolute">
    <parent link="waist_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="150" velocity="5"/>
  </joint>
  <!-- Torso: frame above the waist, shoulder drives. -->
  <link name="torso">
    <inertial>
      <origin xyz="-0.02 0 0.18" rpy="0 0 0"/>
      <mass value="13"/>
      <inertia ixx="0.251333" ixy="0" ixz="0" iyy="0.183733" iyz="0" izz="0.154267"/>
    </inertial>
    <collision>
      <origin xyz="-0.02 0 0.18" rpy="0 0 0"/>
      <geometry><box size="0.2 0.32 0.36"/></geometry>
    </collision>
  </link>

  <!-- ===== Left arm (3 joints): shoulder pitch, roll; elbow. ===== -->
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.2 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="1.2" effort="40" velocity="6"/>
  </joint>
  <!-- Between the shoulder pitch and roll axes. -->
  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0.025 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000324" ixy="0" ixz="0" iyy="0.000324" iyz="0" izz="0.000324"/>
    </inertial>
    <collision>
      <origin xyz="0 0.025 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="1.5" effort="40" velocity="6"/>
  </joint>
  <!-- Upper arm with the elbow drive. -->
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00844667" ixy="0" ixz="0" iyy="0.00844667" iyz="0" izz="0.00112"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0" effort="30" velocity="7"/>
  </joint>
  <!-- Forearm and hand. -->
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00683958" ixy="0" ixz="0" iyy="0.00683958" iyz="0" izz="0.0006125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="l_hand_mount" type="fixed">
    <parent link="l_forearm"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <!-- Hand frame at the end of the forearm. -->
  <link name="l_hand"/>

  <!-- ===== Right arm. ===== -->
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.2 0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="1.2" effort="40" velocity="6"/>
  </joint>
  <!-- Between the shoulder pitch and roll axes. -->
  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 -0.025 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000324" ixy="0" ixz="0" iyy="0.000324" iyz="0" izz="0.000324"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.025 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
    </collision>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 -0.05 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="0.1" effort="40" velocity="6"/>
  </joint>
  <!-- Upper arm with the elbow drive. -->
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00844667" ixy="0" ixz="0" iyy="0.00844667" iyz="0" izz="0.00112"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.26"/></geometry>
    </collision>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.2" upper="0" effort="30" velocity="7"/>
  </joint>
  <!-- Forearm and hand. -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00683958" ixy="0" ixz="0" iyy="0.00683958" iyz="0" izz="0.0006125"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="r_hand_mount" type="fixed">
    <parent link="r_forearm"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <!-- Hand frame at the end of the forearm. -->
  <link name="r_hand"/>

  <!-- ===== Head (2 joints): pan, tilt. ===== -->
  <joint name="head_pan" type="revolute">
    <parent link="torso"/>
    <child link="neck_link"/>
    <origin xyz="0 0 0.42" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="10" velocity="5"/>
  </joint>
  <!-- Between the head pan and tilt axes. -->
  <link name="neck_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000173333" ixy="0" ixz="0" iyy="0.000173333" iyz="0" izz="0.00018"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="head_tilt" type="revolute">
    <parent link="neck_link"/>
    <child link="head"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.8" effort="10" velocity="5"/>
  </joint>
  <!-- Stereo camera head. -->
  <link name="head">
    <inertial>
      <origin xyz="0.02 0 0.075" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.009375" ixy="0" ixz="0" iyy="0.007215" iyz="0" izz="0.00984"/>
    </inertial>
    <collision>
      <origin xyz="0.02 0 0.075" rpy="0 0 0"/>
      <geometry><box size="0.16 0.2 0.15"/></geometry>
    </collision>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="head"/>
    <child link="camera"/>
    <origin xyz="0.1 0 0.07" rpy="0 0 0"/>
  </joint>
  <!-- Camera frame between the stereo cameras, x along the optical axis. -->
  <link name="camera"/>
</robot>
