// lola_planner on the bus (DESIGN.md sections 2-4).
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/user/command          UserCommand           KEEP_ALL, TRANSIENT_LOCAL; each
//                                                             sequence_number answered once
//   in   rt/lola/control/modification  ExecutedModification  latched; touchdowns re-anchor
//   in   tick_topic (rt/lola/sensors | rt/lola/device/state)  newest sample: the device tick
//   out  rt/lola/plan                  WalkingPlan           RELIABLE, TRANSIENT_LOCAL, on change
//   out  rt/lola/health                Health                ~10 Hz, counters
//
// Time: a command stamped with tick k takes effect at k + replan_lead_s (or, arriving late,
// replan_lead_s after the tick it arrived at); a walking plan is extended at each liftoff and
// published replan_lead_s before it. READY once the first tick is known and the first plan
// (standing at the nominal stance, or the answer to the commands already there) is out.
// A restarted planner whose consumers follow an earlier planner's plan (the modification
// reports a plan revision) replays the commands and the latest touchdown at their ticks and
// publishes the rebuilt plan as a new revision from now on.
#pragma once

#include "lola/bus/node.hpp"
#include "lola/model/robot_description.hpp"
#include "planner_node_config.hpp"

namespace lola::planner {

/// Runs the planner on the bus until shutdown; returns the process exit code.
int run_planner_node(bus::NodeContext& ctx, const model::Robot& robot,
                     const PlannerNodeConfig& config);

}  // namespace lola::planner
