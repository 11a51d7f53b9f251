#include "node.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/hardware_bridge/translators.hpp"
#include "lola/hardware_protocol/link.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"

namespace lola::hardware_bridge {
namespace {

using namespace std::chrono_literals;
namespace hp = lola::hardware_protocol;

/// Bridge added latency (STATE datagram read -> device/state published) in 1 us bins.
class LatencyHistogram {
 public:
  static constexpr int kBins = 10000;  // up to 10 ms; above: the last bin
  void add(int64_t ns) {
    const int64_t us = std::clamp<int64_t>(ns / 1000, 0, kBins - 1);
    ++bins_[static_cast<std::size_t>(us)];
    ++count_;
  }
  /// The q-quantile [us] (upper edge of its bin), 0 without samples.
  int64_t quantile_us(double q) const {
    if (count_ == 0) return 0;
    const auto rank = static_cast<uint64_t>(q * static_cast<double>(count_ - 1));
    uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += bins_[static_cast<std::size_t>(i)];
      if (seen > rank) return i + 1;
    }
    return kBins;
  }
  uint64_t count() const { return count_; }

 private:
  std::array<uint64_t, kBins> bins_{};
  uint64_t count_ = 0;
};

class BridgeNode {
 public:
  BridgeNode(bus::NodeContext& ctx, const BridgeNodeConfig& config)
      : ctx_(ctx),
        config_(config),
        lockstep_(config.time_mode == "lockstep"),
        link_(link_config(config), std::random_device{}(), std::random_device{}()),
        state_out_(ctx.participant(), bus::topics::kDeviceState),
        commands_(ctx.participant(), bus::topics::kDeviceCommand, ctx.shutdown(),
                  lockstep_ ? bus::profiles::kStream : bus::profiles::kStreamLatest),
        stale_ns_(static_cast<int64_t>(
            (lockstep_ ? config.lockstep_stale_after_s : config.stale_after_s) * 1e9)) {
    ctx.health().watch("device_command", commands_.counters());
    ctx.health().watch("device_state", state_out_.counters());
    const char* names[kCounters] = {
        "states_fresh",          "states_lost",          "states_late",
        "states_reordered",      "states_duplicated",    "states_corrupted",
        "states_wrong_version",  "commands_sent",        "commands_resent",
        "rtt_last_us",           "rtt_min_us",           "rtt_max_us",
        "rtt_mean_us",           "latency_p50_us",       "latency_p99_us",
        "robot.commands_accepted", "robot.commands_lost", "robot.commands_duplicated",
        "robot.commands_reordered", "robot.commands_late", "robot.commands_rejected",
        "robot.commands_corrupted", "robot.commands_wrong_version", "robot.commands_missed",
        "injected_dropped",      "injected_corrupted",   "injected_duplicated",
        "injected_reordered",    "link.foreign"};
    for (int i = 0; i < kCounters; ++i) counters_[static_cast<std::size_t>(i)] = &ctx.health().counter(names[i]);
  }

  int run() {
    udp_.open(hp::parse_udp_address(config_.listen), hp::parse_udp_address(config_.robot),
              config_.faults);
    log::info("link: STATE frames on udp ", config_.listen, ", COMMAND frames to ",
              config_.robot, " (session ", link_.session(), ")",
              config_.faults.any() ? ", with injected faults" : "");
    ctx_.health().set_state(bus::HealthState::kStarting, "waiting for STATE frames");
    ctx_.announce_ready();
    int64_t next_report = bus::monotonic_ns();
    while (!ctx_.shutdown().requested()) {
      udp_.wait_readable(1ms);
      if (const uint64_t answered_tick = drain(); answered_tick != kNone)
        await_command(answered_tick + 1);
      commands_.take_each([&](const lola_msgs::msg::JointCommand& m) { send(m); });
      const int64_t now = bus::monotonic_ns();
      watchdog(now);
      if (now >= next_report) {
        report();
        next_report = now + 50'000'000;
      }
    }
    report();
    const hp::BridgeCounters& c = link_.counters();
    const hp::LinkCounters& r = link_.robot_counters();
    const hp::UdpCounters& u = udp_.counters();
    log::info("link counters: states_fresh ", c.fresh, " states_lost ", c.lost, " states_late ",
              c.late, " states_reordered ", c.reordered, " states_duplicated ", c.duplicated,
              " states_corrupted ", c.corrupted, " states_wrong_version ", c.wrong_version,
              " repeats_held ", repeats_held_, " commands_sent ", c.commands_sent,
              " commands_resent ", resent_, " injected_dropped ", u.dropped,
              " injected_corrupted ", u.corrupted, " injected_duplicated ", u.duplicated,
              " injected_reordered ", u.reordered, " robot.commands_accepted ",
              r.commands_accepted, " robot.commands_lost ", r.commands_lost,
              " robot.commands_corrupted ", r.commands_corrupted, " robot.commands_duplicated ",
              r.commands_duplicated, " robot.commands_reordered ", r.commands_reordered,
              " robot.commands_late ", r.commands_late);
    log::info("latency STATE frame in -> device/state out: p50 ", latency_.quantile_us(0.5),
              " us, p99 ", latency_.quantile_us(0.99), " us over ", latency_.count(),
              " frames; rtt mean ", mean_rtt_us(), " us over ", link_.counters().rtt_samples);
    return 0;
  }

