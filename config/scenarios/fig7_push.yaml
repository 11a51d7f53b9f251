# The paper's Fig. 7 (issue "Predictive stabilization"): one push, three MPC horizons
# (`stabilizer.horizon_s` 0.72, 0.8, 0.96). Stepping in place, 105 N forward for 0.2 s at the
# torso, 0.1 step after a liftoff of the left foot (t = 4.331 s). The max inclination in the
# pushed direction, the longer horizon doing better as in the paper: in lola_closed_loop
# 12.07 / 9.60 / 9.45 deg (seeds 2, 3: 12.12 / 9.66 / 9.47, 12.17 / 9.67 / 9.44; ctest
# mpc.fig7_horizon_ordering); on the bus graph `deploy/compose run --scenario fig7_push --set
# stabilizer.horizon_s=0.72` ... (tools/plot_horizon.py plots them).
# 105 N since the sagittal step bound is 0.2 m (`max_step_sagittal`, stop 21; 87 N before, 82 N
# before the engagement). Not every push keeps this order: of 70-105 N, on all three seeds
# 70, 100 and 105 N; at 75-95 N the horizons come within 0.6 deg of each other in no fixed
# order (README Numbers).
description: "Fig. 7: stepping in place, one 0.2 s push at the torso, 105 N forward"
duration_s: 8.0
seed: 1
gait: {mode: step_in_place, step_time_s: 0.8}
pushes:
  - {start_s: 4.331, duration_s: 0.2, force_N: [105, 0, 0], link: torso, offset_m: [0, 0, 0]}
terrain: {kind: flat}
stabilizer: {mode: mpc, horizon_s: 0.8}
success: {no_fall: true}
