# push_in_place while walking (issue "Predictive stabilization"): forward at 0.3 m/s, a 0.2 s
# push at the torso forward, later one to the left, each 0.1 step after a liftoff of the left
# foot (the envelope's phase 0.1; ticks 4331 and 9131). Their size is between the walking
# envelopes of `off` and `mpc` (README: 0 deg 7.3 N s = 36 N vs 11.5 N s = 58 N; 90 deg 8.0 N s
# = 40 N vs 13.0 N s = 65 N): `deploy/compose run --scenario push_walking --set
# stabilizer.mode=off|heuristic|mpc`.
description: "walk forward at 0.3 m/s, 0.2 s pushes at the torso: 48 N forward, then 52 N to the left"
duration_s: 14.0
seed: 1
gait: {mode: walk, step_time_s: 0.8, velocity: [0.3, 0.0, 0.0]}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [48, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 9.131, duration_s: 0.2, force_N: [0, 52, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
