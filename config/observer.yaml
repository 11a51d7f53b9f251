# lola_observer parameters (components/observer): the EKF per direction on the prediction
# model (lola::observer::ObserverConfig, at the top level) and the node's own keys (below).
# Loaded with lola_config: an unknown key, a wrong type or a value out of range is refused
# with file, line and key. SI units. components/observer/README.md has the equations.

tick_s: 0.001                     # sensor tick = EKF step h [s]

# body_mass, foot_mass and body_inertia of both directions from the robot model
# (config/robot, nominal posture): m_f = the mass below each foot's force/torque sensor
# (foot + toe, 1.6 kg), m_b = M - 2 m_f, Theta = the rest's inertia about its CoM
# (robot_parameters.hpp). false: the values below are used.
mass_properties_from_robot: true

# The prediction model per direction (lola_mpc ModelParameters): the MPC's, the identified
# contact and stabilization figures of config/mpc_stabilizer.yaml's sagittal / lateral
# sections, so that the estimate is a state of the model the MPC starts from (test
# ObserverConfig.ItsModelIsTheMpcStabilizers; copy them here after an --identify). The
# physical figures (k_c 3e5 N/m per foot, the local stabilizer's K_p 825) put z at -1..-2 mm,
# where the MPC's model is at rest at -34 mm (sagittal, k_c 8350): every solve started far
# from its equilibrium, and laterally z reached +31 mm after a push (components/observer/README.md,
# "One model for the observer and the MPC").
model:
  sagittal:                       # x: along the heading
    body_mass: 56.8               # m_b [kg] (replaced from the robot, see above)
    foot_mass: 1.6                # m_f per foot [kg] (replaced)
    body_inertia: 6.0             # Theta [kg m^2] (replaced)
    contact_stiffness: 8349.89    # k_c per foot [N/m] (identified: an effective value of the robot with its local stabilization)
    contact_damping: 13290.29     # d_c per foot [N s/m]
    contact_rest_length: 0.0      # z_0 [m]
    stabilization_kp: 1118.51     # K_p of T_s [N m/rad]
    stabilization_kd: 242.25      # K_d of T_s [N m s/rad]
    stabilization_lever: 0.06067  # d_edge [m] (half the sole's length: 0.11)
    gravity: 9.81                 # [m/s^2]
  lateral:                        # y: to the left of the heading
    body_mass: 56.8
    foot_mass: 1.6
    body_inertia: 6.0
    contact_stiffness: 25472.44
    contact_damping: 1386.83
    contact_rest_length: 0.0
    stabilization_kp: 530.08
    stabilization_kd: 1644.15
    stabilization_lever: 0.05     # half the sole's width (0.10 m)
    gravity: 9.81

filter:
  process_noise:                  # random-walk densities, Q = sigma^2 h per step
    z: 1.0e-4                     # [m/sqrt(s)]
    phi: 1.0e-4                   # [rad/sqrt(s)]: how fast phi_m corrects the integrated rate (~0.3 s)
    zdot: 0.05                    # [m/s/sqrt(s)]: the model's zddot error
    phidot: 0.2                   # [rad/s/sqrt(s)]: the model's phiddot error beyond d
    disturbance: 300.0            # [N m/sqrt(s)]: how fast d follows a push
  measurement_noise:              # standard deviations per sample
    inclination: 1.0e-3           # phi_m [rad]: config/robot IMU orientation_std
    rate: 1.0e-3                  # phidot_m [rad/s]: angular_velocity_std
    force: 10.0                   # sum of the sole forces [N]: 2 x 0.5 N noise, 1 N bias each, and the model's error
  initial_std:                    # the state's standard deviations at (re)initialization
    z: 2.0e-3                     # [m]
    phi: 1.0e-3                   # [rad]
    zdot: 0.02                    # [m/s]
    phidot: 1.0e-3                # [rad/s]
    disturbance: 20.0             # [N m]
  settle_s: 0.05                  # estimates invalid for this long after an initialization [s]

max_gap_ticks: 20                 # more ticks missing between samples: restart, do not predict across

# The node.
time_mode: realtime               # realtime (newest sensors) | lockstep (every sample, reliable)
sensors_stale_s: 0.1              # no sensors for this long: health STALE [s]
