// hal: the boundary to the device (DESIGN.md sections 2, 5, 8).
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/device/state           DeviceState   raw device samples, 1 kHz
//   in   rt/lola/control/joint_command  JointCommand  from local_stabilizer_ik
//   out  rt/lola/sensors                SensorState   checked, calibrated, 1 kHz
//   out  rt/lola/device/command         JointCommand  checked commands, or the hal's own
//                                                     extrapolate / hold / damp commands
//   out  rt/lola/health                 Health        safety state and reason, counters
// Both inputs are handled on the middleware's receive thread (CallbackReader: a forwarded
// command costs no extra thread wake-up), serialized by one mutex. A device/state tick that
// does not continue the device's count is refused (samples_stray); a restarted device is
// believed after three samples of its new count (lola/device/tick_sequence.hpp).
#include "lola/bus/node.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>

#include "hal_config.hpp"
#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/message_translators.hpp"
#include "lola/device/tick_sequence.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "node.hpp"

namespace lola::hal {
namespace {

using namespace std::chrono_literals;
namespace valid = lola_msgs::msg::SensorState_Constants;

void from_message(const lola_msgs::msg::DeviceState& m, DeviceSample& s) {
  s.tick = m.tick();
  s.stamp_ns = m.stamp_ns();
  s.joint_position = Eigen::Map<const Eigen::VectorXd>(m.joint_position().data(), 24);
  s.joint_velocity = Eigen::Map<const Eigen::VectorXd>(m.joint_velocity().data(), 24);
  s.joint_torque = Eigen::Map<const Eigen::VectorXd>(m.joint_torque().data(), 24);
  s.imu_orientation_wxyz = Eigen::Map<const Eigen::Vector4d>(m.imu_orientation().data());
  s.imu_angular_velocity = Eigen::Map<const Eigen::Vector3d>(m.imu_angular_velocity().data());
  s.imu_linear_acceleration = Eigen::Map<const Eigen::Vector3d>(m.imu_linear_acceleration().data());
  for (int f = 0; f < 2; ++f) {
    s.fts[f].force = Eigen::Map<const Eigen::Vector3d>(m.foot_wrench()[f].force().data());
    s.fts[f].torque = Eigen::Map<const Eigen::Vector3d>(m.foot_wrench()[f].torque().data());
  }
}

void to_message(const SensorSample& s, lola_msgs::msg::SensorState& m) {
  m.tick(s.tick);
  m.stamp_ns(s.stamp_ns);
  m.valid(valid::VALID_JOINTS | valid::VALID_IMU | valid::VALID_FOOT_LEFT |
          valid::VALID_FOOT_RIGHT);
  Eigen::Map<Eigen::VectorXd>(m.joint_position().data(), 24) = s.joint_position;
  Eigen::Map<Eigen::VectorXd>(m.joint_velocity().data(), 24) = s.joint_velocity;
  Eigen::Map<Eigen::VectorXd>(m.joint_torque().data(), 24) = s.joint_torque;
  m.inclination() = {s.inclination[0], s.inclination[1]};
  m.inclination_rate() = {s.inclination_rate[0], s.inclination_rate[1]};
  m.imu_orientation() = {s.body_orientation.w(), s.body_orientation.x(), s.body_orientation.y(),
                         s.body_orientation.z()};
  Eigen::Map<Eigen::Vector3d>(m.imu_angular_velocity().data()) = s.body_angular_velocity;
  for (int f = 0; f < 2; ++f) {
    Eigen::Map<Eigen::Vector3d>(m.foot_wrench()[f].force().data()) = s.sole_wrench[f].force;
    Eigen::Map<Eigen::Vector3d>(m.foot_wrench()[f].torque().data()) = s.sole_wrench[f].torque;
    m.foot_contact()[f] = s.contact[f];
  }
  m.total_normal_force(s.total_normal_force);
}

void to_message(const device::JointSetpoints& s, uint32_t sequence,
                lola_msgs::msg::JointCommand& m) {
  m.tick(s.tick);
  m.stamp_ns(0);
  m.state_tick(s.state_tick);
  m.sequence_number(sequence);
  m.mode(s.mode);
  Eigen::Map<Eigen::VectorXd>(m.position().data(), 24) = s.position;
  Eigen::Map<Eigen::VectorXd>(m.velocity().data(), 24) = s.velocity;
}

class HalNode {
 public:
  HalNode(bus::NodeContext& ctx, const model::Robot& robot, const HalConfig& config)
      : ctx_(ctx),
        config_(config),
        converter_(robot, config.sensors),
        gate_(robot.model, config.commands, config.tick_s),
        sensors_out_(ctx.participant(), bus::topics::kSensors),
        command_out_(ctx.participant(), bus::topics::kDeviceCommand),
        samples_accepted_(ctx.health().counter("samples_accepted")),
        samples_rejected_(ctx.health().counter("samples_rejected")),
        samples_duplicate_(ctx.health().counter("samples_duplicate")),
        samples_stray_(ctx.health().counter("samples_stray")),
        commands_forwarded_(ctx.health().counter("commands_forwarded")),
        commands_rejected_(ctx.health().counter("commands_rejected")),
        commands_clamped_(ctx.health().counter("commands_clamped")),
        commands_synthesized_(ctx.health().counter("commands_synthesized")),
        controller_misses_(ctx.health().counter("controller_misses")) {
    const int n = robot.model.joint_count();
    for (auto* v : {&raw_.joint_position, &raw_.joint_velocity, &raw_.joint_torque,
                    &sample_.joint_position, &sample_.joint_velocity, &sample_.joint_torque})
      v->resize(n);
    for (auto* s : {&incoming_, &outgoing_}) {
      s->position.resize(n);
      s->velocity.resize(n);
    }
    const char* profile =
        config.time_mode == "lockstep" ? bus::profiles::kStream : bus::profiles::kStreamLatest;
    device_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::DeviceStatePubSubType>>(
        ctx.participant(), bus::topics::kDeviceState,
        [this](const lola_msgs::msg::DeviceState& m) { on_device_state(m); }, profile);
    control_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::JointCommandPubSubType>>(
        ctx.participant(), bus::topics::kJointCommand,
        [this](const lola_msgs::msg::JointCommand& m) { on_joint_command(m); }, profile);
    ctx.health().watch("device_state", device_in_->counters());
    ctx.health().watch("joint_command", control_in_->counters());
    ctx.health().watch("sensors", sensors_out_.counters());
    ctx.health().watch("device_command", command_out_.counters());
  }

