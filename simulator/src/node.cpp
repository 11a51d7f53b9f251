#include "node.hpp"

#include <array>
#include <cmath>
#include <optional>
#include <random>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/message_translators.hpp"
#include "lola/hardware_bridge/translators.hpp"
#include "lola/hardware_protocol/link.hpp"
#include "lola/hardware_protocol/udp_endpoint.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/PushCommandPubSubTypes.h"
#include "lola_msgs/msg/SimControlPubSubTypes.h"
#include "translators.hpp"

namespace lola::sim {
namespace {

using namespace std::chrono_literals;
namespace status = lola_msgs::msg::DeviceState_Constants;
namespace control = lola_msgs::msg::SimControl_Constants;
namespace hp = lola::hardware_protocol;

hp::RobotLinkConfig robot_link_config(const DeviceNodeConfig& d, double tick_s) {
  hp::RobotLinkConfig c;
  c.max_age_ticks = static_cast<uint64_t>(d.commands.max_age_ticks);
  c.max_lead_ticks = static_cast<uint64_t>(d.commands.max_lead_ticks);
  // The same rounding as lola::device::DeviceWatchdog, so both say the same.
  c.hold_after_ticks = static_cast<uint64_t>(d.watchdog.hold_after_s / tick_s + 0.5);
  c.damp_after_ticks = static_cast<uint64_t>(d.watchdog.damp_after_s / tick_s + 0.5);
  return c;
}

class SimulatorNode {
 public:
  SimulatorNode(bus::NodeContext& ctx, const model::Robot& robot, const SimNodeConfig& config)
      : ctx_(ctx),
        config_(config),
        lockstep_(config.device.time_mode == "lockstep"),
        udp_(config.device.link.device != "dds"),
        paused_(config.device.start_paused),
        sim_(robot, config.physics),
        checker_(robot.model, config.device.commands),
        watchdog_(config.device.watchdog, config.physics.tick_s),
        truth_out_(ctx.participant(), bus::topics::kTruth),
        pushes_(ctx.participant(), bus::topics::kPush, ctx.shutdown()),
        control_(ctx.participant(), bus::topics::kSimControl, ctx.shutdown()),
        accepted_(ctx.health().counter("commands_accepted")),
        clamped_(ctx.health().counter("commands_clamped")),
        rejected_(ctx.health().counter("commands_rejected")),
        stale_(ctx.health().counter("commands_stale")),
        missed_(ctx.health().counter("commands_missed")),
        lockstep_timeouts_(ctx.health().counter("lockstep_timeouts")),
        pushes_applied_(ctx.health().counter("pushes_applied")),
        pushes_rejected_(ctx.health().counter("pushes_rejected")),
        robot_link_(robot_link_config(config.device, config.physics.tick_s)) {
    const int n = robot.model.joint_count();
    incoming_.position.resize(n);
    incoming_.velocity.resize(n);
    applied_.position = robot.description.nominal_posture();
    applied_.velocity = Eigen::VectorXd::Zero(n);
    checked_ = applied_;
    if (udp_) {
      open_link();
    } else {
      state_out_.emplace(ctx.participant(), bus::topics::kDeviceState);
      commands_.emplace(ctx.participant(), bus::topics::kDeviceCommand, ctx.shutdown(),
                        lockstep_ ? bus::profiles::kStream : bus::profiles::kStreamLatest);
      ctx.health().watch("device_command", commands_->counters());
      ctx.health().watch("device_state", state_out_->counters());
    }
  }

  int run() {
    ctx_.health().set_state(bus::HealthState::kOk, lockstep_ ? "lockstep" : "realtime");
    ctx_.announce_ready();
    if (lockstep_ && !udp_ && !wait_for_controller()) return 0;
    bus::PeriodicTimer timer(
        std::chrono::nanoseconds(static_cast<int64_t>(config_.physics.tick_s * 1e9)));
    publish();
    while (!ctx_.shutdown().requested()) {
      handle_control();
      if (shutdown_requested_) break;
      if (paused_) {
        // A device in standby keeps reporting its state, so that consumers that start
        // later learn the tick (the same tick: nothing advances).
        ctx_.shutdown().wait_for(10ms);
        if (++paused_waits_ % 10 == 0) publish();
        continue;
      }
      handle_pushes();
      const uint64_t next = sim_.tick() + 1;
      if (lockstep_ && udp_) {
        wait_for_frame(next);
      } else if (lockstep_) {
        wait_for_command(next);
      } else if (udp_) {
        timer.wait_next();
        take_frames(next);
      } else {
        timer.wait_next();
        take_commands(next);
      }
      apply_drive_mode(next);
      sim_.step();
      publish();
    }
    if (udp_) log_link_counters();
    return 0;
  }

