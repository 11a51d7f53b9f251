// SequenceTracker: next, gaps, duplicates, reordering (inside and beyond the window), new
// sessions, and all of it across the uint32 wraparound.
#include "lola/hardware_protocol/sequence_tracker.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace lola::hardware_protocol {
namespace {

constexpr uint32_t kS = 0x5E55107u;  // a session id

TEST(SequenceTracker, FirstThenNext) {
  SequenceTracker t;
  EXPECT_FALSE(t.started());
  EXPECT_EQ(t.observe(kS, 100).kind, SequenceClass::kFirst);
  for (uint32_t s = 101; s < 200; ++s)
    EXPECT_EQ(t.observe(kS, s).kind, SequenceClass::kNext);
  EXPECT_EQ(t.newest(), 199u);
  EXPECT_EQ(t.counters().accepted, 100u);
  EXPECT_EQ(t.counters().lost, 0u);
  EXPECT_EQ(t.counters().sessions, 1u);
}

TEST(SequenceTracker, GapCountsTheMissingFrames) {
  SequenceTracker t;
  t.observe(kS, 10);
  const SequenceVerdict v = t.observe(kS, 14);
  EXPECT_EQ(v.kind, SequenceClass::kGap);
  EXPECT_EQ(v.gap, 3u);
  EXPECT_TRUE(accepted(v.kind));
  EXPECT_EQ(t.counters().lost, 3u);
  EXPECT_EQ(t.observe(kS, 15).kind, SequenceClass::kNext);
  // A long outage, far beyond the window.
  EXPECT_EQ(t.observe(kS, 15 + 100001).gap, 100000u);
  EXPECT_EQ(t.counters().lost, 100003u);
}

TEST(SequenceTracker, Duplicates) {
  SequenceTracker t;
  t.observe(kS, 7);
  EXPECT_EQ(t.observe(kS, 7).kind, SequenceClass::kDuplicate);  // the newest again
  t.observe(kS, 8);
  t.observe(kS, 9);
  EXPECT_EQ(t.observe(kS, 8).kind, SequenceClass::kDuplicate);  // an older one again
  EXPECT_FALSE(accepted(SequenceClass::kDuplicate));
  EXPECT_EQ(t.counters().duplicated, 2u);
  EXPECT_EQ(t.counters().reordered, 0u);
  EXPECT_EQ(t.newest(), 9u);
}

TEST(SequenceTracker, ReorderedFrameFillsItsGap) {
  SequenceTracker t;
  t.observe(kS, 1);
  t.observe(kS, 3);  // 2 missing
  EXPECT_EQ(t.counters().lost, 1u);
  const SequenceVerdict v = t.observe(kS, 2);
  EXPECT_EQ(v.kind, SequenceClass::kReordered);
  EXPECT_FALSE(accepted(v.kind));
  EXPECT_EQ(t.counters().lost, 0u);  // it came after all
  EXPECT_EQ(t.counters().reordered, 1u);
  EXPECT_EQ(t.observe(kS, 2).kind, SequenceClass::kDuplicate);  // and again: a duplicate
  EXPECT_EQ(t.newest(), 3u);
}

TEST(SequenceTracker, BeyondTheWindowIsReorderedWithoutTouchingLost) {
  SequenceTracker t;
  t.observe(kS, 0);
  t.observe(kS, 2);  // 1 lost
  for (uint32_t s = 3; s < 200; ++s)
    t.observe(kS, s);
  EXPECT_EQ(t.observe(kS, 1).kind, SequenceClass::kReordered);  // 198 behind
  EXPECT_EQ(t.counters().lost, 1u);
  // The window holds newest - 63 .. newest (136 .. 199).
  EXPECT_EQ(t.observe(kS, 199 - SequenceTracker::kWindow).kind, SequenceClass::kReordered);
  EXPECT_EQ(t.observe(kS, 200 - SequenceTracker::kWindow).kind, SequenceClass::kDuplicate);
}

TEST(SequenceTracker, OlderThanTheSessionsFirstFrameIsReordered) {
  SequenceTracker t;
  t.observe(kS, 50);
  EXPECT_EQ(t.observe(kS, 49).kind, SequenceClass::kReordered);
  EXPECT_EQ(t.counters().lost, 0u);
  EXPECT_EQ(t.counters().duplicated, 0u);
}

TEST(SequenceTracker, AcrossTheWraparound) {
  SequenceTracker t;
  t.observe(kS, 0xFFFFFFFDu);
  EXPECT_EQ(t.observe(kS, 0xFFFFFFFEu).kind, SequenceClass::kNext);
  EXPECT_EQ(t.observe(kS, 0xFFFFFFFFu).kind, SequenceClass::kNext);
  EXPECT_EQ(t.observe(kS, 0u).kind, SequenceClass::kNext);
  const SequenceVerdict gap = t.observe(kS, 3u);  // 1, 2 missing
  EXPECT_EQ(gap.kind, SequenceClass::kGap);
  EXPECT_EQ(gap.gap, 2u);
  EXPECT_EQ(t.observe(kS, 0xFFFFFFFFu).kind, SequenceClass::kDuplicate);  // before the wrap
  EXPECT_EQ(t.observe(kS, 1u).kind, SequenceClass::kReordered);
  EXPECT_EQ(t.counters().lost, 1u);
  EXPECT_EQ(t.newest(), 3u);

  SequenceTracker u;  // a gap that spans the wrap
  u.observe(kS, 0xFFFFFFF0u);
  EXPECT_EQ(u.observe(kS, 0x0000000Fu).gap, 30u);
}

TEST(SequenceTracker, HalfTheSpaceAheadIsTheLimit) {
  SequenceTracker t;
  t.observe(kS, 0);
  EXPECT_EQ(t.observe(kS, 0x7FFFFFFFu).kind, SequenceClass::kGap);  // 2^31 - 1 ahead: newer
  SequenceTracker u;
  u.observe(kS, 0);
  EXPECT_EQ(u.observe(kS, 0x80000000u).kind, SequenceClass::kReordered);  // 2^31: not newer
}

TEST(SequenceTracker, NewSessionRestartsTheStream) {
  SequenceTracker t;
  const uint32_t old_session = 1, new_session = 2;
  for (uint32_t s = 5000; s < 5010; ++s)
    t.observe(old_session, s);
  const SequenceVerdict v = t.observe(new_session, 0);  // the sender restarted from 0
  EXPECT_EQ(v.kind, SequenceClass::kNewSession);
  EXPECT_TRUE(accepted(v.kind));
  EXPECT_EQ(t.observe(new_session, 1).kind, SequenceClass::kNext);
  // A frame of the old session still in flight: older than what is in use.
  EXPECT_EQ(t.observe(old_session, 5010).kind, SequenceClass::kReordered);
  EXPECT_EQ(t.session(), new_session);
  EXPECT_EQ(t.counters().sessions, 2u);
  EXPECT_EQ(t.counters().lost, 0u);
  EXPECT_EQ(t.observe(3, 77).kind, SequenceClass::kNewSession);
  t.restart();
  EXPECT_EQ(t.observe(3, 10).kind, SequenceClass::kFirst);
}

// A simulated lossy link: drop, duplicate and swap neighbours with a fixed seed across the
// wraparound; the counters match what was done to the stream.
TEST(SequenceTracker, CountersMatchAnInjectedStream) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<uint32_t> sent;
  uint32_t seq = 0xFFFFFF00u;
  uint64_t dropped = 0, duplicated = 0, swapped = 0;
  sent.push_back(seq++);  // the first frame always arrives
  for (int i = 0; i < 100000; ++i, ++seq) {
    const double r = u(rng);
    if (r < 0.01) {
      ++dropped;
    } else if (r < 0.015) {
      sent.push_back(seq);
      sent.push_back(seq);
      ++duplicated;
    } else if (r < 0.02 && sent.size() > 1 && sent.back() == seq - 1 &&
               sent[sent.size() - 2] == seq - 2) {
      sent.insert(sent.end() - 1, seq);  // seq overtakes seq - 1
      ++swapped;
    } else {
      sent.push_back(seq);
    }
  }
  sent.push_back(seq);  // the last frame arrives: no loss at the end is left unseen
  SequenceTracker t;
  uint64_t used = 0;
  for (uint32_t s : sent)
    used += accepted(t.observe(kS, s).kind);
  EXPECT_EQ(t.counters().lost, dropped);
  EXPECT_EQ(t.counters().duplicated, duplicated);
  EXPECT_EQ(t.counters().reordered, swapped);
  EXPECT_EQ(t.counters().received, sent.size());
  EXPECT_EQ(used, t.counters().accepted);
  EXPECT_EQ(t.counters().accepted + t.counters().duplicated + t.counters().reordered,
            t.counters().received);
  EXPECT_EQ(t.newest(), seq);
}

}  // namespace
}  // namespace lola::hardware_protocol
