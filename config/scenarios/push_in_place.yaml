# The paper's Fig. 4 experiment: stepping in place, a 0.2 s push at the upper body in x, later
# one in y. Run it with each stabilizer mode (`deploy/compose run --scenario push_in_place
# --set stabilizer.mode=off|heuristic|mpc`; `deploy/compose demo` runs off and mpc and
# compares them). The pushes start 0.1 step after a liftoff of the left foot (ticks 4331 and
# 9131: the envelope's phase 0.1; the left push comes while the left foot swings). Both are
# beyond what `off` survives (the README's closed-loop envelope: 0 deg 11.7 N s = 58 N, 90 deg
# 11.1 N s = 55 N) and within what `mpc` survives (19.5 N s = 97 N, 16.7 N s = 83 N): 80 N is
# about the midpoint forward, 60 N is nearer off's limit sideways. With `off` the robot falls
# at the first push, with `mpc` it recovers from both (ctest mpc.fig4_push_recovery).
description: "stepping in place, 0.2 s pushes at the torso: 80 N forward, then 60 N to the left"
duration_s: 14.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [80, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 9.131, duration_s: 0.2, force_N: [0, 60, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
