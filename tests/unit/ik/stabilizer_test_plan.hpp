// A small stepping plan and a command builder for the StabilizerModification tests.
//
// Plan (revision 1, start_tick 1000): left sole at (0, 0.09), right at (0, -0.09), both at
// heading 0 and z = 0. Steps: index 10 right, in the air [0.2, 0.8) s, lands at (0.1, -0.09);
// index 11 left [1.0, 1.6) to (0.2, 0.09); index 12 right [1.8, 2.4) to (0.3, -0.09). Swing
// feet: rest-to-rest quintics in x, y; z up to 0.05 m at mid-swing and down. CoM at rest at
// (0, 0, 0.9).
#pragma once

#include <array>
#include <vector>

#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"
#include "lola/pattern/polynomial.hpp"
#include "lola/pattern/walking_pattern.hpp"

namespace lola::local_stabilizer_ik::testing {

inline constexpr uint64_t kPlanStart = 1000;  // device tick at plan time 0
inline constexpr double kTick = pattern::kTickPeriodS;

/// Device tick of plan time t [s].
inline uint64_t tick_at(double t) {
  return kPlanStart + static_cast<uint64_t>(std::llround(t / kTick));
}

/// Rest-to-rest pieces of one channel through (time, value) knots, held before and after.
inline std::vector<pattern::Segment> through(const std::vector<std::array<double, 2>>& knots) {
  std::vector<pattern::Segment> out;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    pattern::Segment s;
    s.t_begin_s = knots[i][0];
    s.duration_s = knots[i + 1][0] - knots[i][0];
    s.coefficients = pattern::quintic_hermite({knots[i][1], 0.0, 0.0}, {knots[i + 1][1], 0.0, 0.0},
                                              s.duration_s);
    out.push_back(s);
  }
  return out;
}

/// The plan of the file comment; `shift` moves step 10's landing and every later pose of the
/// right foot and of the following steps by (dx, dy) (a re-anchored revision), and
/// `right_yaw_shift` turns the right foot's heading from step 10's landing on.
inline pattern::WalkingPattern stepping_plan(uint32_t revision = 1,
                                             const Eigen::Vector2d& shift = Eigen::Vector2d::Zero(),
                                             double right_yaw_shift = 0.0) {
  using pattern::Channel;
  std::array<std::vector<pattern::Segment>, pattern::kChannelCount> ch;
  ch[pattern::channel_index(Channel::kComZ)] = through({{-1.0, 0.9}, {5.0, 0.9}});
  const double sx = shift.x(), sy = shift.y();
  ch[pattern::channel_index(Channel::kRightFootX)] = through({{-1.0, 0.0},
                                                              {0.2, 0.0},
                                                              {0.8, 0.1 + sx},
                                                              {1.8, 0.1 + sx},
                                                              {2.4, 0.3 + sx},
                                                              {5.0, 0.3 + sx}});
  ch[pattern::channel_index(Channel::kRightFootY)] = through({{-1.0, -0.09},
                                                              {0.2, -0.09},
                                                              {0.8, -0.09 + sy},
                                                              {1.8, -0.09 + sy},
                                                              {2.4, -0.09 + sy},
                                                              {5.0, -0.09 + sy}});
  ch[pattern::channel_index(Channel::kRightFootZ)] = through({{-1.0, 0.0},
                                                              {0.2, 0.0},
                                                              {0.5, 0.05},
                                                              {0.8, 0.0},
                                                              {1.8, 0.0},
                                                              {2.1, 0.05},
                                                              {2.4, 0.0},
                                                              {5.0, 0.0}});
  if (right_yaw_shift != 0.0)  // the right foot lands turned by it (a re-anchored heading)
    ch[pattern::channel_index(Channel::kRightFootYaw)] =
        through({{-1.0, 0.0}, {0.2, 0.0}, {0.8, right_yaw_shift}, {5.0, right_yaw_shift}});
  ch[pattern::channel_index(Channel::kLeftFootX)] =
      through({{-1.0, 0.0}, {1.0, 0.0}, {1.6, 0.2 + sx}, {5.0, 0.2 + sx}});
  ch[pattern::channel_index(Channel::kLeftFootY)] =
      through({{-1.0, 0.09}, {1.0, 0.09}, {1.6, 0.09 + sy}, {5.0, 0.09 + sy}});
  ch[pattern::channel_index(Channel::kLeftFootZ)] =
      through({{-1.0, 0.0}, {1.0, 0.0}, {1.3, 0.05}, {1.6, 0.0}, {5.0, 0.0}});
  pattern::WalkingPattern plan;
  plan.set_segments(ch);
  plan.revision = revision;
  plan.start_tick = kPlanStart;
  plan.step_time_s = 0.8;
  plan.double_support_ratio = 0.25;
  plan.com_height_m = 0.9;
  pattern::Footstep step;
  step.index = 10;
  step.side = pattern::Foot::kRight;
  step.position = {0.1 + sx, -0.09 + sy, 0.0};
  step.t_liftoff_s = 0.2;
  step.t_touchdown_s = 0.8;
  plan.footsteps.push_back(step);
  step.index = 11;
  step.side = pattern::Foot::kLeft;
  step.position = {0.2 + sx, 0.09 + sy, 0.0};
  step.t_liftoff_s = 1.0;
  step.t_touchdown_s = 1.6;
  plan.footsteps.push_back(step);
  step.index = 12;
  step.side = pattern::Foot::kRight;
  step.position = {0.3 + sx, -0.09 + sy, 0.0};
  step.t_liftoff_s = 1.8;
  step.t_touchdown_s = 2.4;
  plan.footsteps.push_back(step);
  return plan;
}

/// An MPC command applied from `apply_tick`: constant u (T frame) over `samples` samples of
/// 3 ms, the step offset of step `step_index`.
inline StabilizerCommand command(uint64_t apply_tick,
                                 const Eigen::Vector2d& u = Eigen::Vector2d::Zero(),
                                 uint32_t step_index = 10,
                                 const Eigen::Vector2d& step_offset = Eigen::Vector2d::Zero(),
                                 int samples = 267) {
  StabilizerCommand c;
  c.tick = apply_tick - 4;
  c.apply_tick = apply_tick;
  c.plan_revision = 1;
  c.step_index = step_index;
  c.mode = StabilizerMode::kMpc;
  c.step_offset = step_offset;
  c.u_step_s = 0.003;
  c.u_x_count = c.u_y_count = samples;
  for (int i = 0; i < samples; ++i) {
    c.u_x[i] = u.x();
    c.u_y[i] = u.y();
  }
  return c;
}

}  // namespace lola::local_stabilizer_ik::testing
