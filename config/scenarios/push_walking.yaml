# push_in_place while walking (issue "Predictive stabilization"): forward at 0.3 m/s, a 0.2 s
# push at the torso forward, later one to the left, each 0.1 step after a liftoff of the left
# foot (the envelope's phase 0.1; ticks 4331 and 9131). Each is the midpoint between the
# walking envelopes of `off` and `mpc` (README, closed loop, u_gate on: 0 deg 7.3 N s = 36.5 N
# vs 7.9 N s = 39.5 N, since 8.5 N s; 90 deg 8.0 N s = 40 N vs 9.3 N s = 46.5 N): `deploy/compose run --scenario
# push_walking --set stabilizer.mode=off|heuristic|mpc`. The margins are thin and the envelope
# runs end 3 s after the push: in the 14 s runs mpc still falls 4-8 s after the first push.
description: "walk forward at 0.3 m/s, 0.2 s pushes at the torso: 38 N forward, then 43 N to the left"
duration_s: 14.0
seed: 1
gait: {mode: walk, step_time_s: 0.8, velocity: [0.3, 0.0, 0.0]}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [38, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 9.131, duration_s: 0.2, force_N: [0, 43, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
