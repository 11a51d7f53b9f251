# lola_sim parameters (simulator/). Every key is optional; absent keys keep the defaults of
# simulator/include/lola/sim/robot_simulation.hpp and simulator/src/sim_node_config.hpp.
# The robot itself (URDF, drives, contacts, sensor noise) is config/robot/.
physics:
  tick_s: 0.001           # device tick = control period [s]
  seed: 1                 # sensor noise seed (same seed + lockstep = identical device/state)
  sensor_noise: true      # noise and bias of config/robot/lola.yaml on the readings
  terrain:
    type: flat            # flat | step | soft
device:
  time_mode: realtime     # realtime (1 kHz wall clock) | lockstep (deterministic)
  lockstep_timeout_s: 0.5 # lockstep: advance after this long without a command [s]
  publish_truth: true     # sim/truth for tests and metrics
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
