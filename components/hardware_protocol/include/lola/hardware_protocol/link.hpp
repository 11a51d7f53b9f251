// The receive rules of both ends of the robot link (docs/hardware_protocol.md sections 6-8),
// without sockets and without a clock of their own: the caller passes the device tick and
// its time [ns] with every call, so the rules are unit-tested frame by frame.
//
//   RobotLink  — the robot's side (an embedded controller, or the simulator playing one):
//                which COMMAND frames become the current command (decode, sequence, age),
//                missed ticks, the command watchdog (hold after hold_after_ticks without an
//                accepted command, damp after damp_after_ticks), the robot's link counters
//                and the command echo it puts into each STATE frame.
//   BridgeLink — the controller's side: which STATE frames are fresh (decode, sequence),
//                its counters (lost, late, reordered, duplicated, corrupted by reason, wrong
//                version), the round-trip time from the command echo, and staleness.
//
// No allocation; not thread-safe (one owner, or the caller's lock).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "lola/hardware_protocol/frames.hpp"
#include "lola/hardware_protocol/sequence_tracker.hpp"

namespace lola::hardware_protocol {

// ---------------------------------------------------------------------------------------
// Robot side

struct RobotLinkConfig {
  uint64_t max_age_ticks = 20;      // a command for a tick older than now - this is late [ticks]
  uint64_t max_lead_ticks = 2;      // a command for a tick newer than now + this is rejected [ticks]
  uint64_t hold_after_ticks = 20;   // no accepted command for this long: hold [ticks] (0.02 s)
  uint64_t damp_after_ticks = 500;  // no accepted command for this long: damp [ticks] (0.5 s)
};

/// What the robot's drives do (section 7).
enum class RobotMode : uint8_t {
  kStandby,    // no command accepted yet: hold the start posture
  kCommanded,  // apply the current command (its own mode: position / hold / damp)
  kHolding,    // watchdog: hold the last commanded position, STATUS_HOLDING
  kDamping,    // watchdog: zero stiffness, joint damping only, STATUS_DAMPING
};
const char* to_string(RobotMode mode);

/// What RobotLink::receive() made of a datagram.
enum class CommandVerdict : uint8_t {
  kCandidate,     // valid, newest, fresh: check its set points, then accept() or reject()
  kCorrupted,     // refused by decode(), or from a foreign address: commands_corrupted
  kWrongVersion,  // another protocol version: commands_wrong_version
  kDuplicate,     // commands_duplicated
  kReordered,     // older than the newest received: commands_reordered
  kLate,          // tick older than now - max_age_ticks: commands_late
  kTooEarly,      // tick newer than now + max_lead_ticks: commands_rejected
};
const char* to_string(CommandVerdict verdict);

class RobotLink {
 public:
  explicit RobotLink(const RobotLinkConfig& config = {}) : config_(config) {}

  /// A datagram arrived on the command port at device tick `now`, robot time `now_ns`.
  /// `foreign`: from another address than the configured controller. On kCandidate, `out`
  /// holds the command; the caller checks its set points against the robot's limits and
  /// calls accept() or reject(). `out` is untouched unless the datagram decoded.
  CommandVerdict receive(const uint8_t* data, std::size_t size, bool foreign, uint64_t now,
                         CommandFrame& out);

  /// The candidate `command` becomes the current command, having arrived at `now`,
  /// `arrival_ns`: it re-arms the watchdog and is echoed in the following STATE frames.
  void accept(const CommandFrame& command, uint64_t now, int64_t arrival_ns);
  /// The candidate failed the robot's command check: commands_rejected += 1.
  void reject() { saturating_increment(counters_.commands_rejected); }

  /// The start of tick `now`: counts a missed tick (no accepted command for tick >= now,
  /// once a first one was accepted) and returns the mode the drives apply during it.
  RobotMode begin_tick(uint64_t now);
  /// The mode at tick `now` (no counting).
  RobotMode mode(uint64_t now) const;

  /// Fills the robot-side fields of a STATE frame sent at robot time `send_ns`:
  /// commands_missed, the command echo and the link counters.
  void fill(StateFrame& state, int64_t send_ns) const;

  /// Back to standby (the robot restarted its controller; counters kept).
  void reset();

  bool has_command() const { return armed_; }
  uint64_t newest_command_tick() const { return newest_tick_; }  // tick of the current command
  const LinkCounters& counters() const { return counters_; }
  uint32_t commands_missed() const { return missed_; }
  const SequenceTracker& sequence() const { return sequence_; }

 private:
  static void saturating_increment(uint32_t& c) {
    if (c != UINT32_MAX) ++c;
  }
  static uint32_t saturate(uint64_t v) {
    return v > UINT32_MAX ? UINT32_MAX : static_cast<uint32_t>(v);
  }

