#include "latency_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace {

TEST(LatencyStats, NearestRankPercentilesOfOneToHundred) {
  std::vector<int64_t> ns;
  for (int i = 100; i >= 1; --i)
    ns.push_back(i * 1000);  // 1..100 us, reversed
  const auto s = lola::probe::summarize(ns);
  EXPECT_EQ(s.samples, 100u);
  EXPECT_DOUBLE_EQ(s.p50_us, 50.0);
  EXPECT_DOUBLE_EQ(s.p90_us, 90.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 99.0);
  EXPECT_DOUBLE_EQ(s.max_us, 100.0);
  EXPECT_DOUBLE_EQ(s.mean_us, 50.5);
}

TEST(LatencyStats, SingleSampleAndEmpty) {
  const auto one = lola::probe::summarize({2500});
  EXPECT_DOUBLE_EQ(one.p50_us, 2.5);
  EXPECT_DOUBLE_EQ(one.p99_us, 2.5);
  EXPECT_EQ(lola::probe::summarize({}).samples, 0u);
}

TEST(LatencyStats, OrderDoesNotMatter) {
  std::vector<int64_t> ns(1000);
  std::mt19937 rng(42);
  for (auto& v : ns)
    v = std::uniform_int_distribution<int64_t>(1000, 900000)(rng);
  auto shuffled = ns;
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  EXPECT_DOUBLE_EQ(lola::probe::summarize(ns).p99_us, lola::probe::summarize(shuffled).p99_us);
}

}  // namespace
