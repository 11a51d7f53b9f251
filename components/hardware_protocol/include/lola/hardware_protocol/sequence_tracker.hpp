// Receive-side bookkeeping of one frame stream (docs/hardware_protocol.md, "Sequence
// numbers"): given the (session, sequence) of each frame that decoded, says whether to use
// it and counts lost, duplicated and reordered frames. Serial-number arithmetic (RFC 1982)
// on uint32, so it is correct across the wraparound 0xFFFFFFFF -> 0. Corrupted frames never
// reach it: the caller counts decode() failures itself.
//
// A 64-frame window of received sequence numbers behind the newest one tells a duplicate
// from a late (reordered) frame, and a late frame that fills a gap takes it off `lost`:
// `lost` counts the frames of the stream never received at all.
#pragma once

#include <cstdint>

namespace lola::hardware_protocol {

enum class SequenceClass : uint8_t {
  kFirst,       // first frame seen: accepted, starts the stream
  kNext,        // newest + 1: accepted
  kGap,         // newest + 1 + n (n = gap frames missing, 1 <= n < 2^31): accepted
  kNewSession,  // another session id (the sender restarted): accepted, the stream restarts
  kDuplicate,   // a sequence number already received (within the window): dropped
  kReordered,   // older than the newest, not received before (or beyond the window): dropped
};

const char* to_string(SequenceClass c);

/// The frame is newer than everything received before: use it.
inline bool accepted(SequenceClass c) {
  return c == SequenceClass::kFirst || c == SequenceClass::kNext || c == SequenceClass::kGap ||
         c == SequenceClass::kNewSession;
}

struct SequenceCounters {
  uint64_t received = 0;    // frames classified
  uint64_t accepted = 0;    // kFirst, kNext, kGap, kNewSession
  uint64_t lost = 0;        // gap frames not received since (net of late arrivals)
  uint64_t duplicated = 0;  // kDuplicate
  uint64_t reordered = 0;   // kReordered
  uint64_t sessions = 0;    // kFirst and kNewSession
};

/// What observe() found.
struct SequenceVerdict {
  SequenceClass kind = SequenceClass::kFirst;
  uint32_t gap = 0;  // kGap: frames missing before this one; else 0
};

class SequenceTracker {
 public:
  static constexpr int kWindow = 64;  // received-bitmap depth behind the newest frame [frames]

  /// Classifies the frame with `sequence` of `session` and updates the counters.
  SequenceVerdict observe(uint32_t session, uint32_t sequence);

  const SequenceCounters& counters() const { return counters_; }
  bool started() const { return started_; }
  uint32_t session() const { return session_; }
  uint32_t newest() const { return newest_; }  // highest sequence accepted in the session

  /// Forgets the stream (counters kept): the next frame is kFirst.
  void restart() { started_ = false; }

 private:
  void start(uint32_t session, uint32_t sequence);

  SequenceCounters counters_;
  bool started_ = false;
  bool has_previous_session_ = false;
  uint32_t session_ = 0;
  uint32_t previous_session_ = 0;  // frames still in flight from it are kReordered
  uint32_t newest_ = 0;
  uint64_t window_ = 0;  // bit i: newest_ - i was received (bit 0: newest_ itself)
  int depth_ = 0;        // bits of window_ that are in the session (<= kWindow)
};

}  // namespace lola::hardware_protocol
