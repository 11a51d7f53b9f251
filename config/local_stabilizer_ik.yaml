# Parameters of the local_stabilizer_ik algorithms (lola_wbik, components/local_stabilizer_ik):
# LocalStabilizerIkConfig. Loaded with lola_config: an unknown key, a wrong type or a value out
# of range is refused with file, line and key. SI units; README.md beside the component has
# the equations these parameters enter.

tick_s: 0.001               # control period = device tick [s]
resync_blend_time: 1.0      # after a (re)start: measured posture -> targets, quintic [s]
local_stabilization: true   # hybrid force/position control on at start (fades in)

# Whole-body inverse kinematics (WholeBodyIkConfig).
ik:
  task_feedback_gain: 200.0             # K: tracking error decays by (1 - K tick) per tick [1/s]; K tick <= 1
  max_feedback_linear_velocity: 0.1     # cap of |K e| per position task (CoM, soles) [m/s]
  max_feedback_angular_velocity: 0.5    # cap of |K e| per orientation task and toe [rad/s]
  joint_limit_margin: 0.02              # set points stay this far inside each joint range [rad]
  velocity_limit_scale: 0.9             # set-point speeds up to this x the URDF speed limit [-]
  damping:                              # damped least squares near singularities
    singular_value_threshold: 0.02      # epsilon: damping below this singular value of J [-]
    max_damping: 0.02                   # lambda_max: damping at a zero singular value [-]
  null_space:                           # redundancy (waist, arms, head): Liegeois' gradient projection
    comfort_posture: nominal            # q_comfort: a posture of config/robot/lola.yaml
    posture_gain: 2.0                   # k_posture: pull towards q_comfort [1/s]
    limit_avoidance_gain: 10.0          # k_limit: push off a limit within the zone [1/s]
    limit_avoidance_zone: 0.1           # d0: the repulsion acts within this of a limit [rad]
    max_rate: 0.5                       # cap of each redundant joint's null-space rate [rad/s]

# Local stabilization, hybrid force/position control (LocalStabilizerConfig).
stabilizer:
  inclination_stiffness: {x: 825.0, y: 825.0}     # K_p, inclination error -> restoring torque [N m/rad]
  inclination_damping: {x: 250.0, y: 250.0}      # K_d, inclination rate error -> torque [N m s/rad]
  max_torque_modification: {x: 50.0, y: 80.0}    # T_max, |restoring torque| [N m]: the support bounds it (step 3's CoP clamp), not the cap (README: 25 / 50 left a lateral tilt unrighted in double support)
  cop_margin: 0.01                               # desired CoPs this far inside the sole edges [m]
  foot_torque_damping: {x: 25.0, y: 75.0}        # D, foot torque admittance: rate = torque error / D [N m s/rad]
  foot_rotation_time_constant: 0.5               # T_rot, leak of the foot rotation [s]
  max_foot_rotation: {x: 0.1, y: 0.1}            # |foot rotation| about the sole's x, y [rad]
  max_foot_rotation_rate: {x: 0.5, y: 0.5}       # its rate [rad/s]
  force_difference_damping: 1.2e4                # D_z, height admittance: rate = force difference error / D_z [N s/m]
  height_time_constant: 0.5                      # T_z, leak of the height difference [s]
  max_height_difference: 0.03                    # |left - right sole height modification| [m]
  max_height_rate: 0.1                           # its rate [m/s]
  fade_time: 0.1                                 # switching the stabilization on or off [s]
  placement_feedback: true                       # swing foot driven to its target as measured (joints + inclination)
  placement_time_constant: 0.03                  # T_p of that correction [s]
  max_placement_correction: 0.05                 # |correction| per axis [m]
  placement_fade_time: 0.5                       # its fade-out once both feet are planned down [s]

# The predictive stabilizer's modification Delta w from rt/lola/stabilizer
# (StabilizerModificationConfig, stabilizer_modification.hpp): CoM from u, swing foot to Gamma.
modification:
  fade_time_s: 0.1                 # fade in / out of the modification (quintic) [s]
  stale_after_s: 0.06              # command in force this old (from its apply_tick): fade out [s] (3 missed 20 ms cycles)
  freeze_before_touchdown_s: 0.1   # a command this close to the step's touchdown leaves its target as it is [s]
  landed_release_s: 0.2            # a landed foot's height and tilt (Delta z, Delta c) back to the plan over this time [s]; 0: held for the stance
  stance_settle_speed: 0.02        # a landed foot's held position moves to the re-anchored plan's (leg odometry) at most this fast [m/s]; 0: held for the stance (README: walking with mpc fell at 28.7 s, walks 60 s with it)
  stance_settle_yaw_rate: 0.1      # and its heading [rad/s]; 0: held
  body_mass_ratio: 0.0             # m_b / M, Delta x_com = (m_b / M) Delta x_b [-]; 0: 1 - 2 m_f / M of the robot model (0.947)
  max_step_offset: 0.2             # |Delta L_x|, |Delta L_y| in the T frame [m]
  max_foot_rotation: 0.1           # |Delta c_x|, |Delta c_y| [rad]
  max_foot_height: 0.03            # |Delta z| [m]
  max_com_offset: 0.1              # |Delta x_com|, horizontal [m]

# The node (lola_local_stabilizer_ik).
time_mode: realtime         # realtime | lockstep (--lockstep): reader QoS, DESIGN.md section 4
resync_gap_s: 0.02          # a sensor tick this long after the last command: resynchronize [s]
modification_period_s: 0.02 # control/modification at each touchdown and at least this often [s]
sensors_stale_s: 0.1        # no sensors for this long: health STALE [s]
estimate_stale_s: 0.005     # observer estimate at most this far behind the sensors: used instead of phi_m [s]
stabilizer_period_ticks: 20  # lockstep: the mpc_stabilizer's period_ticks (a command on its apply ticks waits for its output) [ticks]
stabilizer_delay_ticks: 4    # lockstep: the mpc_stabilizer's apply_delay_ticks [ticks]
lockstep_wait_s: 3.0         # lockstep: the longest wait for a stabilizer output or estimate [s] (> the mpc_stabilizer's 2 s, < the sim's lockstep_timeout_s 5 s)