 private:
  /// Lockstep starts once a controller and a state reader are matched: tick 0 then reaches
  /// them (a VOLATILE sample written before the match would be lost, and the run with it).
  bool wait_for_controller() {
    log::info("lockstep: waiting for a device/command writer and a device/state reader");
    while (state_out_->matched() == 0 || commands_->matched() == 0) {
      if (ctx_.shutdown().wait_for(5ms)) return false;
    }
    log::info("lockstep: controller matched, starting at tick ", sim_.tick());
    return true;
  }

  int64_t stamp_ns(uint64_t tick) const {
    return static_cast<int64_t>(
        std::llround(static_cast<double>(tick) * config_.physics.tick_s * 1e9));
  }

  void publish() {
    const uint64_t tick = sim_.tick();
    uint32_t bits = status::STATUS_SIMULATED;
    if (drive_mode_ == DriveMode::kHold) bits |= status::STATUS_HOLDING;
    if (drive_mode_ == DriveMode::kDamp) bits |= status::STATUS_DAMPING;
    to_message(sim_.readings(), stamp_ns(tick), bits, static_cast<uint32_t>(missed_.load()),
               state_msg_);
    if (udp_)
      send_state();
    else
      state_out_->publish(state_msg_);
    if (config_.device.publish_truth) {
      to_message(sim_.truth(), stamp_ns(tick), truth_msg_);
      truth_out_.publish(truth_msg_);
    }
    ctx_.health().set_tick(tick);
  }

  /// Lockstep: the command for `next` (or a timeout).
  void wait_for_command(uint64_t next) {
    const auto timeout =
        std::chrono::nanoseconds(static_cast<int64_t>(config_.device.lockstep_timeout_s * 1e9));
    const auto r = wait_for_command_sample(next, timeout);
    if (r == bus::WaitResult::kSample) {
      consider(command_msg_, next);
    } else if (r == bus::WaitResult::kTimeout) {
      const int64_t n = lockstep_timeouts_.fetch_add(1) + 1;
      if (log::worth_logging(n))
        log::warn("lockstep: no command for tick ", next, " within ",
                  config_.device.lockstep_timeout_s, " s; advancing on the last one (", n,
                  " timeouts so far)");
    }
  }

  /// Lockstep: the first command with a tick in [next, next + max_lead_ticks] into
  /// command_msg_ (or the last one returned, if its tick is in that window). Not
  /// bus::Reader::wait_for_tick: that keeps returning the newest sample ever taken while its
  /// tick is >= next, so one command from the far future (a stray writer's) would be returned,
  /// and refused, at every tick while the real commands went by unseen. Here a command beyond
  /// the window is refused and counted once, and dropped.
  bus::WaitResult wait_for_command_sample(uint64_t next, std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    const uint64_t last = next + static_cast<uint64_t>(config_.device.commands.max_lead_ticks);
    if (have_last_returned_ && last_returned_.tick() >= next && last_returned_.tick() <= last) {
      command_msg_ = last_returned_;
      return bus::WaitResult::kSample;
    }
    for (;;) {
      // Every command that has arrived, the newest in the window kept: two answers to one
      // state (the hal's hold while no controller answered yet, then the controller's) apply
      // the later one, as the UDP path does with the frames it reads at once.
      bool found = false;
      while (commands_->take_one(incoming_msg_)) {
        if (incoming_msg_.tick() < next) {  // its tick has passed: dropped, counted
          stale_.fetch_add(1);
          continue;
        }
        if (incoming_msg_.tick() > last) {
          consider(incoming_msg_, next);  // refused ("from the future") and counted
          continue;
        }
        // Each one is checked, not only the newest: a bad command that a good one followed
        // would go unseen and uncounted, and a bad one after the good one (a stray writer's)
        // would leave the tick without a command.
        if (!passes_checks(incoming_msg_, next)) continue;
        command_msg_ = incoming_msg_;
        found = true;
      }
      if (found) {
        last_returned_ = command_msg_;
        have_last_returned_ = true;
        return bus::WaitResult::kSample;
      }
      const bus::WaitResult r = commands_->wait(deadline - std::chrono::steady_clock::now());
      if (r != bus::WaitResult::kSample) return r;
    }
  }

