#include "lola/pattern/validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "test_patterns.hpp"

namespace lola::pattern {
namespace {

/// The problem found after `change` edits the per-channel pieces and the header of a valid
/// pattern.
std::string problem_after(const std::function<void(std::array<std::vector<Segment>, kChannelCount>&,
                                                   WalkingPattern&)>& change) {
  WalkingPattern p = test::random_pattern(21, 3);
  std::array<std::vector<Segment>, kChannelCount> channels;
  for (const Segment& s : p.segments())
    channels[channel_index(s.channel)].push_back(s);
  change(channels, p);
  p.set_segments(channels);
  return validate(p).problem;
}

TEST(Validation, AValidPatternPasses) {
  EXPECT_TRUE(validate(test::random_pattern(20)).ok());
}

TEST(Validation, NamesTheProblem) {
  using Channels = std::array<std::vector<Segment>, kChannelCount>;
  const double nan = std::nan("");
  struct Case {
    const char* what;
    std::function<void(Channels&, WalkingPattern&)> change;
    const char* expected_start;
  };
  const Case cases[] = {
      {"empty channel", [](Channels& c, WalkingPattern&) { c[9].clear(); },
       "LEFT_FOOT_YAW: no segment"},
      {"gap", [](Channels& c, WalkingPattern&) { c[0][2].t_begin_s += 0.1; },
       "COM_X segment 2: begins at"},
      {"overlap", [](Channels& c, WalkingPattern&) { c[12][1].t_begin_s -= 0.01; },
       "RIGHT_FOOT_Y segment 1: begins at"},
      {"out of order", [](Channels& c, WalkingPattern&) { std::swap(c[3][0], c[3][1]); },
       "BODY_ROLL segment 1: begins at"},
      {"zero duration", [](Channels& c, WalkingPattern&) { c[5][1].duration_s = 0.0; },
       "BODY_YAW segment 1: duration 0 s is not positive"},
      {"NaN coefficient", [nan](Channels& c, WalkingPattern&) { c[2][0].coefficients[3] = nan; },
       "COM_Z segment 0: a time or coefficient is not finite"},
      {"infinite time", [](Channels& c, WalkingPattern&) { c[7][0].t_begin_s = INFINITY; },
       "LEFT_FOOT_Y segment 0: a time or coefficient is not finite"},
      {"step time", [](Channels&, WalkingPattern& p) { p.step_time_s = 0.0; },
       "step_time_s 0 is not a positive number"},
      {"ratio", [](Channels&, WalkingPattern& p) { p.double_support_ratio = 1.0; },
       "double_support_ratio 1 is outside [0, 1)"},
      {"CoM height", [nan](Channels&, WalkingPattern& p) { p.com_height_m = nan; },
       "com_height_m nan is not a positive number"},
      {"footstep side",
       [](Channels&, WalkingPattern& p) { p.footsteps[1].side = static_cast<Foot>(2); },
       "footstep 1: side 2 is neither LEFT (0) nor RIGHT (1)"},
      {"footstep NaN", [nan](Channels&, WalkingPattern& p) { p.footsteps[0].position.y() = nan; },
       "footstep 0: a position, yaw or time is not finite"},
      {"footstep times", [](Channels&, WalkingPattern& p) { p.footsteps[0].t_touchdown_s = 0.5; },
       "footstep 0: touchdown at 0.5 s is not after its liftoff at 0.5 s"},
      {"two feet up", [](Channels&, WalkingPattern& p) { p.footsteps[1].t_liftoff_s = 1.0; },
       "footstep 1: lifts off at 1 s, before footstep 0 touches down at 1.1 s"},
      {"index order", [](Channels&, WalkingPattern& p) { p.footsteps[1].index = 4; },
       "footstep 1: index 4 does not follow 4"},
  };
  for (const Case& c : cases) {
    const std::string problem = problem_after(c.change);
    EXPECT_EQ(problem.rfind(c.expected_start, 0), 0u) << c.what << ": got \"" << problem << "\"";
  }
  EXPECT_NE(problem_after([](Channels& c, WalkingPattern&) {
              c[0][2].t_begin_s += 0.1;
            }).find("after the previous one ends (channels must be contiguous)"),
            std::string::npos);
}

}  // namespace
}  // namespace lola::pattern