  int run() {
    // READY once the device is matched: the consumers of `sensors` can start (a paused
    // device may send its first sample only later).
    while (device_in_->matched() == 0) {
      if (ctx_.shutdown().wait_for(5ms)) return 0;
    }
    ctx_.announce_ready();
    while (!ctx_.shutdown().wait_for(5ms))
      update_health();
    return 0;
  }

 private:
  void on_device_state(const lola_msgs::msg::DeviceState& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    from_message(m, raw_);
    // A tick that does not continue the device's count is refused (a second writer, a
    // reordered or replayed sample); a new count that keeps going is a restarted device.
    switch (ticks_.offer(raw_.tick)) {
      case device::TickSequence::Verdict::kStray: {
        log::warn_counted(samples_stray_, "refused device/state of tick ", raw_.tick,
                          ": the device's last tick is ", ticks_.last());
        snprintf(last_problem_.data(), last_problem_.size(),
                 "refused device/state: tick %llu does not follow %llu",
                 static_cast<unsigned long long>(raw_.tick),
                 static_cast<unsigned long long>(ticks_.last()));
        last_problem_ns_ = bus::monotonic_ns();
        return;
      }
      case device::TickSequence::Verdict::kRestart:
        log::warn("device tick went back from ", sample_.tick, " to ", raw_.tick,
                  ": device restarted, resynchronizing");
        converter_.reset();
        gate_.reset();
        break;
      default:
        break;
    }
    if (have_sample_ && raw_.tick == sample_.tick) {
      // A re-delivery, or a paused device reporting its standby state: the same sensors
      // again for consumers that joined late (they ignore a tick they answered); the
      // command gate already handled this tick.
      samples_duplicate_.fetch_add(1, std::memory_order_relaxed);
      sensors_out_.publish(sensors_msg_);
      return;
    }
    if (!converter_.convert(raw_, sample_)) {
      const int64_t n = samples_rejected_.fetch_add(1) + 1;
      if (log::worth_logging(n))
        log::warn("rejected device/state: ", converter_.reason(), " (", n, " so far)");
      snprintf(last_problem_.data(), last_problem_.size(), "rejected device/state: %s",
               converter_.reason());
      last_problem_ns_ = bus::monotonic_ns();
      // Nobody downstream sees this tick, so the hal answers it (hold by the miss rules): the
      // device is not left waiting, a lockstep one not for its timeout. Only the device's
      // next tick (after the last accepted or answered one): a stray sample of another tick
      // gets no answer.
      if (have_sample_ && raw_.tick == answered_tick_ + 1 &&
          gate_.on_rejected_device_tick(raw_.tick, outgoing_)) {
        answered_tick_ = raw_.tick;
        commands_synthesized_.fetch_add(1, std::memory_order_relaxed);
        forward();
      }
      return;
    }
    samples_accepted_.fetch_add(1, std::memory_order_relaxed);
    have_sample_ = true;
    answered_tick_ = sample_.tick;
    last_sample_ns_ = bus::monotonic_ns();
    to_message(sample_, sensors_msg_);
    sensors_out_.publish(sensors_msg_);
    ctx_.health().set_tick(sample_.tick);
    if (!gate_.has_idle_position()) gate_.set_idle_position(sample_.joint_position);
    if (gate_.on_device_tick(sample_.tick, outgoing_)) {
      if (gate_.mode() != GateMode::kIdle) controller_misses_.fetch_add(1, std::memory_order_relaxed);
      commands_synthesized_.fetch_add(1, std::memory_order_relaxed);
      forward();
    }
  }

