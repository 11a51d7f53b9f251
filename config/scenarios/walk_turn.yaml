# Walking at 0.2 m/s while turning left at 0.3 rad/s for 90 degrees (5.24 s of turning),
# then straight on, then stopping: the final heading must be within 10 degrees of 90.
description: "walk and turn 90 degrees left, then stop"
duration_s: 16.0
seed: 1
gait:
  mode: walk
  step_time_s: 0.8
  velocity: [0.2, 0.0, 0.3]
  changes:
    - {at_s: 5.236, mode: walk, velocity: [0.2, 0.0, 0.0]}
    - {at_s: 9.0, mode: stand}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true, max_inclination_deg: 5.0, final_yaw_deg: 90.0, final_yaw_tolerance_deg: 10.0, max_step_placement_error_m: 0.01}
