// planned_at(): w_id at a device tick into the recorder's PlanPart.
#include "lola/record/planned_motion.hpp"

namespace lola::record {

void to_plan_part(const pattern::PatternSample& sample, uint32_t revision, PlanPart& out) {
  out.revision = revision;
  for (int i = 0; i < 3; ++i)
    out.com_position[i] = sample.com_position[i];
  for (int f = 0; f < 2; ++f) {
    for (int i = 0; i < 3; ++i)
      out.sole_position[f][i] = sample.feet[f].position[i];
    out.stance[f] = sample.feet[f].contact == pattern::Contact::kStance;
  }
}

void planned_at(pattern::PlanFollower& plans, uint64_t tick, pattern::PatternSample& scratch,
                PlanPart& out) {
  plans.advance(tick);
  if (!plans.has_plan()) {
    out = PlanPart{};
    return;
  }
  const pattern::WalkingPattern& plan = plans.active();
  plan.evaluate(plan.time_of(tick), scratch);
  to_plan_part(scratch, plan.revision, out);
}

}  // namespace lola::record
