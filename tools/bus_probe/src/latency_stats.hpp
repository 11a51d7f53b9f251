// Percentiles of a set of round-trip times (no DDS; unit-tested).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace lola::probe {

struct LatencySummary {
  std::size_t samples = 0;
  double p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
};

/// Nearest-rank percentiles of `rtt_ns` (taken by value: it is sorted).
inline LatencySummary summarize(std::vector<int64_t> rtt_ns) {
  LatencySummary s;
  s.samples = rtt_ns.size();
  if (rtt_ns.empty()) return s;
  std::sort(rtt_ns.begin(), rtt_ns.end());
  auto rank = [&](double p) {
    // nearest rank: the smallest value with at least p of the samples at or below it
    auto k = static_cast<std::size_t>(std::ceil(p * static_cast<double>(rtt_ns.size()) - 1e-9));
    k = std::clamp<std::size_t>(k, 1, rtt_ns.size());
    return static_cast<double>(rtt_ns[k - 1]) / 1000.0;
  };
  s.p50_us = rank(0.50);
  s.p90_us = rank(0.90);
  s.p99_us = rank(0.99);
  s.max_us = static_cast<double>(rtt_ns.back()) / 1000.0;
  double sum = 0;
  for (int64_t v : rtt_ns)
    sum += static_cast<double>(v);
  s.mean_us = sum / static_cast<double>(rtt_ns.size()) / 1000.0;
  return s;
}

}  // namespace lola::probe
