# LOLA-like biped: everything about the robot that lola.urdf does not say. Read by
# lola::model::load_robot() together with the URDF; every name is checked against it.
# SI units (m, kg, rad, s, N, N m). Where each figure comes from: README.md beside this file.

# The joint order of q and of every joint array on the bus (lola_msgs JOINT_COUNT = 24).
# It must list each actuated joint of lola.urdf exactly once.
joint_order:
  - l_hip_yaw         # 0
  - l_hip_roll        # 1
  - l_hip_pitch       # 2
  - l_knee            # 3
  - l_ankle_pitch     # 4
  - l_ankle_roll      # 5
  - l_toe             # 6
  - r_hip_yaw         # 7
  - r_hip_roll        # 8
  - r_hip_pitch       # 9
  - r_knee            # 10
  - r_ankle_pitch     # 11
  - r_ankle_roll      # 12
  - r_toe             # 13
  - waist_yaw         # 14
  - waist_roll        # 15
  - l_shoulder_pitch  # 16
  - l_shoulder_roll   # 17
  - l_elbow           # 18
  - r_shoulder_pitch  # 19
  - r_shoulder_roll   # 20
  - r_elbow           # 21
  - head_pan          # 22
  - head_tilt         # 23

# Named joint configurations [rad]; joints not listed are 0. "nominal" is required: the
# standing posture the drives hold after a reset. Knees bent, feet flat and the upper body
# upright (hip_pitch + knee + ankle_pitch = 0): CoM 0.935 m above the soles, 2 mm in front of
# the ankles (lola_model prints it).
postures:
  nominal:
    l_hip_pitch: -0.37
    l_knee: 0.70
    l_ankle_pitch: -0.33
    r_hip_pitch: -0.37
    r_knee: 0.70
    r_ankle_pitch: -0.33
    l_elbow: -0.30
    r_elbow: -0.30

# Frames (URDF links) of the sensors and the soles.
frames:
  imu: imu                                # IMU on the upper body (pelvis)
  fts: {left: l_fts, right: r_fts}        # 6-axis force/torque sensors at the ankles
  sole: {left: l_sole, right: r_sole}     # sole centres, on the bottom surface, z up

# Sole rectangle of each foot, centred on its sole frame; the toe joint splits it.
sole:
  length: 0.22       # heel edge to toe tip [m]
  width: 0.10        # [m]
  toe_length: 0.06   # toe segment in front of the toe joint [m] (heel segment: 0.16 m)

# Rubber sole on a rigid floor, per foot (whole sole): unilateral spring-damper normal to the
# ground and Coulomb friction. Standing, 300 N per foot sink 1 mm; both feet with the 60 kg
# robot: 16 Hz vertical mode, damping ratio 0.67.
contact:
  stiffness: 3.0e5   # [N/m]
  damping: 4.0e3     # [N s/m]
  friction: 0.9      # static = kinetic

# Sensor readings = truth + bias + white Gaussian noise (standard deviation per axis), at
# 1 kHz. Biases are residual offsets after calibration; set them and the noise to 0 for
# ideal sensors.
sensors:
  imu:                                   # in the IMU frame
    orientation_std: 1.0e-3              # fused, drift-free orientation [rad] (0.06 deg)
    angular_velocity_std: 1.0e-3         # fiber-optic gyros [rad/s]
    angular_velocity_bias: {x: 1.0e-5, y: -1.0e-5, z: 1.0e-5}   # [rad/s] (2 deg/h)
    linear_acceleration_std: 0.02        # MEMS accelerometers [m/s^2]
    linear_acceleration_bias: {x: 0.01, y: -0.01, z: 0.01}      # [m/s^2] (1 mg)
  fts:                                   # in each sensor's frame
    force_std: 0.5                       # [N]
    torque_std: 0.02                     # [N m]
    force_bias: {x: 0.0, y: 0.0, z: 1.0}    # [N]
    torque_bias: {x: 0.0, y: 0.0, z: 0.0}   # [N m]
  joints:
    position_std: 2.0e-5                 # link-side absolute encoder [rad]
    velocity_std: 2.0e-3                 # [rad/s]
    torque_std: 0.5                      # estimated from motor current [N m]

# Drive model per joint group (each actuated joint in exactly one group), LOLA's stiff
# position-controlled servos seen from the joint:
#   tau = clamp(kp (q_d - q) + kd (qdot_d - qdot), -effort, +effort)
#         - viscous_friction qdot - coulomb_friction sign(qdot)
# Torque and speed limits are the URDF's <limit effort velocity> of each joint (one source).
# armature = reflected rotor inertia (J_rotor ratio^2), added to the joint-space inertia.
# kp [N m/rad], kd [N m s/rad], viscous_friction [N m s/rad], coulomb_friction [N m],
# armature [kg m^2]. kd gives a damping ratio of 0.65-0.85 on the inertia each joint moves in
# the nominal posture, armature included (lola_model prints w_n and zeta per joint).
drives:
  hip_yaw:
    joints: [l_hip_yaw, r_hip_yaw]
    kp: 8000
    kd: 50
    viscous_friction: 1.0
    coulomb_friction: 1.5
    armature: 0.05
  hip:
    joints: [l_hip_roll, l_hip_pitch, r_hip_roll, r_hip_pitch]
    kp: 25000
    kd: 380
    viscous_friction: 2.0
    coulomb_friction: 2.5
    armature: 0.10
  knee:
    joints: [l_knee, r_knee]
    kp: 25000
    kd: 200
    viscous_friction: 2.0
    coulomb_friction: 2.5
    armature: 0.15
  ankle:
    joints: [l_ankle_pitch, l_ankle_roll, r_ankle_pitch, r_ankle_roll]
    kp: 15000
    kd: 58
    viscous_friction: 1.5
    coulomb_friction: 2.0
    armature: 0.08
  toe:
    joints: [l_toe, r_toe]
    kp: 600
    kd: 2.5
    viscous_friction: 0.05
    coulomb_friction: 0.3
    armature: 0.004
  waist_yaw:
    joints: [waist_yaw]
    kp: 15000
    kd: 150
    viscous_friction: 1.0
    coulomb_friction: 1.5
    armature: 0.05
  waist_roll:
    joints: [waist_roll]
    kp: 15000
    kd: 270
    viscous_friction: 1.0
    coulomb_friction: 1.5
    armature: 0.05
  shoulder:
    joints: [l_shoulder_pitch, l_shoulder_roll, r_shoulder_pitch, r_shoulder_roll]
    kp: 3000
    kd: 40
    viscous_friction: 0.2
    coulomb_friction: 0.5
    armature: 0.02
  elbow:
    joints: [l_elbow, r_elbow]
    kp: 1500
    kd: 13
    viscous_friction: 0.2
    coulomb_friction: 0.4
    armature: 0.02
  head:
    joints: [head_pan, head_tilt]
    kp: 300
    kd: 3.5
    viscous_friction: 0.02
    coulomb_friction: 0.1
    armature: 0.004
