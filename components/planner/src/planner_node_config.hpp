// Parameters of the lola_planner process (config/planner.yaml): the algorithm's and how the
// node ties plans to device ticks.
#pragma once

#include <string>

#include "lola/config/config.hpp"
#include "lola/planner/planner_config.hpp"

namespace lola::planner {

struct PlannerNodeConfig {
  PlannerConfig planner;
  // Where the current device tick comes from: the hal's sensors, or the device itself (when
  // no hal runs). Only the tick and its stamp are read.
  std::string tick_topic = "rt/lola/sensors";
  double replan_lead_s = 0.25;    // a command takes effect this long after its tick; an extension
                                  // is published this long before it starts [s]
  double min_lead_s = 0.02;       // a later command takes effect replan_lead_s after it arrived [s]
  double startup_settle_s = 0.5;  // after the first tick: wall time for the latched inputs [s]
  double tick_timeout_s = 1.0;    // no tick for this long: health STALE [s]
  template <class V>
  void visit(V& v) {
    v.section("planner", planner, "the pattern generation");
    v.choice("tick_topic", tick_topic, {"rt/lola/sensors", "rt/lola/device/state"},
             "source of the current device tick");
    v.field("replan_lead_s", replan_lead_s, "[s]", config::Range{0.01, 5.0});
    v.field("min_lead_s", min_lead_s, "[s]", config::Range{0.0, 1.0});
    v.field("startup_settle_s", startup_settle_s, "[s]", config::Range{0.0, 10.0});
    v.field("tick_timeout_s", tick_timeout_s, "[s]", config::Range{0.01, 60.0});
  }
};

}  // namespace lola::planner
