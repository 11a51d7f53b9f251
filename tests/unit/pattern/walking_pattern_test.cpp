#include "lola/pattern/walking_pattern.hpp"

#include <gtest/gtest.h>

#include "test_patterns.hpp"

namespace lola::pattern {
namespace {

TEST(WalkingPattern, EvaluatesThePieceInForce) {
  const WalkingPattern p = test::random_pattern(3);
  for (int ci = 0; ci < kChannelCount; ++ci) {
    const Channel c = static_cast<Channel>(ci);
    for (int i = 0; i < p.segment_count(c); ++i) {
      const Segment& s = p.segment(c, i);
      for (double u : {0.0, 0.25, 0.5, 0.999}) {
        const double t = s.t_begin_s + u * s.duration_s;
        const ChannelState expected = evaluate_polynomial(s.coefficients, t - s.t_begin_s);
        const ChannelState got = p.evaluate(c, t);
        EXPECT_DOUBLE_EQ(got.position, expected.position) << channel_name(c) << " t = " << t;
        EXPECT_DOUBLE_EQ(got.velocity, expected.velocity);
        EXPECT_DOUBLE_EQ(got.acceleration, expected.acceleration);
      }
    }
  }
}

TEST(WalkingPattern, DerivativesMatchFiniteDifferencesOfPositions) {
  const WalkingPattern p = test::random_pattern(4);
  const double h = 1e-5;
  for (int ci = 0; ci < kChannelCount; ++ci) {
    const Channel c = static_cast<Channel>(ci);
    for (int i = 0; i < p.segment_count(c); ++i) {
      const Segment& s = p.segment(c, i);
      const double t = s.t_begin_s + 0.5 * s.duration_s;  // away from the boundaries
      const ChannelState x = p.evaluate(c, t);
      const double fd_v = (p.evaluate(c, t + h).position - p.evaluate(c, t - h).position) / (2 * h);
      const double fd_a = (p.evaluate(c, t + h).velocity - p.evaluate(c, t - h).velocity) / (2 * h);
      EXPECT_NEAR(x.velocity, fd_v, 1e-6) << channel_name(c);
      EXPECT_NEAR(x.acceleration, fd_a, 1e-6) << channel_name(c);
    }
  }
}

TEST(WalkingPattern, HoldsTheEndsWithZeroVelocity) {
  const WalkingPattern p = test::random_pattern(5);
  EXPECT_DOUBLE_EQ(p.begin_time(), -0.3);
  for (int ci = 0; ci < kChannelCount; ++ci) {
    const Channel c = static_cast<Channel>(ci);
    const Segment& first = p.segment(c, 0);
    const Segment& last = p.segment(c, p.segment_count(c) - 1);
    const ChannelState before = p.evaluate(c, first.t_begin_s - 1.0);
    EXPECT_DOUBLE_EQ(before.position, first.coefficients[0]);
    EXPECT_EQ(before.velocity, 0.0);
    EXPECT_EQ(before.acceleration, 0.0);
    for (double after : {last.t_end_s(), last.t_end_s() + 5.0}) {
      const ChannelState held = p.evaluate(c, after);
      EXPECT_NEAR(held.position, evaluate_polynomial(last.coefficients, last.duration_s).position,
                  1e-12);
      EXPECT_EQ(held.velocity, 0.0);
      EXPECT_EQ(held.acceleration, 0.0);
    }
    EXPECT_LE(last.t_end_s(), p.end_time());
  }
}

TEST(WalkingPattern, SampleGathersTheChannels) {
  const WalkingPattern p = test::random_pattern(6);
  const double t = 0.77;
  const PatternSample s = p.evaluate(t);
  EXPECT_EQ(s.t, t);
  EXPECT_EQ(s.com_position.y(), p.evaluate(Channel::kComY, t).position);
  EXPECT_EQ(s.com_velocity.z(), p.evaluate(Channel::kComZ, t).velocity);
  EXPECT_EQ(s.body_rpy.x(), p.evaluate(Channel::kBodyRoll, t).position);
  EXPECT_EQ(s.body_rpy_rate.z(), p.evaluate(Channel::kBodyYaw, t).velocity);
  const FootSample& right = s.feet[foot_index(Foot::kRight)];
  EXPECT_EQ(right.position.x(), p.evaluate(Channel::kRightFootX, t).position);
  EXPECT_EQ(right.acceleration.z(), p.evaluate(Channel::kRightFootZ, t).acceleration);
  EXPECT_EQ(right.yaw_rate, p.evaluate(Channel::kRightFootYaw, t).velocity);
  EXPECT_EQ(s.feet[foot_index(Foot::kLeft)].toe_angle, p.evaluate(Channel::kLeftToe, t).position);
  EXPECT_EQ(foot_channel(Foot::kLeft, FootAxis::kYaw), Channel::kLeftFootYaw);
  EXPECT_EQ(foot_channel(Foot::kRight, FootAxis::kToe), Channel::kRightToe);
  EXPECT_STREQ(channel_name(Channel::kRightFootYaw), "RIGHT_FOOT_YAW");
}

TEST(WalkingPattern, ContactScheduleFromTheFootsteps) {
  const WalkingPattern p = test::random_pattern(7);  // left up [0.5, 1.1), right up [1.3, 1.9)
  struct Expect {
    double t;
    Support support;
    int footstep;
    double swing_phase;
  };
  for (const Expect& e :
       {Expect{0.2, Support::kDouble, 0, 0.0}, Expect{0.5, Support::kRight, 0, 0.0},
        Expect{0.8, Support::kRight, 0, 0.5}, Expect{1.1, Support::kDouble, 1, 0.0},
        Expect{1.45, Support::kLeft, 1, 0.25}, Expect{1.9, Support::kDouble, -1, 0.0},
        Expect{9.0, Support::kDouble, -1, 0.0}}) {
    const PatternSample s = p.evaluate(e.t);
    EXPECT_EQ(s.support, e.support) << "t = " << e.t;
    EXPECT_EQ(s.footstep, e.footstep) << "t = " << e.t;
    EXPECT_NEAR(s.swing_phase, e.swing_phase, 1e-12) << "t = " << e.t;
    const bool left_up = e.support == Support::kRight;
    const bool right_up = e.support == Support::kLeft;
    EXPECT_EQ(s.feet[0].contact == Contact::kSwing, left_up) << "t = " << e.t;
    EXPECT_EQ(s.feet[1].contact == Contact::kSwing, right_up) << "t = " << e.t;
  }
}

TEST(WalkingPattern, TimeOfATick) {
  WalkingPattern p;
  p.start_tick = 5000;
  EXPECT_DOUBLE_EQ(p.time_of(5000), 0.0);
  EXPECT_DOUBLE_EQ(p.time_of(5250), 0.25);
  EXPECT_DOUBLE_EQ(p.time_of(4000), -1.0);
}

TEST(WalkingPattern, AssignSegmentsGroupsChannelsAndKeepsTheirOrder) {
  const WalkingPattern source = test::random_pattern(8, 3);
  // Interleave the channels: piece 0 of every channel, then piece 1, ...
  std::vector<Segment> interleaved;
  for (int i = 0; i < 3; ++i)
    for (int c = kChannelCount - 1; c >= 0; --c)
      interleaved.push_back(source.segment(static_cast<Channel>(c), i));
  WalkingPattern p;
  p.assign_segments(interleaved, [](const Segment& s) { return s; });
  for (int c = 0; c < kChannelCount; ++c) {
    ASSERT_EQ(p.segment_count(static_cast<Channel>(c)), 3);
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(p.segment(static_cast<Channel>(c), i).t_begin_s,
                source.segment(static_cast<Channel>(c), i).t_begin_s);
  }
}

}  // namespace
}  // namespace lola::pattern
