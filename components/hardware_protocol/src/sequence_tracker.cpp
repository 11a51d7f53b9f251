#include "lola/hardware_protocol/sequence_tracker.hpp"

namespace lola::hardware_protocol {

const char* to_string(SequenceClass c) {
  switch (c) {
    case SequenceClass::kFirst:
      return "first";
    case SequenceClass::kNext:
      return "next";
    case SequenceClass::kGap:
      return "gap";
    case SequenceClass::kNewSession:
      return "new_session";
    case SequenceClass::kDuplicate:
      return "duplicate";
    case SequenceClass::kReordered:
      return "reordered";
  }
  return "unknown";
}

void SequenceTracker::start(uint32_t session, uint32_t sequence) {
  started_ = true;
  session_ = session;
  newest_ = sequence;
  window_ = 1;
  depth_ = 1;
  ++counters_.sessions;
}

SequenceVerdict SequenceTracker::observe(uint32_t session, uint32_t sequence) {
  ++counters_.received;
  SequenceVerdict verdict;
  if (!started_) {
    has_previous_session_ = false;
    start(session, sequence);
    verdict.kind = SequenceClass::kFirst;
    ++counters_.accepted;
    return verdict;
  }
  if (session != session_) {
    if (has_previous_session_ && session == previous_session_) {
      verdict.kind = SequenceClass::kReordered;  // still in flight from before the restart
      ++counters_.reordered;
      return verdict;
    }
    previous_session_ = session_;
    has_previous_session_ = true;
    start(session, sequence);
    verdict.kind = SequenceClass::kNewSession;
    ++counters_.accepted;
    return verdict;
  }

  // Serial-number arithmetic: `ahead` in [1, 2^31) is newer, anything else is not.
  const uint32_t ahead = sequence - newest_;
  if (ahead != 0 && ahead < 0x80000000u) {
    const uint32_t missing = ahead - 1;
    window_ = ahead >= static_cast<uint32_t>(kWindow) ? 1u : (window_ << ahead) | 1u;
    depth_ = ahead >= static_cast<uint32_t>(kWindow - depth_) ? kWindow
                                                              : depth_ + static_cast<int>(ahead);
    newest_ = sequence;
    ++counters_.accepted;
    counters_.lost += missing;
    verdict.kind = missing == 0 ? SequenceClass::kNext : SequenceClass::kGap;
    verdict.gap = missing;
    return verdict;
  }

  const uint32_t behind = newest_ - sequence;  // 0: the newest again
  if (behind < static_cast<uint32_t>(depth_)) {
    const uint64_t bit = uint64_t{1} << behind;
    if (window_ & bit) {
      verdict.kind = SequenceClass::kDuplicate;
      ++counters_.duplicated;
      return verdict;
    }
    window_ |= bit;  // a frame counted lost came after all
    if (counters_.lost > 0) --counters_.lost;
  }
  // Behind the window (or before the session's first frame): late, or a duplicate of a
  // frame long gone; either way older than what is in use.
  verdict.kind = SequenceClass::kReordered;
  ++counters_.reordered;
  return verdict;
}

}  // namespace lola::hardware_protocol
