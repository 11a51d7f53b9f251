# lola_planner: the walking pattern planner (components/planner/README.md). Every key is
# optional: an absent key keeps the default written here. SI units; lengths in the stance
# foot's frame where said (x forward, y towards the swing foot's side).

planner:
  timing:
    step_time_s: 0.8            # touchdown to touchdown [s]
    double_support_ratio: 0.2   # share of the step time with both feet down [-]
    start_weight_shift_s: 0.8   # from standing: double support before the first liftoff [s]
    final_shift_s: 0.8          # stopping: last touchdown until the CoM rests centred [s]
    final_hold_s: 0.2           # at rest at the end of a plan [s]
  swing:
    step_height_m: 0.05         # sole apex above the higher of liftoff and touchdown [m]
  limits:
    lateral_distance_m: 0.18      # sole centres side by side, walking and standing [m]
    min_lateral_distance_m: 0.14  # never closer sideways: the feet never cross [m]
    max_lateral_distance_m: 0.32  # [m]
    max_step_forward_m: 0.45      # [m]
    max_step_backward_m: 0.20     # [m]
    max_yaw_out_rad: 0.40         # swing toe turned away from the stance foot [rad]
    max_yaw_in_rad: 0.20          # swing toe turned towards it [rad]
    foot_clearance_m: 0.01        # gap kept between the soles when a foot is turned [m]
    max_forward_velocity: 0.6     # velocity command bounds [m/s]
    max_backward_velocity: 0.2    # [m/s]
    max_lateral_velocity: 0.1     # [m/s]
    max_yaw_rate: 0.35            # [rad/s]
  lipm:
    com_height_m: 0.0           # LIPM CoM height [m]; 0: the nominal posture's (0.935 m)
    gravity: 9.81               # [m/s^2]
    max_piece_s: 0.2            # longest CoM polynomial piece [s]
    dcm_adjust_s: 0.8           # window of the ZMP adjustment joining a re-plan's DCM [s]
    zmp_margin_m: 0.015         # a plan keeps its ZMP this far inside the support polygon [m]
    zmp_check_period_s: 0.01    # the planner samples its own plan this often [s]
  replan:
    min_change_lead_s: 0.1      # a step lifting off sooner after a re-plan is kept [s]
    max_extra_kept_steps: 2     # more planned steps kept when a change would come too early
    horizon_steps: 6            # walking: steps planned ahead, then a provisional stop
    reanchor_threshold_m: 0.002       # touchdown error that re-anchors the steps [m]
    reanchor_yaw_threshold_rad: 0.005  # [rad]
    min_retarget_s: 0.15        # a swing in the air is re-aimed only with this much left [s]
    blend_s: 0.2                # a re-plan's ZMP and body yaw join their new reference [s]

tick_topic: rt/lola/sensors     # device tick source: rt/lola/sensors or rt/lola/device/state
replan_lead_s: 0.25             # commands take effect this long after their tick [s]
min_lead_s: 0.02                # a late command takes effect replan_lead_s after arrival [s]
startup_settle_s: 0.5           # wall time to collect the latched inputs at start-up [s]
tick_timeout_s: 1.0             # no tick for this long: health STALE [s]