  /// Realtime: the newest command that arrived; none for `next` is a miss once armed.
  void take_commands(uint64_t next) {
    bool got = false;
    commands_->take_each([&](const lola_msgs::msg::JointCommand& m) {
      got = true;
      command_msg_ = m;
    });
    if (got) consider(command_msg_, next);
    if ((!got || last_command_tick_ < next) &&
        watchdog_.state(next) != device::WatchdogState::kStandby)
      missed_.fetch_add(1);
  }

  /// True if the command passes the checks at `now` (nothing applied); else refused and counted.
  bool passes_checks(const lola_msgs::msg::JointCommand& m, uint64_t now) {
    device::from_message(m, incoming_);
    checked_ = applied_;  // same sizes: no allocation
    const device::CommandCheck check = checker_.check(incoming_, now, checked_);
    if (!check.ok()) refuse(check, now);
    return check.ok();
  }

  void refuse(const device::CommandCheck& check, uint64_t now) {
    const int64_t n = rejected_.fetch_add(1) + 1;
    if (log::worth_logging(n))
      log::warn("rejected device/command: ", check.reason.data(), " (", n, " so far)");
    last_reject_tick_ = now;
    ctx_.health().set_state(bus::HealthState::kDegraded,
                            std::string("rejected command: ") + check.reason.data());
  }

  /// True if the command passed the checks and is now applied.
  bool consider(const lola_msgs::msg::JointCommand& m, uint64_t now) {
    device::from_message(m, incoming_);
    const device::CommandCheck check = checker_.check(incoming_, now, applied_);
    if (!check.ok()) {
      refuse(check, now);
      return false;
    }
    if (check.verdict == device::CommandVerdict::kClamped) clamped_.fetch_add(1);
    accepted_.fetch_add(1);
    last_command_tick_ = applied_.tick;
    watchdog_.command_accepted(now);
    return true;
  }

  // --- The wire protocol over UDP (device.link.device = udp://HOST:PORT) -------------------
  // The robot's rules (docs/hardware_protocol.md section 7) are lola::hardware_protocol::
  // RobotLink's; a command that passes them goes through the same consider() as a
  // device/command sample, so both paths check and apply commands alike.

  void open_link() {
    const DeviceLinkConfig& c = config_.device.link;
    link_.open(hp::parse_udp_address(c.device), hp::parse_udp_address(c.controller), c.faults);
    std::random_device entropy;
    session_ = entropy();
    sequence_ = entropy();
    epoch_ns_ = bus::monotonic_ns();
    log::info("device: wire protocol v", hp::kVersion, " on udp ", c.device, " (local port ",
              link_.local_port(), "), STATE frames to ", c.controller,
              c.faults.any() ? " with injected faults" : "");
    auto& h = ctx_.health();
    link_counters_ = {&h.counter("link.states_sent"),          &h.counter("link.commands_lost"),
                      &h.counter("link.commands_duplicated"),  &h.counter("link.commands_reordered"),
                      &h.counter("link.commands_late"),        &h.counter("link.commands_corrupted"),
                      &h.counter("link.commands_wrong_version"), &h.counter("link.injected_dropped"),
                      &h.counter("link.injected_corrupted"),   &h.counter("link.injected_duplicated"),
                      &h.counter("link.injected_reordered"),   &h.counter("link.resends")};
  }

