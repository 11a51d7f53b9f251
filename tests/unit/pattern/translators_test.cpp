#include <gtest/gtest.h>

#include "lola/pattern/message_translators.hpp"
#include "test_patterns.hpp"

namespace lola::pattern {
namespace {

void expect_same(const WalkingPattern& a, const WalkingPattern& b) {
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  EXPECT_EQ(a.revision, b.revision);
  EXPECT_EQ(a.start_tick, b.start_tick);
  EXPECT_EQ(a.command_sequence, b.command_sequence);
  EXPECT_EQ(a.step_time_s, b.step_time_s);
  EXPECT_EQ(a.double_support_ratio, b.double_support_ratio);
  EXPECT_EQ(a.com_height_m, b.com_height_m);
  ASSERT_EQ(a.segments().size(), b.segments().size());
  for (std::size_t i = 0; i < a.segments().size(); ++i) {
    EXPECT_EQ(a.segments()[i].channel, b.segments()[i].channel);
    EXPECT_EQ(a.segments()[i].t_begin_s, b.segments()[i].t_begin_s);
    EXPECT_EQ(a.segments()[i].duration_s, b.segments()[i].duration_s);
    EXPECT_EQ(a.segments()[i].coefficients, b.segments()[i].coefficients);
  }
  ASSERT_EQ(a.footsteps.size(), b.footsteps.size());
  for (std::size_t i = 0; i < a.footsteps.size(); ++i) {
    EXPECT_EQ(a.footsteps[i].index, b.footsteps[i].index);
    EXPECT_EQ(a.footsteps[i].side, b.footsteps[i].side);
    EXPECT_EQ(a.footsteps[i].position, b.footsteps[i].position);
    EXPECT_EQ(a.footsteps[i].yaw, b.footsteps[i].yaw);
    EXPECT_EQ(a.footsteps[i].t_liftoff_s, b.footsteps[i].t_liftoff_s);
    EXPECT_EQ(a.footsteps[i].t_touchdown_s, b.footsteps[i].t_touchdown_s);
  }
}

TEST(Translators, PatternMessagePatternRoundTripIsExact) {
  const WalkingPattern original = test::random_pattern(11);
  lola_msgs::msg::WalkingPlan message;
  to_message(original, message);
  EXPECT_EQ(message.segments().size(), original.segments().size());
  EXPECT_EQ(message.segments()[0].channel(), 0);
  EXPECT_EQ(message.footsteps()[1].side(), 1);
  WalkingPattern back;
  const PatternCheck check = from_message(message, back);
  ASSERT_TRUE(check.ok()) << check.problem;
  expect_same(original, back);
  // And the message again: byte-for-byte the same content.
  lola_msgs::msg::WalkingPlan again;
  to_message(back, again);
  EXPECT_TRUE(again == message);
}

TEST(Translators, ChannelsMayBeInterleavedInTheMessage) {
  const WalkingPattern original = test::random_pattern(12, 2);
  lola_msgs::msg::WalkingPlan message;
  to_message(original, message);
  auto& segments = message.segments();
  std::stable_partition(segments.begin(), segments.end(), [](const auto& s) {
    return s.t_begin_s() < -0.2;  // every channel's first piece first
  });
  WalkingPattern back;
  ASSERT_TRUE(from_message(message, back).ok());
  expect_same(original, back);
}

TEST(Translators, UnknownChannelIsRefused) {
  lola_msgs::msg::WalkingPlan message;
  to_message(test::random_pattern(13), message);
  message.segments()[4].channel(16);
  WalkingPattern back;
  const PatternCheck check = from_message(message, back);
  EXPECT_EQ(check.problem, "segment 4: channel 16 does not exist (CHANNEL_COUNT is 16)");
}

}  // namespace
}  // namespace lola::pattern
