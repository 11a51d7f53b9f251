# Stepping in place for 20 s on flat ground with local stabilization only (no predictive
# stabilizer): the walking pattern the paper's push experiments start from.
description: "step in place for 20 s, 0.8 s steps"
duration_s: 20.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true, max_inclination_deg: 5.0, max_foot_placement_error_m: 0.01, max_step_placement_error_m: 0.01}
