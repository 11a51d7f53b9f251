# Walking forward at 0.3 m/s on flat ground for 5 m and more (0.8 s steps, 0.24 m long),
# local stabilization only.
description: "walk forward at 0.3 m/s, at least 5 m"
duration_s: 20.0
seed: 1
gait: {mode: walk, step_time_s: 0.8, velocity: [0.3, 0.0, 0.0]}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true, max_inclination_deg: 5.0, min_distance_m: 5.0, max_step_placement_error_m: 0.01}