  RobotLinkConfig config_;
  SequenceTracker sequence_;
  LinkCounters counters_;
  uint32_t missed_ = 0;
  bool armed_ = false;
  uint64_t accepted_at_tick_ = 0;  // device tick the current command was accepted at
  uint64_t newest_tick_ = 0;       // the tick the current command is for
  uint32_t echo_session_ = 0, echo_sequence_ = 0;
  int64_t echo_arrival_ns_ = 0;
};

// ---------------------------------------------------------------------------------------
// Controller (bridge) side

struct BridgeLinkConfig {
  int64_t stale_after_ns = 50'000'000;  // no accepted STATE frame for this long: stale [ns]
  // An accepted STATE frame whose arrival interval exceeds its device-time interval by more
  // than this is late [ns]; 0: not counted (lockstep, where the controller paces the robot).
  int64_t late_after_ns = 2'000'000;
};

enum class StateVerdict : uint8_t {
  kFresh,         // valid and newer than everything before: publish it
  kCorrupted,     // refused by decode() (see BridgeCounters::rejected)
  kWrongVersion,  // another protocol version
  kDuplicate,
  kReordered,
};
const char* to_string(StateVerdict verdict);

/// The controller side's counters of the STATE stream and of the link.
struct BridgeCounters {
  uint64_t received = 0;       // datagrams on the state port
  uint64_t fresh = 0;          // STATE frames accepted (published)
  uint64_t lost = 0;           // STATE sequence numbers never received
  uint64_t late = 0;           // accepted, but later than the robot's pacing (config)
  uint64_t reordered = 0;      // older than the newest: dropped
  uint64_t duplicated = 0;     // a sequence number already received: dropped
  uint64_t corrupted = 0;      // refused by decode() (any reason but the version)
  uint64_t wrong_version = 0;  // another protocol version
  std::array<uint64_t, kDecodeResultCount> rejected{};  // per DecodeResult (index kOk unused)
  uint64_t commands_sent = 0;  // COMMAND frames encoded for sending
  uint64_t rtt_samples = 0;    // round trips measured (section 8)
  int64_t rtt_last_ns = 0, rtt_min_ns = 0, rtt_max_ns = 0;
  int64_t rtt_sum_ns = 0;  // rtt mean = rtt_sum_ns / rtt_samples
};

class BridgeLink {
 public:
  static constexpr int kSendRing = 256;  // COMMAND send times kept for the RTT [frames]

  /// `session`: this controller's stream id (a fresh random value at each start).
  BridgeLink(const BridgeLinkConfig& config, uint32_t session, uint32_t first_sequence = 0)
      : config_(config), session_(session), next_sequence_(first_sequence) {}

  /// A datagram arrived on the state port at controller time `now_ns`. On kFresh, `out`
  /// holds the frame; the newest robot link counters and the RTT are updated.
  StateVerdict receive(const uint8_t* data, std::size_t size, int64_t now_ns, StateFrame& out);

  /// Stamps `command` with this link's session and next sequence number, encodes it into
  /// `buffer` and remembers the send time `now_ns` for the RTT. Returns the bytes (0: the
  /// buffer is too small; nothing counted).
  std::size_t encode_command(CommandFrame& command, int64_t now_ns, uint8_t* buffer,
                             std::size_t capacity);

  /// No fresh STATE frame within stale_after_ns of `now_ns` (or none yet).
  bool stale(int64_t now_ns) const {
    return !have_state_ || now_ns - last_fresh_ns_ > config_.stale_after_ns;
  }
  bool have_state() const { return have_state_; }
  uint64_t newest_tick() const { return newest_tick_; }
  int64_t last_fresh_ns() const { return last_fresh_ns_; }

  const BridgeCounters& counters() const { return counters_; }
  const LinkCounters& robot_counters() const { return robot_; }  // from the newest STATE
  uint32_t robot_commands_missed() const { return robot_missed_; }
  uint32_t session() const { return session_; }
  void set_late_after_ns(int64_t ns) { config_.late_after_ns = ns; }

 private:
  void measure_rtt(const StateFrame& s, int64_t now_ns);

  BridgeLinkConfig config_;
  uint32_t session_;
  uint32_t next_sequence_;
  SequenceTracker sequence_;
  BridgeCounters counters_;
  LinkCounters robot_;
  uint32_t robot_missed_ = 0;
  bool have_state_ = false;
  uint64_t newest_tick_ = 0;
  int64_t newest_stamp_ns_ = 0;
  int64_t last_fresh_ns_ = 0;
  std::array<int64_t, kSendRing> sent_ns_{};
  std::array<uint32_t, kSendRing> sent_sequence_{};
  std::array<bool, kSendRing> sent_valid_{};
  bool have_echo_ = false;
  uint32_t last_echo_ = 0;  // newest command sequence measured
};

}  // namespace lola::hardware_protocol
