// Whether a sample's device tick continues the stream it belongs to. Consumers of
// device/state and sensors used to take any tick that went back as a device restart and
// resynchronize at once, so one stray sample (a second writer on the topic, a replayed or
// corrupt one) reset the hal, the planner and the observer (tests/fault/bad_input/README.md).
// Now a tick is one of:
//   kFirst      the first tick seen (or the first after reset());
//   kNext       after the last one, by at most max_ahead_ticks (gaps are fine: lost samples,
//               a paused consumer);
//   kDuplicate  the last one again (a re-delivery; a paused device repeats its tick);
//   kStray      anything else (older, or too far ahead): refused, the stream goes on;
//   kRestart    the confirm_count-th consecutive stray tick that continues the previous
//               stray one (each after it by at most max_ahead_ticks): a new count that keeps
//               going is a restarted device, believed now (the consumer resynchronizes).
// A tick of the old stream in between clears the candidate, so a second writer interleaved
// with the real device is never believed. Header-only, no allocation, no DDS.
#pragma once

#include <cstdint>

namespace lola::device {

class TickSequence {
 public:
  enum class Verdict { kFirst, kNext, kDuplicate, kStray, kRestart };

  /// confirm_count >= 1 (1: every stray tick is a restart, the old behaviour).
  explicit TickSequence(int confirm_count = 3, uint64_t max_ahead_ticks = 10000)
      : confirm_(confirm_count < 1 ? 1 : confirm_count), max_ahead_(max_ahead_ticks) {}

  Verdict offer(uint64_t tick) {
    if (!have_) {
      have_ = true;
      last_ = tick;
      candidates_ = 0;
      return Verdict::kFirst;
    }
    if (tick == last_) return Verdict::kDuplicate;
    if (tick > last_ && tick - last_ <= max_ahead_) {
      last_ = tick;
      candidates_ = 0;
      return Verdict::kNext;
    }
    if (candidates_ > 0 && tick > candidate_ && tick - candidate_ <= max_ahead_) {
      ++candidates_;
    } else {
      candidates_ = 1;
    }
    candidate_ = tick;
    if (candidates_ >= confirm_) {
      last_ = tick;
      candidates_ = 0;
      return Verdict::kRestart;
    }
    return Verdict::kStray;
  }

  /// Forget the stream (the next tick is kFirst).
  void reset() {
    have_ = false;
    candidates_ = 0;
  }
  bool has_tick() const { return have_; }
  uint64_t last() const { return last_; }

 private:
  int confirm_;
  uint64_t max_ahead_;
  bool have_ = false;
  uint64_t last_ = 0;
  int candidates_ = 0;      // consecutive stray ticks that continue one another
  uint64_t candidate_ = 0;  // the last of them
};

}  // namespace lola::device
