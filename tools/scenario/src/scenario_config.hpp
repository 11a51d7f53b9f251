// A scenario file (config/scenarios/*.yaml): what the robot is asked to do, what happens to
// it, and when the run counts as a success. Read by lola_scenario, which plays it on the bus
// and measures it; `deploy/compose run --scenario F` starts the graph around it.
#pragma once

#include <string>
#include <vector>

#include "lola/config/config.hpp"

namespace lola::scenario {

struct FootstepConfig {
  std::string side = "left";               // left | right
  std::vector<double> position{0, 0, 0};   // sole centre at touchdown, world [m]
  double yaw = 0.0;                        // [rad]
  template <class V>
  void visit(V& v) {
    v.choice("side", side, {"left", "right"});
    v.field("position", position, "sole centre, world [m]", config::Range{-100.0, 100.0});
    v.field("yaw", yaw, "[rad]", config::Range{-7.0, 7.0});
  }
};

/// A later user command: from `at_s` on the robot is asked to do this instead.
struct GaitChangeConfig {
  double at_s = 0.0;                       // from the scenario start [s]
  std::string mode = "stand";              // stand | step_in_place | walk
  std::vector<double> velocity{0, 0, 0};   // walk: [vx m/s, vy m/s, yaw rate rad/s]
  template <class V>
  void visit(V& v) {
    v.required("at_s", at_s, "[s]", config::Range{0.0, 3600.0});
    v.choice("mode", mode, {"stand", "step_in_place", "walk"}, "what the user commands then");
    v.field("velocity", velocity, "[vx, vy, yaw_rate]", config::Range{-2.0, 2.0});
  }
};

struct GaitConfig {
  std::string mode = "stand";              // stand | step_in_place | walk | footsteps
  double step_time_s = 0.8;                // [s]
  std::vector<double> velocity{0, 0, 0};   // walk: [vx m/s, vy m/s, yaw rate rad/s]
  std::vector<FootstepConfig> footsteps;   // footsteps mode
  std::vector<GaitChangeConfig> changes;   // later commands, in time order
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {"stand", "step_in_place", "walk", "footsteps"}, "what the user commands");
    v.field("step_time_s", step_time_s, "[s]", config::Range{0.3, 3.0});
    v.field("velocity", velocity, "[vx, vy, yaw_rate]", config::Range{-2.0, 2.0});
    v.list("footsteps", footsteps);
    v.list("changes", changes);
  }
};

struct PushConfig {
  double start_s = 1.0;                    // from the scenario start [s]
  double duration_s = 0.1;                 // [s]
  std::vector<double> force_N{0, 0, 0};    // world frame [N]
  std::string link = "torso";              // URDF link the force acts on
  std::vector<double> offset_m{0, 0, 0};   // application point in the link frame [m]
  template <class V>
  void visit(V& v) {
    v.required("start_s", start_s, "[s]", config::Range{0.0, 3600.0});
    v.field("duration_s", duration_s, "[s]", config::Range{0.001, 10.0});
    v.required("force_N", force_N, "world frame [N]", config::Range{-5000.0, 5000.0});
    v.field("link", link, "URDF link");
    v.field("offset_m", offset_m, "link frame [m]", config::Range{-2.0, 2.0});
  }
};

struct TerrainConfig {
  std::string kind = "flat";               // flat | step | soft
  double step_distance_m = 0.6;            // step: x of the edge [m]
  double step_height_m = 0.0;              // step: + up / - down [m]
  double soft_begin_m = 0.3;               // soft: patch from x [m]
  double soft_end_m = 1.5;                 // soft: patch to x [m]
  double soft_stiffness_scale = 0.2;       // soft: stiffness factor on the patch [-]
  template <class V>
  void visit(V& v) {
    v.choice("kind", kind, {"flat", "step", "soft"});
    v.field("step_distance_m", step_distance_m, "[m]", config::Range{0.05, 20.0});
    v.field("step_height_m", step_height_m, "[m]", config::Range{-0.3, 0.3});
    v.field("soft_begin_m", soft_begin_m, "[m]", config::Range{-20.0, 20.0});
    v.field("soft_end_m", soft_end_m, "[m]", config::Range{-20.0, 20.0});
    v.field("soft_stiffness_scale", soft_stiffness_scale, "[-]", config::Range{0.01, 1.0});
  }
};

struct StabilizerConfig {
  std::string mode = "off";                // off | heuristic | mpc
  double horizon_s = 0.8;                  // MPC horizon [s]
  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, {"off", "heuristic", "mpc"});
    v.field("horizon_s", horizon_s, "[s]", config::Range{0.1, 3.0});
  }
};

/// Pass criteria; the exit code of the run is 0 iff all hold.
struct SuccessConfig {
  bool no_fall = true;                      // the robot must not fall
  double max_inclination_deg = 90.0;        // |true inclination| about x and y stays below [deg]
  double min_distance_m = 0.0;              // CoM travels at least this far in the plane [m]
  double final_yaw_deg = 0.0;               // the upper body's heading at the end [deg] ...
  double final_yaw_tolerance_deg = 180.0;   // ... within this (180: not checked) [deg]
  // Each planned touchdown: |actual - planned sole centre| in the plane below this [m].
  double max_foot_placement_error_m = 1.0;
  // Each step from the second touchdown on: |step taken - step planned| below this [m]
  // (planned_touchdowns.hpp: free of the leg odometry's drift).
  double max_step_placement_error_m = 1.0;
  template <class V>
  void visit(V& v) {
    v.field("no_fall", no_fall);
    v.field("max_inclination_deg", max_inclination_deg, "[deg]", config::Range{0.1, 180.0});
    v.field("min_distance_m", min_distance_m, "[m]", config::Range{0.0, 1000.0});
    v.field("final_yaw_deg", final_yaw_deg, "[deg]", config::Range{-3600.0, 3600.0});
    v.field("final_yaw_tolerance_deg", final_yaw_tolerance_deg, "[deg]", config::Range{0.0, 180.0});
    v.field("max_foot_placement_error_m", max_foot_placement_error_m, "[m]",
            config::Range{0.0, 10.0});
    v.field("max_step_placement_error_m", max_step_placement_error_m, "[m]",
            config::Range{0.0, 10.0});
  }
};

struct ScenarioConfig {
  std::string description;
  double duration_s = 5.0;                 // sim time from the scenario start [s]
  uint64_t seed = 1;                       // sensor noise seed of the simulator
  GaitConfig gait;
  std::vector<PushConfig> pushes;
  TerrainConfig terrain;
  StabilizerConfig stabilizer;
  SuccessConfig success;
  template <class V>
  void visit(V& v) {
    v.field("description", description);
    v.required("duration_s", duration_s, "[s]", config::Range{0.01, 3600.0});
    v.field("seed", seed);
    v.section("gait", gait);
    v.list("pushes", pushes);
    v.section("terrain", terrain);
    v.section("stabilizer", stabilizer);
    v.section("success", success);
  }
};

}  // namespace lola::scenario
