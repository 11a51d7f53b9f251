# The paper's Fig. 7 (issue "Predictive stabilization"): one push, three MPC horizons
# (`stabilizer.horizon_s` 0.72, 0.8, 0.96). Stepping in place, 90 N forward for 0.2 s at the
# torso, 0.1 step after a liftoff of the left foot (t = 4.331 s). The max inclination in the
# pushed direction: 8.50 / 8.19 / 7.81 deg in lola_closed_loop (ctest mpc.fig7_horizon_ordering):
# the longer horizon does better, as in the paper. On the bus graph (`deploy/compose run
# --scenario fig7_push --set stabilizer.horizon_s=0.72` ...; tools/plot_horizon.py plots them)
# 8.15 / 7.97 / 8.16 deg: not ordered since the model's arithmetic changed (before 8.11 / 7.95 /
# 7.93). Other pushes do not all keep this order (README Numbers).
description: "Fig. 7: stepping in place, one 0.2 s push at the torso, 90 N forward"
duration_s: 8.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [90, 0, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
