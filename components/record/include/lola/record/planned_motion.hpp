// The plan's part of a recorder row: w_id evaluated at the row's device tick, from the plan
// revision a controller would follow at that tick (pattern::PlanFollower). No DDS.
#pragma once

#include <cstdint>

#include "lola/pattern/plan_follower.hpp"
#include "lola/pattern/walking_pattern.hpp"
#include "lola/record/record_row.hpp"

namespace lola::record {

/// Switches `plans` to the revision in force at `tick` and writes w_id(tick) into `out`
/// (planned CoM, sole centres and contacts, world frame); out = PlanPart{} (revision
/// kNoSample) while there is no plan. `scratch` is reused (no allocation).
void planned_at(pattern::PlanFollower& plans, uint64_t tick, pattern::PatternSample& scratch,
                PlanPart& out);

/// w_id `sample` of the plan `revision` as a PlanPart.
void to_plan_part(const pattern::PatternSample& sample, uint32_t revision, PlanPart& out);

}  // namespace lola::record