 private:
  static constexpr uint64_t kNone = UINT64_MAX;
  static constexpr int kCounters = 29;

  static hp::BridgeLinkConfig link_config(const BridgeNodeConfig& c) {
    hp::BridgeLinkConfig l;
    const bool lockstep = c.time_mode == "lockstep";
    l.stale_after_ns =
        static_cast<int64_t>((lockstep ? c.lockstep_stale_after_s : c.stale_after_s) * 1e9);
    l.late_after_ns = lockstep ? 0 : static_cast<int64_t>(c.late_after_s * 1e9);
    return l;
  }

  /// Reads every datagram there and publishes each fresh STATE frame once. Returns the tick
  /// of the newest fresh frame that still wants a command, or kNone.
  uint64_t drain() {
    uint64_t wanting = kNone;
    bool foreign = false;
    long n;
    while ((n = udp_.receive(rx_.data(), rx_.size(), &foreign)) >= 0) {
      const int64_t t_in = bus::monotonic_ns();
      if (foreign) continue;  // not the robot (counted by the endpoint: link.foreign)
      const std::size_t size = std::min(static_cast<std::size_t>(n), rx_.size());
      const hp::StateVerdict v = link_.receive(rx_.data(), size, t_in, frame_);
      if (v != hp::StateVerdict::kFresh) {
        const uint64_t bad = link_.counters().corrupted + link_.counters().wrong_version;
        if (v != hp::StateVerdict::kDuplicate && v != hp::StateVerdict::kReordered &&
            log::worth_logging(static_cast<int64_t>(bad)))
          log::warn("dropped a STATE frame: ", hp::to_string(v), " (", bad, " so far)");
        continue;
      }
      // The newest tick again (the robot re-sent it: lockstep resend, or a paused robot's
      // standby report) is published again only republish_after_s after its last
      // publication: enough for consumers that joined late, and consumers still working on
      // it do not get it twice from a lockstep resend.
      const bool repeat = published_any_ && frame_.header.tick == published_tick_;
      if (!repeat || t_in - published_ns_ >= republish_ns_) {
        to_message(frame_, state_msg_);
        state_out_.publish(state_msg_);
        latency_.add(bus::monotonic_ns() - t_in);
        ctx_.health().set_tick(frame_.header.tick);
        published_any_ = true;
        published_tick_ = frame_.header.tick;
        published_ns_ = t_in;
      } else {
        ++repeats_held_;
      }
      if (have_command_ && last_command_.state_tick == frame_.header.tick) {
        // The robot sent a tick again that was answered already (lockstep resend after a lost
        // COMMAND frame): the same command again, with a new sequence number.
        resend();
        wanting = kNone;
      } else if (!have_command_ || frame_.header.tick > last_command_.state_tick) {
        wanting = frame_.header.tick;
      }
    }
    return wanting;
  }

  /// The command for `tick` (answering STATE(tick - 1)), for at most the command wait;
  /// returns early when a datagram is there to read.
  void await_command(uint64_t tick) {
    const int64_t wait_ns = static_cast<int64_t>(
        (lockstep_ ? config_.lockstep_command_wait_s : config_.command_wait_s) * 1e9);
    // Realtime: a command that answers an earlier STATE frame (the loop took more than a
    // tick, as after a respawn) is taken too while the robot would still accept it; without
    // this, one slow round trip makes every later command too old for the tick wanted and
    // none is sent at all (a respawned bridge commanded nothing for 3 s).
    if (!lockstep_) {
      const auto age = static_cast<uint64_t>(config_.command_max_age_ticks);
      uint64_t oldest = tick > age ? tick - age : 1;
      if (have_command_) oldest = std::max(oldest, last_command_.header.tick + 1);
      tick = std::min(tick, oldest);
    }
    const int64_t deadline = bus::monotonic_ns() + wait_ns;
    while (!ctx_.shutdown().requested()) {
      const int64_t left = deadline - bus::monotonic_ns();
      if (left <= 0) return;
      const auto r = commands_.wait_for_tick(
          tick, std::chrono::nanoseconds(std::min<int64_t>(left, 1'000'000)), command_msg_);
      if (r == bus::WaitResult::kSample) {
        send(command_msg_);
        return;
      }
      if (r == bus::WaitResult::kShutdown) return;
      if (udp_.wait_readable(0ns)) return;
    }
  }

