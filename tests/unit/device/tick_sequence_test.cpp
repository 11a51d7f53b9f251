// TickSequence: a stream's ticks, a real device restart (believed after a few samples of the
// new count) and stray samples of a second writer (refused, never believed).
#include "lola/device/tick_sequence.hpp"

#include <gtest/gtest.h>

namespace {

using lola::device::TickSequence;
using V = TickSequence::Verdict;

TEST(TickSequence, FollowsAStreamWithGapsAndDuplicates) {
  TickSequence s(3, 10000);
  EXPECT_EQ(s.offer(100), V::kFirst);
  EXPECT_EQ(s.offer(101), V::kNext);
  EXPECT_EQ(s.offer(101), V::kDuplicate);
  EXPECT_EQ(s.offer(150), V::kNext);    // samples lost
  EXPECT_EQ(s.offer(10150), V::kNext);  // a paused consumer: 10 s later
  EXPECT_EQ(s.last(), 10150u);
}

TEST(TickSequence, ARestartedDeviceIsBelievedAtItsThirdSample) {
  TickSequence s(3, 10000);
  s.offer(50000);
  s.offer(50001);
  EXPECT_EQ(s.offer(0), V::kStray);
  EXPECT_EQ(s.offer(1), V::kStray);
  EXPECT_EQ(s.offer(2), V::kRestart);
  EXPECT_EQ(s.last(), 2u);
  EXPECT_EQ(s.offer(3), V::kNext);
  EXPECT_EQ(s.offer(50002), V::kStray);  // the old stream is the stray one now
}

TEST(TickSequence, AnInterleavedSecondWriterIsNeverBelieved) {
  TickSequence s(3, 10000);
  s.offer(40000);
  uint64_t real = 40000, rogue = 35000;
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(s.offer(++rogue), V::kStray) << i;  // 5 s behind, counting on
    EXPECT_EQ(s.offer(++real), V::kNext) << i;
  }
  // Far ahead (100 s): refused too, and the real stream is not made to look old.
  EXPECT_EQ(s.offer(real + 100000), V::kStray);
  EXPECT_EQ(s.offer(++real), V::kNext);
}

TEST(TickSequence, OneStrayTickAlone) {
  TickSequence s(3, 10000);
  s.offer(700);
  EXPECT_EQ(s.offer(699), V::kStray);  // one behind: reordered, refused
  EXPECT_EQ(s.offer(701), V::kNext);
  // Three stray samples that do not continue one another are no restart either.
  EXPECT_EQ(s.offer(10), V::kStray);
  EXPECT_EQ(s.offer(500), V::kStray);
  EXPECT_EQ(s.offer(20), V::kStray);
  EXPECT_EQ(s.last(), 701u);
}

TEST(TickSequence, ConfirmOneIsTheOldBehaviourAndResetForgets) {
  TickSequence s(1, 10000);
  s.offer(900);
  EXPECT_EQ(s.offer(3), V::kRestart);
  s.reset();
  EXPECT_FALSE(s.has_tick());
  EXPECT_EQ(s.offer(77), V::kFirst);
}

}  // namespace