  void log_link_counters() const {
    const hp::LinkCounters& l = robot_link_.counters();
    const hp::UdpCounters& u = link_.counters();
    log::info("link counters: states_sent ", u.sent, " injected_dropped ", u.dropped,
              " injected_corrupted ", u.corrupted, " injected_duplicated ", u.duplicated,
              " injected_reordered ", u.reordered, " resends ", resends_, " commands_accepted ",
              l.commands_accepted, " commands_lost ", l.commands_lost, " commands_duplicated ",
              l.commands_duplicated, " commands_reordered ", l.commands_reordered,
              " commands_late ", l.commands_late, " commands_rejected ", l.commands_rejected,
              " commands_corrupted ", l.commands_corrupted, " commands_wrong_version ",
              l.commands_wrong_version, " commands_missed ", robot_link_.commands_missed());
  }

  int64_t robot_ns() const { return bus::monotonic_ns() - epoch_ns_; }

  /// STATE(tick) from state_msg_ (a new sequence number each time, also for a resend).
  void send_state() {
    hardware_bridge::to_frame(state_msg_, state_frame_);
    state_frame_.header.session = session_;
    state_frame_.header.sequence = sequence_++;
    robot_link_.fill(state_frame_, robot_ns());
    const std::size_t n = hp::encode(state_frame_, tx_.data(), tx_.size());
    link_.send(tx_.data(), n);
    const hp::LinkCounters& l = robot_link_.counters();
    const hp::UdpCounters& u = link_.counters();
    const int64_t values[] = {static_cast<int64_t>(u.sent), l.commands_lost, l.commands_duplicated,
                              l.commands_reordered, l.commands_late, l.commands_corrupted,
                              l.commands_wrong_version, static_cast<int64_t>(u.dropped),
                              static_cast<int64_t>(u.corrupted),
                              static_cast<int64_t>(u.duplicated),
                              static_cast<int64_t>(u.reordered), resends_};
    for (std::size_t i = 0; i < link_counters_.size(); ++i)
      link_counters_[i]->store(values[i], std::memory_order_relaxed);
  }

  /// Reads every COMMAND frame there at tick `now`; true if one for a tick >= now was applied.
  bool receive_frames(uint64_t now) {
    bool answered = false;
    bool foreign = false;
    long n;
    while ((n = link_.receive(rx_.data(), rx_.size(), &foreign)) >= 0) {
      const std::size_t size = std::min(static_cast<std::size_t>(n), rx_.size());
      const hp::CommandVerdict v = robot_link_.receive(rx_.data(), size, foreign, now, frame_in_);
      if (v == hp::CommandVerdict::kTooEarly) rejected_.fetch_add(1);
      if (v != hp::CommandVerdict::kCandidate) continue;
      hardware_bridge::to_message(frame_in_, command_msg_);
      if (consider(command_msg_, now)) {
        robot_link_.accept(frame_in_, now, robot_ns());
        if (frame_in_.header.tick >= now) answered = true;
      } else {
        robot_link_.reject();
      }
    }
    return answered;
  }

  /// Realtime over UDP: the frames that arrived; none for `next` is a miss once armed.
  void take_frames(uint64_t next) {
    receive_frames(next);
    robot_link_.begin_tick(next);
    missed_.store(robot_link_.commands_missed());
  }

  /// Lockstep over UDP: the COMMAND frame answering STATE(next - 1), i.e. one for tick
  /// >= next. STATE(next - 1) is sent again every lockstep_resend_s meanwhile (a lost frame
  /// costs that, not the timeout). Before the first accepted command (the controller is not
  /// up yet) it waits without a timeout, as the DDS path waits for a matched controller; after
  /// it, lockstep_timeout_s as on the DDS path: the tick advances on the last command.
  void wait_for_frame(uint64_t next) {
    const int64_t timeout_ns = static_cast<int64_t>(config_.device.lockstep_timeout_s * 1e9);
    const int64_t resend_ns = static_cast<int64_t>(config_.device.link.lockstep_resend_s * 1e9);
    const int64_t start = bus::monotonic_ns();
    int64_t resend_at = start + resend_ns;
    while (!ctx_.shutdown().requested()) {
      if (receive_frames(next)) return;
      const int64_t now = bus::monotonic_ns();
      if (robot_link_.has_command() && now - start >= timeout_ns) {
        const int64_t n = lockstep_timeouts_.fetch_add(1) + 1;
        if (log::worth_logging(n))
          log::warn("lockstep: no command frame for tick ", next, " within ",
                    config_.device.lockstep_timeout_s, " s; advancing on the last one (", n,
                    " timeouts so far)");
        return;
      }
      if (now >= resend_at) {
        ++resends_;
        send_state();
        resend_at = now + resend_ns;
      }
      const int64_t until = std::min(resend_at, robot_link_.has_command() ? start + timeout_ns
                                                                          : resend_at);
      link_.wait_readable(std::chrono::nanoseconds(std::clamp<int64_t>(until - now, 0, 5'000'000)));
    }
  }