  void send(const lola_msgs::msg::JointCommand& m) {
    to_frame(m, last_command_);
    have_command_ = true;
    const std::size_t n =
        link_.encode_command(last_command_, bus::monotonic_ns(), tx_.data(), tx_.size());
    if (n > 0) udp_.send(tx_.data(), n);
  }

  void resend() {
    ++resent_;
    const std::size_t n =
        link_.encode_command(last_command_, bus::monotonic_ns(), tx_.data(), tx_.size());
    if (n > 0) udp_.send(tx_.data(), n);
  }

  void watchdog(int64_t now) {
    const bool stale = link_.stale(now);
    if (stale && state_ != bus::HealthState::kStale && link_.have_state()) {
      state_ = bus::HealthState::kStale;
      char reason[96];
      std::snprintf(reason, sizeof reason, "no STATE frame for %.3f s",
                    static_cast<double>(stale_ns_) * 1e-9);
      ctx_.health().set_state(state_, reason);
    } else if (!stale && state_ != bus::HealthState::kOk) {
      state_ = bus::HealthState::kOk;
      ctx_.health().set_state(state_, lockstep_ ? "lockstep" : "realtime");
    }
  }

  int64_t mean_rtt_us() const {
    const hp::BridgeCounters& c = link_.counters();
    return c.rtt_samples ? c.rtt_sum_ns / static_cast<int64_t>(c.rtt_samples) / 1000 : 0;
  }

  void report() {
    const hp::BridgeCounters& c = link_.counters();
    const hp::LinkCounters& r = link_.robot_counters();
    const hp::UdpCounters& u = udp_.counters();
    const int64_t v[kCounters] = {
        static_cast<int64_t>(c.fresh),         static_cast<int64_t>(c.lost),
        static_cast<int64_t>(c.late),          static_cast<int64_t>(c.reordered),
        static_cast<int64_t>(c.duplicated),    static_cast<int64_t>(c.corrupted),
        static_cast<int64_t>(c.wrong_version), static_cast<int64_t>(c.commands_sent),
        resent_,                               c.rtt_last_ns / 1000,
        c.rtt_min_ns / 1000,                   c.rtt_max_ns / 1000,
        mean_rtt_us(),                         latency_.quantile_us(0.5),
        latency_.quantile_us(0.99),            r.commands_accepted,
        r.commands_lost,                       r.commands_duplicated,
        r.commands_reordered,                  r.commands_late,
        r.commands_rejected,                   r.commands_corrupted,
        r.commands_wrong_version,              link_.robot_commands_missed(),
        static_cast<int64_t>(u.dropped),       static_cast<int64_t>(u.corrupted),
        static_cast<int64_t>(u.duplicated),    static_cast<int64_t>(u.reordered),
        static_cast<int64_t>(u.foreign)};
    for (int i = 0; i < kCounters; ++i)
      counters_[static_cast<std::size_t>(i)]->store(v[i], std::memory_order_relaxed);
  }

  bus::NodeContext& ctx_;
  const BridgeNodeConfig& config_;
  const bool lockstep_;
  hp::BridgeLink link_;
  hp::UdpEndpoint udp_;
  bus::Writer<lola_msgs::msg::DeviceStatePubSubType> state_out_;
  bus::Reader<lola_msgs::msg::JointCommandPubSubType> commands_;
  const int64_t stale_ns_;
  std::array<std::atomic<int64_t>*, kCounters> counters_{};
  bus::HealthState state_ = bus::HealthState::kStarting;

  hp::StateFrame frame_;
  hp::CommandFrame last_command_;
  bool have_command_ = false;
  int64_t resent_ = 0;
  bool published_any_ = false;
  uint64_t published_tick_ = 0;
  int64_t published_ns_ = 0;
  int64_t repeats_held_ = 0;  // repeated ticks not published again (republish_after_s)
  const int64_t republish_ns_ = static_cast<int64_t>(config_.republish_after_s * 1e9);
  lola_msgs::msg::DeviceState state_msg_{};
  lola_msgs::msg::JointCommand command_msg_{};
  std::array<uint8_t, hp::kMaxFrameSize> tx_{};
  std::array<uint8_t, 2048> rx_{};  // larger than any frame: an oversized one is seen as such
  LatencyHistogram latency_;
};

}  // namespace

int run_bridge_node(bus::NodeContext& ctx, const BridgeNodeConfig& config) {
  BridgeNode node(ctx, config);
  return node.run();
}

}  // namespace lola::hardware_bridge
