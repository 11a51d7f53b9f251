# Pushes the predictive stabilizer's model is identified and validated on
# (`lola_closed_loop --scenario config/scenarios/identify_model.yaml --no-observer --identify F | --validate`):
# stepping in place with local stabilization only, four 0.2 s pushes at the upper body that
# the robot recovers from without the predictive stabilizer (forward, backward, left, right).
description: "identification pushes: 8 N s forward, backward, left, right while stepping in place"
duration_s: 16.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
pushes:
  - {start_s: 4.1, duration_s: 0.2, force_N: [40, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 6.5, duration_s: 0.2, force_N: [-40, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 8.9, duration_s: 0.2, force_N: [0, 40, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 11.3, duration_s: 0.2, force_N: [0, -40, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true}