  void on_joint_command(const lola_msgs::msg::JointCommand& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_sample_) return;  // nothing to check it against yet
    device::from_message(m, incoming_);
    const device::CommandCheck check = gate_.accept(incoming_, sample_.tick + 1, outgoing_);
    if (!check.ok()) {
      const int64_t n = commands_rejected_.fetch_add(1) + 1;
      if (log::worth_logging(n))
        log::warn("rejected control/joint_command: ", check.reason.data(), " (", n, " so far)");
      snprintf(last_problem_.data(), last_problem_.size(), "rejected joint command: %s",
               check.reason.data());
      last_problem_ns_ = bus::monotonic_ns();
      return;
    }
    // Forwarded, but not as commanded: the controller asked for more than the limits.
    if (check.verdict == device::CommandVerdict::kClamped)
      commands_clamped_.fetch_add(1, std::memory_order_relaxed);
    forward();
  }

  void forward() {
    to_message(outgoing_, ++sequence_, command_msg_);
    command_out_.publish(command_msg_);
    commands_forwarded_.fetch_add(1, std::memory_order_relaxed);
  }

  /// The safety state: stale > damp > hold > degraded > ok.
  void update_health() {
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t now = bus::monotonic_ns();
    const double since_sample_s = static_cast<double>(now - last_sample_ns_) * 1e-9;
    if (have_sample_ && since_sample_s > config_.device_stale_s) {
      ctx_.health().set_state(bus::HealthState::kStale, "no fresh device/state: nothing forwarded");
    } else if (gate_.mode() == GateMode::kDamping) {
      ctx_.health().set_state(bus::HealthState::kDamp, "no control/joint_command: device damping");
    } else if (gate_.mode() == GateMode::kHolding) {
      ctx_.health().set_state(bus::HealthState::kHold, "no control/joint_command: device holding");
    } else if (gate_.mode() == GateMode::kExtrapolating) {
      ctx_.health().set_state(bus::HealthState::kDegraded,
                              "control/joint_command late: extrapolating");
    } else if (now - last_problem_ns_ < 1000000000LL) {
      ctx_.health().set_state(bus::HealthState::kDegraded, last_problem_.data());
    } else if (have_sample_) {
      ctx_.health().set_state(bus::HealthState::kOk, gate_.mode() == GateMode::kIdle
                                                         ? "no controller yet: holding the posture"
                                                         : "");
    }
  }

  bus::NodeContext& ctx_;
  const HalConfig& config_;
  std::mutex mutex_;  // guards everything below (two receive callbacks and the health loop)
  SensorConverter converter_;
  CommandGate gate_;
  bus::Writer<lola_msgs::msg::SensorStatePubSubType> sensors_out_;
  bus::Writer<lola_msgs::msg::JointCommandPubSubType> command_out_;
  std::atomic<int64_t>& samples_accepted_;
  std::atomic<int64_t>& samples_rejected_;
  std::atomic<int64_t>& samples_duplicate_;
  std::atomic<int64_t>& samples_stray_;  // device/state ticks that did not continue the count
  device::TickSequence ticks_;
  std::atomic<int64_t>& commands_forwarded_;
  std::atomic<int64_t>& commands_rejected_;
  std::atomic<int64_t>& commands_clamped_;
  std::atomic<int64_t>& commands_synthesized_;
  std::atomic<int64_t>& controller_misses_;
  DeviceSample raw_;
  SensorSample sample_;
  device::JointSetpoints incoming_, outgoing_;
  lola_msgs::msg::SensorState sensors_msg_{};
  lola_msgs::msg::JointCommand command_msg_{};
  uint32_t sequence_ = 0;
  bool have_sample_ = false;
  uint64_t answered_tick_ = 0;  // the last device tick accepted, or rejected and answered by the gate
  int64_t last_sample_ns_ = 0;
  int64_t last_problem_ns_ = -(1LL << 62);
  std::array<char, 200> last_problem_{};
  // Declared last: destroyed first, so no callback runs on a half-destroyed node.
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::DeviceStatePubSubType>> device_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::JointCommandPubSubType>> control_in_;
};

}  // namespace

int run_hal_node(bus::NodeContext& ctx, const model::Robot& robot, const HalConfig& config) {
  HalNode node(ctx, robot, config);
  return node.run();
}

}  // namespace lola::hal
