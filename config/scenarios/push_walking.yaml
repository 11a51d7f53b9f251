# push_in_place while walking (issue "Predictive stabilization"): forward at 0.3 m/s, a 0.2 s
# push at the torso forward, later one to the left, each 0.1 step after a liftoff of the left
# foot (the envelope's phase 0.1; ticks 4331 and 9131). The forward push, 40 N = 8 N s, is
# about the midpoint between the walking envelopes of `off` and `mpc` at 0 deg (README,
# closed loop: 6.7 vs 9.1 N s). Walking, the two are the same at 90 deg (7.4 N s: a lateral
# push does not lean the robot past the engage bound before its step lands), so the lateral
# push, 36 N = 7.2 N s, is just below both: off would survive it, but off and the heuristic
# fall after the first push (6.9-7.1 s and 6.2-6.3 s on seeds 1-3) and mpc survives both.
# `deploy/compose run --scenario push_walking --set stabilizer.mode=off|heuristic|mpc`.
description: "walk forward at 0.3 m/s, 0.2 s pushes at the torso: 40 N forward, then 36 N to the left"
duration_s: 14.0
seed: 1
gait: {mode: walk, step_time_s: 0.8, velocity: [0.3, 0.0, 0.0]}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [40, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 9.131, duration_s: 0.2, force_N: [0, 36, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
