// Patterns for the lola_pattern tests: random polynomial pieces and a two-step schedule.
#pragma once

#include <random>

#include "lola/pattern/walking_pattern.hpp"

namespace lola::pattern::test {

/// Every channel: `pieces` contiguous random quintics from t = -0.3 s, durations in
/// [0.1, 0.5] s; footsteps: left in the air [0.5, 1.1) s, right in [1.3, 1.9) s.
inline WalkingPattern random_pattern(unsigned seed, int pieces = 5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coefficient(-1.0, 1.0);
  std::uniform_real_distribution<double> duration(0.1, 0.5);
  std::array<std::vector<Segment>, kChannelCount> channels;
  for (int c = 0; c < kChannelCount; ++c) {
    double t = -0.3;
    for (int i = 0; i < pieces; ++i) {
      Segment s;
      s.t_begin_s = t;
      s.duration_s = duration(rng);
      for (double& k : s.coefficients)
        k = coefficient(rng);
      channels[c].push_back(s);
      t = s.t_end_s();
    }
  }
  WalkingPattern p;
  p.set_segments(channels);
  p.revision = 7;
  p.start_tick = 12000;
  p.tick = 11800;
  p.stamp_ns = 11800000000;
  p.command_sequence = 3;
  p.step_time_s = 0.8;
  p.double_support_ratio = 0.2;
  p.com_height_m = 0.93;
  Footstep left;
  left.index = 4;
  left.side = Foot::kLeft;
  left.position = {0.3, 0.09, 0.0};
  left.yaw = 0.1;
  left.t_liftoff_s = 0.5;
  left.t_touchdown_s = 1.1;
  Footstep right = left;
  right.index = 5;
  right.side = Foot::kRight;
  right.position = {0.6, -0.09, 0.0};
  right.t_liftoff_s = 1.3;
  right.t_touchdown_s = 1.9;
  p.footsteps = {left, right};
  return p;
}

}  // namespace lola::pattern::test
