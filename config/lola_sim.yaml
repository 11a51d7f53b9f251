# lola_sim parameters (simulator/): the physics (lola::sim::SimulationConfig,
# simulator/include/lola/sim/robot_simulation.hpp) and the device on the bus
# (simulator/src/sim_node_config.hpp). Every key is listed with its default (a unit test checks
# the physics section against SimulationConfig{}). The robot itself (URDF, drives, sole contact,
# sensor noise) is config/robot/. SI units; simulator/README.md explains the physics and
# measures what is claimed here.
physics:
  tick_s: 0.001            # device tick = control period [s]

  # Bullet steps per tick, each also a fresh evaluation of the drives' PD law, the sole
  # contacts and the pushes (explicit in time), here h = 0.25 ms.
  # Why 4: the explicit PD is stable for h below about 0.6 ms on this robot, a limit set by the
  # hip drives' damping (kd = 380 N m s/rad: explicit damping needs h < 2 I / kd; halving the
  # hip kd moves the limit to 0.75 ms, halving any kp changes nothing; the stiffness is far
  # from its limit, max w_n h = 415 rad/s * 0.25 ms = 0.10). One substep (h = 1 ms) is
  # unstable (tests/unit/sim: Drives.WithOneSubstepPerTickTheSameRobotIsUnstable); two
  # (0.5 ms) are stable with a margin of only 1.2; four give 2.4, which covers postures and
  # contacts where a link's effective inertia is smaller than in the nominal stance.
  # Cost: 50 us per tick (tests/bench).
  physics_substeps: 4

  gravity: 9.81            # [m/s^2] along -z; 0 for the momentum tests
  seed: 1                  # sensor noise seed: the same seed and inputs give the same readings
  sensor_noise: true       # false: the readings are the physics, without noise and bias

  # Joint Coulomb friction = coulomb * tanh(qdot / this): the drives' static friction smoothed
  # below this speed so that a joint at rest does not chatter between +-coulomb from one
  # substep to the next. Its slope coulomb / this (6 N m s/rad at the toes) stays well inside
  # the explicit step's stability (slope * h / inertia = 0.35 at the toes).
  coulomb_smoothing_velocity: 0.05   # [rad/s]

  terrain:                 # the robot stands at the origin, facing +x
    type: flat             # flat | step | soft
    step_distance: 0.6     # step: x of the edge [m] (the toes are at 0.11 m)
    step_height: 0.0       # step: height beyond the edge, + up / - down [m]
    soft_begin: 0.3        # soft: the patch spans x in [soft_begin, soft_end] [m]
    soft_end: 1.5
    soft_stiffness_scale: 0.2   # soft: factor on the sole stiffness and damping there [-]

  fall:                    # TruthState::fallen (besides any non-foot contact)
    height_ratio: 0.6      # upper body below 60% of its nominal height above the ground [-]
    inclination_limit: 0.6109   # |inclination| about x or y beyond 35 deg [rad]
device:
  time_mode: realtime     # realtime (1 kHz wall clock) | lockstep (deterministic)
  lockstep_timeout_s: 5.0 # lockstep: advance after this long without a command [s] (> local_stabilizer_ik's 3 s wait)
  publish_truth: true     # sim/truth for tests and metrics
  start_paused: false     # hold tick 0 until a sim/control RUN (compose run sets it)
  max_push_force: 5000    # larger pushes are rejected [N]
  max_push_duration_s: 10 # longer pushes are rejected [s]
  commands:               # device/command checks (components/device)
    position_margin: 0.05 # clamp up to this far outside a joint's range, reject beyond [rad]
    velocity_factor: 1.5  # reject above this x the speed limit, clamp below
    max_age_ticks: 20     # reject commands older than this [ticks]
    max_lead_ticks: 2     # reject commands this far ahead [ticks]
  watchdog:               # after the first command: no command -> hold, then damp
    hold_after_s: 0.02
    damp_after_s: 0.5
