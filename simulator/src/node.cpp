#include "node.hpp"

#include <cmath>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/message_translators.hpp"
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

class SimulatorNode {
 public:
  SimulatorNode(bus::NodeContext& ctx, const model::Robot& robot, const SimNodeConfig& config)
      : ctx_(ctx),
        config_(config),
        lockstep_(config.device.time_mode == "lockstep"),
        paused_(config.device.start_paused),
        sim_(robot, config.physics),
        checker_(robot.model, config.device.commands),
        watchdog_(config.device.watchdog, config.physics.tick_s),
        state_out_(ctx.participant(), bus::topics::kDeviceState),
        truth_out_(ctx.participant(), bus::topics::kTruth),
        commands_(ctx.participant(), bus::topics::kDeviceCommand, ctx.shutdown(),
                  lockstep_ ? bus::profiles::kStream : bus::profiles::kStreamLatest),
        pushes_(ctx.participant(), bus::topics::kPush, ctx.shutdown()),
        control_(ctx.participant(), bus::topics::kSimControl, ctx.shutdown()),
        accepted_(ctx.health().counter("commands_accepted")),
        clamped_(ctx.health().counter("commands_clamped")),
        rejected_(ctx.health().counter("commands_rejected")),
        missed_(ctx.health().counter("commands_missed")),
        lockstep_timeouts_(ctx.health().counter("lockstep_timeouts")),
        pushes_applied_(ctx.health().counter("pushes_applied")),
        pushes_rejected_(ctx.health().counter("pushes_rejected")) {
    const int n = robot.model.joint_count();
    incoming_.position.resize(n);
    incoming_.velocity.resize(n);
    applied_.position = robot.description.nominal_posture();
    applied_.velocity = Eigen::VectorXd::Zero(n);
    ctx.health().watch("device_command", commands_.counters());
    ctx.health().watch("device_state", state_out_.counters());
  }

  int run() {
    ctx_.health().set_state(bus::HealthState::kOk, lockstep_ ? "lockstep" : "realtime");
    ctx_.announce_ready();
    if (lockstep_ && !wait_for_controller()) return 0;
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
      if (lockstep_) {
        wait_for_command(next);
      } else {
        timer.wait_next();
        take_commands(next);
      }
      apply_drive_mode(next);
      sim_.step();
      publish();
    }
    return 0;
  }

 private:
  /// Lockstep starts once a controller and a state reader are matched: tick 0 then reaches
  /// them (a VOLATILE sample written before the match would be lost, and the run with it).
  bool wait_for_controller() {
    log::info("lockstep: waiting for a device/command writer and a device/state reader");
    while (state_out_.matched() == 0 || commands_.matched() == 0) {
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
    state_out_.publish(state_msg_);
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
    const auto r = commands_.wait_for_tick(next, timeout, command_msg_);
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

  /// Realtime: the newest command that arrived; none for `next` is a miss once armed.
  void take_commands(uint64_t next) {
    bool got = false;
    commands_.take_each([&](const lola_msgs::msg::JointCommand& m) {
      got = true;
      command_msg_ = m;
    });
    if (got) consider(command_msg_, next);
    if ((!got || last_command_tick_ < next) &&
        watchdog_.state(next) != device::WatchdogState::kStandby)
      missed_.fetch_add(1);
  }

  void consider(const lola_msgs::msg::JointCommand& m, uint64_t now) {
    device::from_message(m, incoming_);
    const device::CommandCheck check = checker_.check(incoming_, now, applied_);
    if (!check.ok()) {
      const int64_t n = rejected_.fetch_add(1) + 1;
      if (log::worth_logging(n))
        log::warn("rejected device/command: ", check.reason.data(), " (", n, " so far)");
      last_reject_tick_ = now;
      ctx_.health().set_state(bus::HealthState::kDegraded,
                              std::string("rejected command: ") + check.reason.data());
      return;
    }
    if (check.verdict == device::CommandVerdict::kClamped) clamped_.fetch_add(1);
    accepted_.fetch_add(1);
    last_command_tick_ = applied_.tick;
    watchdog_.command_accepted(now);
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
  bool paused_;  // before the first RUN when device.start_paused, or after a PAUSE
  uint64_t paused_waits_ = 0;  // 10 ms waits while paused: the state is republished every 10th
  RobotSimulation sim_;
  device::CommandChecker checker_;
  device::DeviceWatchdog watchdog_;
  bus::Writer<lola_msgs::msg::DeviceStatePubSubType> state_out_;
  bus::Writer<lola_msgs::msg::GroundTruthPubSubType> truth_out_;
  bus::Reader<lola_msgs::msg::JointCommandPubSubType> commands_;
  bus::Reader<lola_msgs::msg::PushCommandPubSubType> pushes_;
  bus::Reader<lola_msgs::msg::SimControlPubSubType> control_;
  std::atomic<int64_t>& accepted_;
  std::atomic<int64_t>& clamped_;
  std::atomic<int64_t>& rejected_;
  std::atomic<int64_t>& missed_;
  std::atomic<int64_t>& lockstep_timeouts_;
  std::atomic<int64_t>& pushes_applied_;
  std::atomic<int64_t>& pushes_rejected_;

  lola_msgs::msg::DeviceState state_msg_{};
  lola_msgs::msg::GroundTruth truth_msg_{};
  lola_msgs::msg::JointCommand command_msg_{};
  device::JointSetpoints incoming_;
  device::JointSetpoints applied_;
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
