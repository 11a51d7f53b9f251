// Parameters of the walking pattern planner (config/planner.yaml, section `planner`), with
// LOLA-like defaults. Durations are rounded to the 1 ms device tick when the planner starts
// (every phase boundary of a plan is a tick), lengths in the world frame or in the stance
// foot's frame where said.
#pragma once

#include "lola/config/config.hpp"

namespace lola::planner {

/// When the feet move: one step = double support (both feet down, the ZMP moves to the next
/// stance foot) then single support (the swing foot in the air).
struct TimingConfig {
  double step_time_s = 0.8;           // touchdown to touchdown [s]
  double double_support_ratio = 0.2;  // share of the step time in double support [-]
  double start_weight_shift_s = 0.8;  // from standing: double support before the first liftoff [s]
  double final_shift_s = 0.8;         // stopping: last touchdown until the CoM rests centred [s]
  double final_hold_s = 0.2;          // at rest at the end of a plan, before it ends [s]
  template <class V>
  void visit(V& v) {
    v.field("step_time_s", step_time_s, "touchdown to touchdown [s]", config::Range{0.3, 3.0});
    v.field("double_support_ratio", double_support_ratio, "share of the step time [-]",
            config::Range{0.05, 0.6});
    v.field("start_weight_shift_s", start_weight_shift_s,
            "double support before the first liftoff from standing [s]", config::Range{0.3, 5.0});
    v.field("final_shift_s", final_shift_s, "last touchdown to the CoM at rest [s]",
            config::Range{0.3, 5.0});
    v.field("final_hold_s", final_hold_s, "at rest before the plan ends [s]",
            config::Range{0.01, 5.0});
  }
};

/// Swing foot: quintics in x, y, yaw; height up and down as two quintics.
struct SwingConfig {
  double step_height_m = 0.05;  // apex of the sole above the higher of liftoff and touchdown [m]
  template <class V>
  void visit(V& v) {
    v.field("step_height_m", step_height_m, "sole apex above the higher end [m]",
            config::Range{0.005, 0.3});
  }
};

/// Where a foot may land, in the frame of the stance foot (x forward, y towards the swing
/// side), and how fast a velocity command may ask to go.
struct StepLimitsConfig {
  double lateral_distance_m = 0.18;      // sole centres side by side, walking and standing [m]
  double min_lateral_distance_m = 0.14;  // never closer sideways: the feet never cross [m]
  double max_lateral_distance_m = 0.32;  // [m]
  double max_step_forward_m = 0.45;      // [m]
  double max_step_backward_m = 0.20;     // [m]
  double max_yaw_out_rad = 0.40;         // swing foot's toe turned away from the stance foot [rad]
  double max_yaw_in_rad = 0.20;          // toe turned towards it [rad]
  double foot_clearance_m = 0.01;        // gap kept between the soles when a foot is turned [m]
  double max_forward_velocity = 0.6;     // velocity command bounds [m/s]
  double max_backward_velocity = 0.2;    // [m/s]
  double max_lateral_velocity = 0.1;     // [m/s]
  double max_yaw_rate = 0.35;            // [rad/s]
  template <class V>
  void visit(V& v) {
    v.field("lateral_distance_m", lateral_distance_m, "sole centres side by side [m]",
            config::Range{0.08, 0.5});
    v.field("min_lateral_distance_m", min_lateral_distance_m, "[m]", config::Range{0.05, 0.5});
    v.field("max_lateral_distance_m", max_lateral_distance_m, "[m]", config::Range{0.1, 0.8});
    v.field("max_step_forward_m", max_step_forward_m, "[m]", config::Range{0.0, 1.0});
    v.field("max_step_backward_m", max_step_backward_m, "[m]", config::Range{0.0, 1.0});
    v.field("max_yaw_out_rad", max_yaw_out_rad, "[rad]", config::Range{0.0, 1.0});
    v.field("max_yaw_in_rad", max_yaw_in_rad, "[rad]", config::Range{0.0, 1.0});
    v.field("foot_clearance_m", foot_clearance_m, "[m]", config::Range{0.0, 0.1});
    v.field("max_forward_velocity", max_forward_velocity, "[m/s]", config::Range{0.0, 1.5});
    v.field("max_backward_velocity", max_backward_velocity, "[m/s]", config::Range{0.0, 1.0});
    v.field("max_lateral_velocity", max_lateral_velocity, "[m/s]", config::Range{0.0, 0.5});
    v.field("max_yaw_rate", max_yaw_rate, "[rad/s]", config::Range{0.0, 1.5});
  }
};

/// The CoM from the linear inverted pendulum (LIPM) and the ZMP it implies.
struct LipmConfig {
  double com_height_m = 0.0;         // LIPM CoM height over the ground [m]; 0: the robot's
                                     // nominal posture's (lola_model, 0.935 m for LOLA)
  double gravity = 9.81;             // [m/s^2]
  double max_piece_s = 0.2;          // longest CoM polynomial piece [s]
  double dcm_adjust_s = 0.8;         // window of the ZMP adjustment that absorbs a re-plan's
                                     // change of the divergent component of motion [s]
  double zmp_margin_m = 0.015;       // the ZMP keeps this distance inside the support polygon [m]
  double zmp_check_period_s = 0.01;  // the planner samples its own plan this often [s]
  template <class V>
  void visit(V& v) {
    v.field("com_height_m", com_height_m, "[m], 0: the nominal posture's", config::Range{0.0, 2.0});
    v.field("gravity", gravity, "[m/s^2]", config::Range{1.0, 20.0});
    v.field("max_piece_s", max_piece_s, "longest CoM piece [s]", config::Range{0.02, 1.0});
    v.field("dcm_adjust_s", dcm_adjust_s, "[s]", config::Range{0.1, 3.0});
    v.field("zmp_margin_m", zmp_margin_m, "[m]", config::Range{0.0, 0.05});
    v.field("zmp_check_period_s", zmp_check_period_s, "[s]", config::Range{0.001, 0.1});
  }
};

/// How a new plan joins the one being executed.
struct ReplanConfig {
  double min_change_lead_s = 0.1;       // a step lifting off sooner than this after the re-plan
                                        // time is kept as planned [s]
  int max_extra_kept_steps = 2;         // more planned steps kept when an earlier change would
                                        // push the ZMP out of the support polygon
  int horizon_steps = 6;                // walking: steps planned ahead (then a provisional stop)
  double reanchor_threshold_m = 0.002;  // touchdown error that re-anchors the steps [m]
  double reanchor_yaw_threshold_rad = 0.005;  // [rad]
  double min_retarget_s = 0.15;  // a swing in the air is re-aimed only if this much is left [s]
  double blend_s = 0.2;  // a re-plan's ZMP and body yaw join their new reference within this [s]
  template <class V>
  void visit(V& v) {
    v.field("min_change_lead_s", min_change_lead_s, "[s]", config::Range{0.0, 2.0});
    v.field("max_extra_kept_steps", max_extra_kept_steps, "[-]", config::Range{0, 6});
    v.field("horizon_steps", horizon_steps, "[-]", config::Range{2, 20});
    v.field("reanchor_threshold_m", reanchor_threshold_m, "[m]", config::Range{0.0, 0.5});
    v.field("reanchor_yaw_threshold_rad", reanchor_yaw_threshold_rad, "[rad]",
            config::Range{0.0, 1.0});
    v.field("min_retarget_s", min_retarget_s, "[s]", config::Range{0.0, 1.0});
    v.field("blend_s", blend_s, "[s]", config::Range{0.02, 1.0});
  }
};

struct PlannerConfig {
  TimingConfig timing;
  SwingConfig swing;
  StepLimitsConfig limits;
  LipmConfig lipm;
  ReplanConfig replan;
  template <class V>
  void visit(V& v) {
    v.section("timing", timing, "step timing");
    v.section("swing", swing, "swing foot");
    v.section("limits", limits, "footstep and velocity limits");
    v.section("lipm", lipm, "CoM from the LIPM");
    v.section("replan", replan, "re-planning");
  }
};

}  // namespace lola::planner
