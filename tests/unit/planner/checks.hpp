// Properties every plan must have, measured on a PlanRunner's plans and timeline.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plan_runner.hpp"

namespace lola::planner::test {

using pattern::Channel;
using pattern::ChannelState;

/// Largest jump of position, velocity and acceleration at the segment boundaries of `channel`.
inline std::array<double, 3> boundary_jumps(const pattern::WalkingPattern& p, Channel channel) {
  std::array<double, 3> jumps{};
  for (int i = 1; i < p.segment_count(channel); ++i) {
    const pattern::Segment& a = p.segment(channel, i - 1);
    const pattern::Segment& b = p.segment(channel, i);
    const ChannelState left = pattern::evaluate_polynomial(a.coefficients, a.duration_s);
    const ChannelState right = pattern::evaluate_polynomial(b.coefficients, 0.0);
    jumps[0] = std::max(jumps[0], std::abs(left.position - right.position));
    jumps[1] = std::max(jumps[1], std::abs(left.velocity - right.velocity));
    jumps[2] = std::max(jumps[2], std::abs(left.acceleration - right.acceleration));
  }
  return jumps;
}

/// Every channel of every plan is C2 across its segment boundaries (toes and body roll/pitch
/// are constant, so C2 too). Tolerances: rounding of quintic coefficients.
inline void expect_c2_everywhere(const PlanRunner& runner) {
  for (const auto& p : runner.plans()) {
    for (int c = 0; c < pattern::kChannelCount; ++c) {
      const auto jumps = boundary_jumps(p, static_cast<Channel>(c));
      EXPECT_LT(jumps[0], 1e-9) << pattern::channel_name(static_cast<Channel>(c)) << " rev "
                                << p.revision;
      EXPECT_LT(jumps[1], 1e-7) << pattern::channel_name(static_cast<Channel>(c)) << " rev "
                                << p.revision;
      EXPECT_LT(jumps[2], 1e-5) << pattern::channel_name(static_cast<Channel>(c)) << " rev "
                                << p.revision;
    }
  }
}

struct SwitchJumps {
  double com[3] = {0, 0, 0};  // position, velocity, acceleration
  double feet[3] = {0, 0, 0};
  double body[3] = {0, 0, 0};
  int switches = 0;
};

/// How much w_id jumps where a consumer switches revisions.
inline SwitchJumps switch_jumps(const PlanRunner& runner) {
  SwitchJumps j;
  for (const auto& t : runner.timeline()) {
    if (!t.switched || !t.previous) continue;
    ++j.switches;
    const auto& a = *t.previous;
    const auto& b = t.sample;
    j.com[0] = std::max(j.com[0], (a.com_position - b.com_position).norm());
    j.com[1] = std::max(j.com[1], (a.com_velocity - b.com_velocity).norm());
    j.com[2] = std::max(j.com[2], (a.com_acceleration - b.com_acceleration).norm());
    j.body[0] = std::max(j.body[0], (a.body_rpy - b.body_rpy).norm());
    j.body[1] = std::max(j.body[1], (a.body_rpy_rate - b.body_rpy_rate).norm());
    j.body[2] = std::max(j.body[2], (a.body_rpy_acceleration - b.body_rpy_acceleration).norm());
    for (int f = 0; f < 2; ++f) {
      j.feet[0] = std::max(j.feet[0], (a.feet[f].position - b.feet[f].position).norm() +
                                          std::abs(a.feet[f].yaw - b.feet[f].yaw));
      j.feet[1] = std::max(j.feet[1], (a.feet[f].velocity - b.feet[f].velocity).norm() +
                                          std::abs(a.feet[f].yaw_rate - b.feet[f].yaw_rate));
      j.feet[2] = std::max(j.feet[2],
                           (a.feet[f].acceleration - b.feet[f].acceleration).norm() +
                               std::abs(a.feet[f].yaw_acceleration - b.feet[f].yaw_acceleration));
    }
  }
  return j;
}

inline void expect_continuous_switches(const PlanRunner& runner, bool feet_too = true) {
  const SwitchJumps j = switch_jumps(runner);
  EXPECT_GT(j.switches, 0);
  for (int k = 0; k < 3; ++k) {
    const double tolerance = k == 0 ? 1e-9 : k == 1 ? 1e-8 : 1e-6;
    EXPECT_LT(j.com[k], tolerance) << "CoM derivative " << k;
    EXPECT_LT(j.body[k], tolerance) << "body derivative " << k;
    if (feet_too) {
      EXPECT_LT(j.feet[k], tolerance) << "feet derivative " << k;
    }
  }
}

/// The smallest ZMP margin over the timeline (every ms) and where.
inline std::pair<double, Tick> min_zmp_margin(const PlanRunner& runner) {
  double worst = 1.0;
  Tick at = 0;
  for (const auto& t : runner.timeline()) {
    const double m = zmp_margin(t.sample, runner.planner().omega(), lola_stance().sole);
    if (m < worst) {
      worst = m;
      at = t.tick;
    }
  }
  return {worst, at};
}

/// Gap between two sole rectangles (separating axis theorem): > 0 apart, <= 0 overlapping.
inline double sole_gap(const Pose2& a, const Pose2& b, const SoleSize& sole) {
  auto corners = [&](const Pose2& p) {
    std::array<Eigen::Vector2d, 4> c;
    int n = 0;
    for (double cx : {-0.5, 0.5})
      for (double cy : {-0.5, 0.5})
        c[n++] = compose(p, {cx * sole.length, cy * sole.width, 0.0}).position();
    return c;
  };
  const auto ca = corners(a), cb = corners(b);
  double gap = -1e9;
  for (const Pose2* p : {&a, &b}) {
    for (double angle : {p->yaw, p->yaw + M_PI / 2}) {
      const Eigen::Vector2d axis(std::cos(angle), std::sin(angle));
      double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
      for (const auto& c : ca) {
        amin = std::min(amin, axis.dot(c));
        amax = std::max(amax, axis.dot(c));
      }
      for (const auto& c : cb) {
        bmin = std::min(bmin, axis.dot(c));
        bmax = std::max(bmax, axis.dot(c));
      }
      gap = std::max(gap, std::max(bmin - amax, amin - bmax));
    }
  }
  return gap;
}

/// The smallest gap between the soles over the timeline (both feet, every ms), and whether the
/// left foot always stayed on the left of the right one (in the right foot's frame).
inline double min_sole_gap(const PlanRunner& runner, bool* sides_kept) {
  double worst = 1.0;
  *sides_kept = true;
  for (const auto& t : runner.timeline()) {
    const auto& l = t.sample.feet[0];
    const auto& r = t.sample.feet[1];
    const Pose2 left{l.position.x(), l.position.y(), l.yaw};
    const Pose2 right{r.position.x(), r.position.y(), r.yaw};
    worst = std::min(worst, sole_gap(left, right, lola_stance().sole));
    if (relative(right, left).y <= 0.0) *sides_kept = false;
  }
  return worst;
}

}  // namespace lola::planner::test
