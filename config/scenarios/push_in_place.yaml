# The paper's Fig. 4 experiment: stepping in place, a 0.2 s push at the upper body in x, later
# one in y. Run it with each stabilizer mode (`deploy/compose run --scenario push_in_place
# --set stabilizer.mode=off|heuristic|mpc`). The pushes start 0.1 step after a liftoff of
# the left foot (ticks 4251 and 9051: the envelope's phase 0.1; the left push comes while the left foot swings). Their size is what the `off`
# mode just survives today (envelope in the README): the predictive stabilizer does not yet
# raise that limit, so the paper's "off falls, mpc does not" is not reproduced (README).
description: "stepping in place, 0.2 s pushes at the torso: 50 N forward, then 40 N to the left"
duration_s: 14.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [50, 0, 0], link: torso, offset_m: [0, 0, 0]}
  - {start_s: 9.131, duration_s: 0.2, force_N: [0, 40, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