  /// The watchdog overrides the commanded mode when commands stop.
  void apply_drive_mode(uint64_t next) {
    DriveMode mode = DriveMode::kPosition;
    switch (watchdog_.state(next)) {
      case device::WatchdogState::kStandby:
        mode = DriveMode::kPosition;
        break;  // holds the reset posture
      case device::WatchdogState::kCommanded:
        mode = applied_.mode == static_cast<uint8_t>(device::DriveCommandMode::kHold)
                   ? DriveMode::kHold
               : applied_.mode == static_cast<uint8_t>(device::DriveCommandMode::kDamp)
                   ? DriveMode::kDamp
                   : DriveMode::kPosition;
        break;
      case device::WatchdogState::kHolding:
        mode = DriveMode::kHold;
        break;
      case device::WatchdogState::kDamping:
        mode = DriveMode::kDamp;
        break;
    }
    if (mode != drive_mode_) {
      log::info("drives: ",
                mode == DriveMode::kPosition ? "position"
                : mode == DriveMode::kHold   ? "hold"
                                             : "damp",
                " at tick ", next);
      if (mode == DriveMode::kHold && watchdog_.state(next) == device::WatchdogState::kHolding)
        ctx_.health().set_state(bus::HealthState::kHold,
                                "no device/command: holding the last command");
      else if (mode == DriveMode::kDamp && watchdog_.state(next) == device::WatchdogState::kDamping)
        ctx_.health().set_state(bus::HealthState::kDamp, "no device/command: damping");
      else
        ctx_.health().set_state(bus::HealthState::kOk, lockstep_ ? "lockstep" : "realtime");
    } else if (mode == DriveMode::kPosition && last_reject_tick_ + 1000 == next) {
      ctx_.health().set_state(bus::HealthState::kOk,
                              lockstep_ ? "lockstep" : "realtime");  // 1 s without a reject
    }
    drive_mode_ = mode;
    sim_.set_targets(mode, applied_.position, applied_.velocity);
  }

  void handle_pushes() {
    pushes_.take_each([&](const lola_msgs::msg::PushCommand& m) {
      Push p;
      p.link = m.link().to_string();
      p.point = Eigen::Vector3d(m.point()[0], m.point()[1], m.point()[2]);
      p.force = Eigen::Vector3d(m.force()[0], m.force()[1], m.force()[2]);
      p.start_tick = m.start_tick();
      const char* problem = nullptr;
      if (!p.point.allFinite() || !p.force.allFinite() || !std::isfinite(m.duration_s()))
        problem = "not finite";
      else if (p.force.norm() > config_.device.max_push_force)
        problem = "force above device.max_push_force";
      else if (m.duration_s() <= 0.0 || m.duration_s() > config_.device.max_push_duration_s)
        problem = "duration out of range";
      if (!problem) {
        p.duration_ticks =
            static_cast<uint64_t>(std::llround(m.duration_s() / config_.physics.tick_s));
        try {
          sim_.add_push(p);
          pushes_applied_.fetch_add(1);
          log::info("push ", m.id(), ": ", p.force.transpose(), " N on ", p.link, " from tick ",
                    p.start_tick, " for ", p.duration_ticks, " ticks");
          return;
        } catch (const std::invalid_argument& e) {
          log::warn("rejected push ", m.id(), ": ", e.what());
          pushes_rejected_.fetch_add(1);
          return;
        }
      }
      log::warn("rejected push ", m.id(), ": ", problem);
      pushes_rejected_.fetch_add(1);
    });
  }

