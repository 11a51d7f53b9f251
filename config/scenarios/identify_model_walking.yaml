# The prediction model's pushes while walking (`lola_closed_loop --scenario
# config/scenarios/identify_model_walking.yaml --no-observer --validate | --identify F`): walking
# 0.3 m/s with local stabilization only, four 0.2 s pushes at the upper body the robot
# recovers from without the predictive stabilizer (forward, backward, left, right; smaller
# than identify_model.yaml's: the walking envelope is smaller). The config's model, fitted
# stepping in place, predicts these badly (worst RMS error 4.7 times the excursion, sagittal:
# components/mpc_stabilizer/README.md, "With the stabilizer on and no push").
description: "identification pushes: 3-5 N s forward, backward, left, right while walking 0.3 m/s"
duration_s: 16.0
seed: 1
gait: {mode: walk, step_time_s: 0.8, velocity: [0.3, 0.0, 0.0]}
pushes:
  - {start_s: 4.1, duration_s: 0.2, force_N: [25, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 6.5, duration_s: 0.2, force_N: [-25, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 8.9, duration_s: 0.2, force_N: [0, 25, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 11.3, duration_s: 0.2, force_N: [0, -15, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: off}
success: {no_fall: true}
