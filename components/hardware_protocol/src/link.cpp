#include "lola/hardware_protocol/link.hpp"

#include <algorithm>

namespace lola::hardware_protocol {

const char* to_string(RobotMode mode) {
  switch (mode) {
    case RobotMode::kStandby:
      return "standby";
    case RobotMode::kCommanded:
      return "commanded";
    case RobotMode::kHolding:
      return "holding";
    case RobotMode::kDamping:
      return "damping";
  }
  return "unknown";
}

const char* to_string(CommandVerdict verdict) {
  switch (verdict) {
    case CommandVerdict::kCandidate:
      return "candidate";
    case CommandVerdict::kCorrupted:
      return "corrupted";
    case CommandVerdict::kWrongVersion:
      return "wrong_version";
    case CommandVerdict::kDuplicate:
      return "duplicated";
    case CommandVerdict::kReordered:
      return "reordered";
    case CommandVerdict::kLate:
      return "late";
    case CommandVerdict::kTooEarly:
      return "too_early";
  }
  return "unknown";
}

const char* to_string(StateVerdict verdict) {
  switch (verdict) {
    case StateVerdict::kFresh:
      return "fresh";
    case StateVerdict::kCorrupted:
      return "corrupted";
    case StateVerdict::kWrongVersion:
      return "wrong_version";
    case StateVerdict::kDuplicate:
      return "duplicated";
    case StateVerdict::kReordered:
      return "reordered";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------

CommandVerdict RobotLink::receive(const uint8_t* data, std::size_t size, bool foreign,
                                  uint64_t now, CommandFrame& out) {
  if (foreign) {
    saturating_increment(counters_.commands_corrupted);
    return CommandVerdict::kCorrupted;
  }
  const DecodeResult r = decode(data, size, out);
  if (r == DecodeResult::kWrongVersion) {
    saturating_increment(counters_.commands_wrong_version);
    return CommandVerdict::kWrongVersion;
  }
  if (r != DecodeResult::kOk) {
    saturating_increment(counters_.commands_corrupted);
    return CommandVerdict::kCorrupted;
  }
  const SequenceVerdict v = sequence_.observe(out.header.session, out.header.sequence);
  const SequenceCounters& c = sequence_.counters();
  counters_.commands_lost = saturate(c.lost);
  counters_.commands_duplicated = saturate(c.duplicated);
  counters_.commands_reordered = saturate(c.reordered);
  if (v.kind == SequenceClass::kDuplicate) return CommandVerdict::kDuplicate;
  if (v.kind == SequenceClass::kReordered) return CommandVerdict::kReordered;
  const uint64_t tick = out.header.tick;
  if (tick + config_.max_age_ticks < now) {
    saturating_increment(counters_.commands_late);
    return CommandVerdict::kLate;
  }
  if (tick > now + config_.max_lead_ticks) {
    saturating_increment(counters_.commands_rejected);
    return CommandVerdict::kTooEarly;
  }
  return CommandVerdict::kCandidate;
}

void RobotLink::accept(const CommandFrame& command, uint64_t now, int64_t arrival_ns) {
  saturating_increment(counters_.commands_accepted);
  armed_ = true;
  accepted_at_tick_ = now;
  newest_tick_ = command.header.tick;
  echo_session_ = command.header.session;
  echo_sequence_ = command.header.sequence;
  echo_arrival_ns_ = arrival_ns;
}

RobotMode RobotLink::begin_tick(uint64_t now) {
  if (armed_ && newest_tick_ < now) saturating_increment(missed_);
  return mode(now);
}

RobotMode RobotLink::mode(uint64_t now) const {
  if (!armed_) return RobotMode::kStandby;
  const uint64_t silent = now > accepted_at_tick_ ? now - accepted_at_tick_ : 0;
  if (silent >= config_.damp_after_ticks) return RobotMode::kDamping;
  if (silent >= config_.hold_after_ticks) return RobotMode::kHolding;
  return RobotMode::kCommanded;
}

void RobotLink::fill(StateFrame& state, int64_t send_ns) const {
  state.commands_missed = missed_;
  state.command_echo_session = armed_ ? echo_session_ : 0;
  state.command_echo_sequence = armed_ ? echo_sequence_ : 0;
  const int64_t delay = armed_ ? std::max<int64_t>(0, send_ns - echo_arrival_ns_) : 0;
  state.command_echo_delay_ns = saturate(static_cast<uint64_t>(delay));
  state.link = counters_;
}

void RobotLink::reset() {
  armed_ = false;
  accepted_at_tick_ = 0;
  newest_tick_ = 0;
}

// ---------------------------------------------------------------------------------------

StateVerdict BridgeLink::receive(const uint8_t* data, std::size_t size, int64_t now_ns,
                                 StateFrame& out) {
  ++counters_.received;
  const DecodeResult r = decode(data, size, out);
  if (r != DecodeResult::kOk) {
    ++counters_.rejected[static_cast<int>(r)];
    if (r == DecodeResult::kWrongVersion) {
      ++counters_.wrong_version;
      return StateVerdict::kWrongVersion;
    }
    ++counters_.corrupted;
    return StateVerdict::kCorrupted;
  }
  const SequenceVerdict v = sequence_.observe(out.header.session, out.header.sequence);
  counters_.lost = sequence_.counters().lost;
  counters_.duplicated = sequence_.counters().duplicated;
  counters_.reordered = sequence_.counters().reordered;
  if (v.kind == SequenceClass::kDuplicate) return StateVerdict::kDuplicate;
  if (v.kind == SequenceClass::kReordered) return StateVerdict::kReordered;

  ++counters_.fresh;
  if (have_state_ && config_.late_after_ns > 0 && v.kind != SequenceClass::kNewSession &&
      out.header.tick > newest_tick_) {
    const int64_t arrival_interval = now_ns - last_fresh_ns_;
    const int64_t device_interval = out.header.stamp_ns - newest_stamp_ns_;
    if (arrival_interval - device_interval > config_.late_after_ns) ++counters_.late;
  }
  have_state_ = true;
  newest_tick_ = out.header.tick;
  newest_stamp_ns_ = out.header.stamp_ns;
  last_fresh_ns_ = now_ns;
  robot_ = out.link;
  robot_missed_ = out.commands_missed;
  measure_rtt(out, now_ns);
  return StateVerdict::kFresh;
}

void BridgeLink::measure_rtt(const StateFrame& s, int64_t now_ns) {
  if (s.command_echo_session != session_ || counters_.commands_sent == 0) return;
  const uint32_t seq = s.command_echo_sequence;
  if (have_echo_) {
    const uint32_t ahead = seq - last_echo_;
    if (ahead == 0 || ahead >= 0x80000000u) return;  // measured already, or older
  }
  const int slot = static_cast<int>(seq % kSendRing);
  if (!sent_valid_[slot] || sent_sequence_[slot] != seq) return;  // beyond the ring
  have_echo_ = true;
  last_echo_ = seq;
  const int64_t rtt = now_ns - sent_ns_[slot] - static_cast<int64_t>(s.command_echo_delay_ns);
  counters_.rtt_last_ns = rtt;
  if (counters_.rtt_samples == 0 || rtt < counters_.rtt_min_ns) counters_.rtt_min_ns = rtt;
  if (counters_.rtt_samples == 0 || rtt > counters_.rtt_max_ns) counters_.rtt_max_ns = rtt;
  counters_.rtt_sum_ns += rtt;
  ++counters_.rtt_samples;
}

std::size_t BridgeLink::encode_command(CommandFrame& command, int64_t now_ns, uint8_t* buffer,
                                       std::size_t capacity) {
  command.header.session = session_;
  command.header.sequence = next_sequence_;
  const std::size_t n = encode(command, buffer, capacity);
  if (n == 0) return 0;
  const int slot = static_cast<int>(next_sequence_ % kSendRing);
  sent_ns_[slot] = now_ns;
  sent_sequence_[slot] = next_sequence_;
  sent_valid_[slot] = true;
  ++next_sequence_;
  ++counters_.commands_sent;
  return n;
}

}  // namespace lola::hardware_protocol
