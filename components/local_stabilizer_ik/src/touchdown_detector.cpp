#include "lola/local_stabilizer_ik/touchdown_detector.hpp"

#include <cmath>

namespace lola::local_stabilizer_ik {

void TouchdownDetector::reset(const TaskTargets& executed) {
  for (int f = 0; f < 2; ++f)
    in_swing_[f] = !executed.contact[f];
}

bool TouchdownDetector::update(const pattern::PatternSample& sample,
                               const pattern::WalkingPattern& plan, const TaskTargets& executed,
                               uint64_t tick) {
  bool touchdown = false;
  for (int f = 0; f < 2; ++f) {
    const bool swing = !executed.contact[f];
    if (swing) {
      if (sample.footstep >= 0 && sample.footstep < static_cast<int>(plan.footsteps.size()))
        swing_step_[f] = plan.footsteps[sample.footstep].index;
    } else if (in_swing_[f]) {
      const FootTarget& foot = executed.feet[f];
      const Eigen::Vector3d x = foot.orientation * Eigen::Vector3d::UnitX();
      last_.side = f;
      last_.step_index = swing_step_[f];
      last_.tick = tick;
      last_.position = foot.position;
      last_.yaw = std::atan2(x.y(), x.x());
      ++count_;
      touchdown = true;
    }
    in_swing_[f] = swing;
  }
  return touchdown;
}

}  // namespace lola::local_stabilizer_ik