  void handle_control() {
    control_.take_each([&](const lola_msgs::msg::SimControl& m) {
      if (m.sequence_number() == last_control_sequence_ && have_control_)
        return;  // latched re-delivery
      have_control_ = true;
      last_control_sequence_ = m.sequence_number();
      switch (m.command()) {
        case control::RUN:
          if (paused_) {
            paused_ = false;
            log::info("sim/control: run from tick ", sim_.tick());
            publish();  // again: a reader matched after the first one still gets this tick
          }
          break;
        case control::PAUSE:
          paused_ = true;
          log::info("sim/control: pause at tick ", sim_.tick());
          break;
        case control::RESET:
          sim_.reset(sim_.robot().description.nominal_posture());
          applied_.position = sim_.robot().description.nominal_posture();
          applied_.velocity.setZero();
          watchdog_.reset();
          robot_link_.reset();
          last_command_tick_ = 0;
          log::info("sim/control: reset to the nominal posture, tick 0");
          publish();
          break;
        case control::SHUTDOWN:
          shutdown_requested_ = true;
          log::info("sim/control: shutdown");
          break;
        default:
          log::warn("sim/control: unknown command ", static_cast<int>(m.command()), " ignored");
      }
    });
  }

  bus::NodeContext& ctx_;
  const SimNodeConfig& config_;
  const bool lockstep_;
  const bool udp_;  // the wire protocol over UDP instead of the DDS device topics
  bool paused_;  // before the first RUN when device.start_paused, or after a PAUSE
  uint64_t paused_waits_ = 0;  // 10 ms waits while paused: the state is republished every 10th
  RobotSimulation sim_;
  device::CommandChecker checker_;
  device::DeviceWatchdog watchdog_;
  std::optional<bus::Writer<lola_msgs::msg::DeviceStatePubSubType>> state_out_;  // DDS device
  bus::Writer<lola_msgs::msg::GroundTruthPubSubType> truth_out_;
  std::optional<bus::Reader<lola_msgs::msg::JointCommandPubSubType>> commands_;  // DDS device
  lola_msgs::msg::JointCommand last_returned_{};  // wait_for_command_sample's last answer
  bool have_last_returned_ = false;
  bus::Reader<lola_msgs::msg::PushCommandPubSubType> pushes_;
  bus::Reader<lola_msgs::msg::SimControlPubSubType> control_;
  std::atomic<int64_t>& accepted_;
  std::atomic<int64_t>& clamped_;
  std::atomic<int64_t>& rejected_;
  std::atomic<int64_t>& stale_;  // lockstep: commands for a tick already passed, dropped unread
  std::atomic<int64_t>& missed_;
  std::atomic<int64_t>& lockstep_timeouts_;
  std::atomic<int64_t>& pushes_applied_;
  std::atomic<int64_t>& pushes_rejected_;
  // UDP device
  hp::RobotLink robot_link_;
  hp::UdpEndpoint link_;
  hp::StateFrame state_frame_;
  hp::CommandFrame frame_in_;
  std::array<uint8_t, hp::kMaxFrameSize> tx_{};
  std::array<uint8_t, 2048> rx_{};  // larger than any frame: an oversized one is seen as such
  uint32_t session_ = 0, sequence_ = 0;
  int64_t epoch_ns_ = 0;  // the robot clock's zero (echo delays)
  int64_t resends_ = 0;   // lockstep: STATE frames sent again
  std::array<std::atomic<int64_t>*, 12> link_counters_{};

  lola_msgs::msg::DeviceState state_msg_{};
  lola_msgs::msg::GroundTruth truth_msg_{};
  lola_msgs::msg::JointCommand command_msg_{};
  lola_msgs::msg::JointCommand incoming_msg_{};  // wait_for_command_sample: a sample being read
  device::JointSetpoints incoming_;
  device::JointSetpoints applied_;
  device::JointSetpoints checked_;  // passes_checks()' scratch copy of applied_
  DriveMode drive_mode_ = DriveMode::kPosition;
  uint64_t last_command_tick_ = 0;
  uint64_t last_reject_tick_ = 0;
  uint32_t last_control_sequence_ = 0;
  bool have_control_ = false;
  bool shutdown_requested_ = false;
};

}  // namespace

int run_simulator_node(bus::NodeContext& ctx, const model::Robot& robot,
                       const SimNodeConfig& config) {
  SimulatorNode node(ctx, robot, config);
  return node.run();
}

}  // namespace lola::sim
