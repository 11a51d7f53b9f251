// local_stabilizer_ik: w_mod -> hybrid force/position control -> whole-body IK -> q_d, qdot_d
// at every device tick (DESIGN.md sections 4, 5).
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/sensors               SensorState           from the hal, 1 kHz: each sample
//                                                            of tick k is answered at once
//   in   rt/lola/plan                  WalkingPlan           w_id, latched; PlanFollower
//                                                            switches revisions at their tick
//   in   rt/lola/stabilizer            StabilizerOutput      Delta w (u, Gamma), ~50 Hz, from
//                                                            its apply_tick (optional)
//   in   rt/lola/estimate              InclinationEstimate   observer, 1 kHz: phi, phidot
//                                                            when fresh, else the hal's phi_m
//                                                            (optional)
//   out  rt/lola/control/joint_command JointCommand          tick k + 1, state_tick k
//   out  rt/lola/control/modification  ExecutedModification  at each touchdown (actual sole
//                                                            pose) and every
//                                                            modification_period_s: fade,
//                                                            executed Delta x_com, feet offsets
//   out  rt/lola/health                Health                state, counters
// Every input is handled on the middleware's receive thread (CallbackReader: the command
// leaves within the callback of its sample), serialized by one mutex. Neither the stabilizer
// nor the estimate is needed for READY: without them w_mod = w_id (StabilizerModification
// does nothing before its first command) and the inclination is the hal's phi_m.
// Lockstep: while a stabilizer (observer) is matched, a sample whose command tick is an
// apply_tick of the stabilizer's grid (tick + stabilizer_delay_ticks, ticks divisible by
// stabilizer_period_ticks) without its output yet (whose estimate has not come yet) is held
// back and answered when that input arrives, or after lockstep_wait_s (counted,
// lockstep_waits_timed_out): the run is then the same whatever the processes' timing.
// The planner is not in the chain either: while it is matched, a sample is also held back
// after a touchdown until a plan answers it (WalkingPlan.touchdowns_answered), and from the
// plan's next_replan_tick on until the scheduled revision is here, so every revision arrives
// before its start tick (replan_lead_s ahead: the observer and the mpc_stabilizer get the
// same sample with that margin).
//
// Per sample: w_id(k + 1) -> to_task_targets -> StabilizerModification::apply (+ Delta w)
// -> LocalStabilizerIk::step.
//
// Resynchronization: at the first sample, after the device tick went back (a simulator
// reset) and after a gap of resync_gap_s without commands (this process was stalled and the
// hal held the robot), the controller restarts from the measured posture and blends to w_mod
// (LocalStabilizerIk::resynchronize), so the first command is the posture the robot has.
#include "node.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/sensor_state_check.hpp"
#include "lola/local_stabilizer_ik/pattern_targets.hpp"
#include "lola/local_stabilizer_ik/stabilizer_messages.hpp"
#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"
#include "lola/local_stabilizer_ik/touchdown_detector.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/InclinationEstimatePubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/StabilizerOutputPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace lola::local_stabilizer_ik {
namespace {

using namespace std::chrono_literals;
namespace valid = lola_msgs::msg::SensorState_Constants;

void from_message(const lola_msgs::msg::SensorState& m, SensorInput& s) {
  const int n = static_cast<int>(s.joint_position.size());
  s.joint_position = Eigen::Map<const Eigen::VectorXd>(m.joint_position().data(), n);
  s.inclination = {m.inclination()[0], m.inclination()[1]};
  s.inclination_rate = {m.inclination_rate()[0], m.inclination_rate()[1]};
  s.inclination_valid = (m.valid() & valid::VALID_IMU) != 0;
  s.body_orientation = Eigen::Quaterniond(m.imu_orientation()[0], m.imu_orientation()[1],
                                          m.imu_orientation()[2], m.imu_orientation()[3]);
  s.body_orientation_valid = s.inclination_valid;
  const uint32_t foot_bits[2] = {valid::VALID_FOOT_LEFT, valid::VALID_FOOT_RIGHT};
  for (int f = 0; f < 2; ++f) {
    s.sole_wrench[f].force = Eigen::Map<const Eigen::Vector3d>(m.foot_wrench()[f].force().data());
    s.sole_wrench[f].torque = Eigen::Map<const Eigen::Vector3d>(m.foot_wrench()[f].torque().data());
    s.sole_wrench_valid[f] = (m.valid() & foot_bits[f]) != 0;
    s.contact[f] = m.foot_contact()[f];
  }
}

class LocalStabilizerIkNode {
 public:
  LocalStabilizerIkNode(bus::NodeContext& ctx, const model::Robot& robot, const NodeConfig& config)
      : ctx_(ctx),
        config_(config),
        controller_(robot, config.algorithm),
        modification_(config.modification, robot, config.algorithm.tick_s),
        touchdowns_detector_(robot),
        resync_gap_ticks_(static_cast<uint64_t>(std::llround(config.resync_gap_s / config.algorithm.tick_s))),
        modification_period_ticks_(static_cast<uint64_t>(
            std::max(1LL, std::llround(config.modification_period_s / config.algorithm.tick_s)))),
        estimate_stale_ticks_(
            static_cast<uint64_t>(std::llround(config.estimate_stale_s / config.algorithm.tick_s))),
        command_out_(ctx.participant(), bus::topics::kJointCommand),
        modification_out_(ctx.participant(), bus::topics::kModification),
        commands_published_(ctx.health().counter("commands_published")),
        samples_without_plan_(ctx.health().counter("samples_without_plan")),
        samples_invalid_(ctx.health().counter("samples_invalid")),
        samples_stray_(ctx.health().counter("samples_stray")),
        resyncs_(ctx.health().counter("resyncs")),
        plans_accepted_(ctx.health().counter("plans_accepted")),
        plans_refused_(ctx.health().counter("plans_refused")),
        plans_late_(ctx.health().counter("plans_late")),
        touchdowns_(ctx.health().counter("touchdowns")),
        lockstep_waits_timed_out_(ctx.health().counter("lockstep_waits_timed_out")),
        compute_us_max_(ctx.health().counter("compute_us_max")),
        stabilizer_accepted_(ctx.health().counter("stabilizer_accepted")),
        stabilizer_rejected_(ctx.health().counter("stabilizer_rejected")),
        stabilizer_stale_(ctx.health().counter("stabilizer_stale")),
        stabilizer_late_(ctx.health().counter("stabilizer_late")),
        stabilizer_clamped_(ctx.health().counter("stabilizer_clamped")),
        stabilizer_targets_ignored_(ctx.health().counter("stabilizer_targets_ignored")),
        estimates_used_(ctx.health().counter("estimates_used")),
        estimates_stale_(ctx.health().counter("estimates_stale")) {
    sensors_.joint_position = Eigen::VectorXd::Zero(robot.model.joint_count());
    const char* profile =
        config.time_mode == "lockstep" ? bus::profiles::kStream : bus::profiles::kStreamLatest;
    plan_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>>(
        ctx.participant(), bus::topics::kPlan,
        [this](const lola_msgs::msg::WalkingPlan& m) { on_plan(m); });
    stabilizer_in_ =
        std::make_unique<bus::CallbackReader<lola_msgs::msg::StabilizerOutputPubSubType>>(
            ctx.participant(), bus::topics::kStabilizer,
            [this](const lola_msgs::msg::StabilizerOutput& m) { on_stabilizer(m); });
    estimate_in_ =
        std::make_unique<bus::CallbackReader<lola_msgs::msg::InclinationEstimatePubSubType>>(
            ctx.participant(), bus::topics::kEstimate,
            [this](const lola_msgs::msg::InclinationEstimate& m) { on_estimate(m); }, profile);
    // Last: its callback reads the other readers (inputs_ready()), which must exist by then.
    sensors_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>>(
        ctx.participant(), bus::topics::kSensors,
        [this](const lola_msgs::msg::SensorState& m) { on_sensors(m); }, profile);
    ctx.health().watch("sensors", sensors_in_->counters());
    ctx.health().watch("plan", plan_in_->counters());
    ctx.health().watch("stabilizer", stabilizer_in_->counters());
    ctx.health().watch("estimate", estimate_in_->counters());
    ctx.health().watch("joint_command", command_out_.counters());
    ctx.health().watch("modification", modification_out_.counters());
  }

  ~LocalStabilizerIkNode() {
    sensors_in_.reset();  // no callback after this
    estimate_in_.reset();
    stabilizer_in_.reset();
    plan_in_.reset();
  }

  int run() {
    // READY once a plan is there and a sensor sample was answered through to the hal: from
    // then on every sample is answered (a lockstep device may start).
    ctx_.health().set_state(bus::HealthState::kStarting, "waiting for a plan, sensors and the hal");
    while (!ready_to_command()) {
      if (ctx_.shutdown().wait_for(5ms)) return 0;
      expire_deferred();  // e.g. the estimate of the first tick went out before we matched
    }
    ctx_.announce_ready();
    while (!ctx_.shutdown().wait_for(10ms))
      update_health();
    return 0;
  }

 private:
  bool ready_to_command() {
    std::lock_guard<std::mutex> lock(mutex_);
    // Answered a sample, not only matched: the hal's writer may match this reader later than
    // this reader matches it (a paused device's tick is republished, so a sample comes).
    return have_commanded_ && command_out_.matched() > 0;
  }

  void on_plan(const lola_msgs::msg::WalkingPlan& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const pattern::PlanFollower::Offer offer = plans_.offer(m);
    if ((offer == pattern::PlanFollower::Offer::kAccepted ||
         offer == pattern::PlanFollower::Offer::kStale) &&
        m.revision() >= newest_plan_revision_) {
      // What the planner had answered when it sent its newest plan (a touchdown answered
      // without a new revision comes as the current revision again: kStale).
      newest_plan_revision_ = m.revision();
      plan_touchdowns_answered_ = std::max(plan_touchdowns_answered_, m.touchdowns_answered());
      next_replan_tick_ = m.next_replan_tick();
    }
    switch (offer) {
      case pattern::PlanFollower::Offer::kAccepted:
        ++plans_accepted_;
        // A revision that starts at a tick already answered is followed from the next one:
        // the old plan ran a few ticks too long (in lockstep, the run depends on timing).
        if (have_commanded_ && m.start_tick() <= last_state_tick_) {
          ++plans_late_;
          log::warn("plan revision ", m.revision(), " from tick ", m.start_tick(),
                    " arrived after tick ", last_state_tick_, " was answered");
        }
        break;
      case pattern::PlanFollower::Offer::kStale:
        break;
      case pattern::PlanFollower::Offer::kRefused:
      case pattern::PlanFollower::Offer::kOverflow:
        ++plans_refused_;
        log::warn("plan revision ", m.revision(), " refused: ", plans_.problem());
        note_problem("plan refused: " + plans_.problem());
        break;
    }
    answer_deferred(false);
  }

  // A solve of the mpc_stabilizer: queued until its apply_tick.
  void on_stabilizer(const lola_msgs::msg::StabilizerOutput& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const char* why = from_message(m, stabilizer_command_);
    if (!why && modification_.offer(stabilizer_command_) == StabilizerModification::Offer::kRejected)
      why = modification_.problem();
    if (why) {
      ++stabilizer_rejections_;
      if (log::worth_logging(static_cast<int64_t>(stabilizer_rejections_)))
        log::warn("stabilizer output of tick ", m.tick(), " (apply ", m.apply_tick(), ") refused: ", why);
      note_problem(std::string("stabilizer output refused: ") + why);
    } else {
      stabilizer_seen_ = true;
      last_apply_tick_ = std::max(last_apply_tick_, m.apply_tick());
    }
    update_stabilizer_counters();
    answer_deferred(false);
  }

  // The newest estimate (by tick); on_sensors() judges its age.
  void on_estimate(const lola_msgs::msg::InclinationEstimate& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (have_estimate_ && m.tick() < estimate_.tick()) return;  // overtaken
    estimate_ = m;
    have_estimate_ = true;
    answer_deferred(false);
  }

  // Lockstep: are the inputs of sample `tick` there (the stabilizer output applying at its
  // command tick once the stabilizer runs, the estimate of the tick once the observer runs)?
  bool inputs_ready(uint64_t tick) const {
    if (config_.time_mode != "lockstep" || !stabilizer_in_ || !estimate_in_) return true;
    if (plan_in_->matched() > 0 && plans_.has_plan() &&
        (touchdowns_detector_.count() > plan_touchdowns_answered_ ||
         (next_replan_tick_ != 0 && tick >= next_replan_tick_)))
      return false;
    const uint64_t command_tick = tick + 1;
    const auto period = static_cast<uint64_t>(config_.stabilizer_period_ticks);
    const auto delay = static_cast<uint64_t>(config_.stabilizer_delay_ticks);
    if (stabilizer_in_->matched() > 0 && command_tick >= delay && (command_tick - delay) % period == 0 &&
        (!stabilizer_seen_ || last_apply_tick_ < command_tick))
      return false;
    if (estimate_in_->matched() > 0 && (!have_estimate_ || estimate_.tick() < tick)) return false;
    return true;
  }

  // Answers the deferred sample once its inputs are there, or after lockstep_wait_s anyway.
  void answer_deferred(bool timed_out) {
    if (!deferred_valid_) return;
    if (!timed_out && !inputs_ready(deferred_.tick())) return;
    if (timed_out) {
      ++lockstep_waits_timed_out_;
      log::warn("sensor tick ", deferred_.tick(), ": no stabilizer output / estimate / plan after ",
                config_.lockstep_wait_s, " s: answered without");
    }
    deferred_valid_ = false;
    handle_sensors(deferred_, bus::monotonic_ns());
  }

  void update_stabilizer_counters() {
    const StabilizerModificationCounters& c = modification_.counters();
    stabilizer_accepted_.store(static_cast<int64_t>(c.commands_accepted));
    stabilizer_rejected_.store(static_cast<int64_t>(stabilizer_rejections_));
    stabilizer_stale_.store(static_cast<int64_t>(c.stale_fades));
    stabilizer_late_.store(static_cast<int64_t>(c.commands_late));
    stabilizer_clamped_.store(static_cast<int64_t>(c.commands_clamped + c.com_offset_clamped));
    stabilizer_targets_ignored_.store(static_cast<int64_t>(c.step_targets_ignored));
  }

  void on_sensors(const lola_msgs::msg::SensorState& m) {
    const int64_t begin_ns = bus::monotonic_ns();
    std::lock_guard<std::mutex> lock(mutex_);
    // Bad content or a tick that does not continue the hal's count: refused, not taken.
    const device::SensorsIntake::Result& in = intake_.offer(m);
    if (!in.taken())
      return log::warn_counted(*in.refused_by, "refused sensors of tick ", m.tick(), ": ",
                               in.reason);
    if (deferred_valid_) {
      if (m.tick() == deferred_.tick()) return;  // a redelivery of the waiting sample
      answer_deferred(true);                     // a newer sample: the device moved on
    }
    if (!inputs_ready(m.tick())) {
      deferred_ = m;
      deferred_valid_ = true;
      deferred_since_ns_ = begin_ns;
      return;
    }
    handle_sensors(m, begin_ns);
  }

  void handle_sensors(const lola_msgs::msg::SensorState& m, int64_t begin_ns) {
    last_sample_ns_ = begin_ns;
    const uint64_t tick = m.tick();
    const uint64_t command_tick = tick + 1;
    if (have_commanded_ && tick <= last_state_tick_) {
      if (tick == last_state_tick_) return;  // a redelivery: answered already
      log::warn("sensor tick went back from ", last_state_tick_, " to ", tick,
                ": device restarted, resynchronizing");
      synchronized_ = false;
      modification_.reset();  // its commands and ticks belong to the old run
      have_estimate_ = false;
    }
    plans_.advance(command_tick);
    if (!plans_.has_plan()) {
      if (log::worth_logging(++samples_without_plan_)) log::warn("sensor tick ", tick, ": no plan yet");
      return;
    }
    const pattern::WalkingPattern& plan = plans_.active();
    plan.evaluate(plan.time_of(command_tick), sample_);
    to_task_targets(sample_, targets_);
    from_message(m, sensors_);
    if (have_estimate_) {
      if (estimate_inclination(estimate_, tick, estimate_stale_ticks_, sensors_.inclination,
                               sensors_.inclination_rate)) {
        sensors_.inclination_valid = true;
        ++estimates_used_;
      } else {
        ++estimates_stale_;  // the hal's phi_m from from_message() stays
      }
    }
    if (!sensors_.joint_position.allFinite() || (m.valid() & valid::VALID_JOINTS) == 0) {
      // The hal forwards only checked samples; a sample without joints cannot be answered.
      if (log::worth_logging(++samples_invalid_)) log::warn("sensor tick ", tick, ": joints not valid");
      return;
    }
    if (synchronized_ && have_commanded_ && tick > last_state_tick_ + resync_gap_ticks_) {
      log::warn("no command for ", tick - last_state_tick_, " ticks: resynchronizing");
      synchronized_ = false;
    }
    const uint64_t stale_fades = modification_.counters().stale_fades;
    modification_.apply(command_tick, plan, sample_, targets_);  // w_mod = w_id + Delta w
    if (modification_.counters().stale_fades != stale_fades &&
        log::worth_logging(static_cast<int64_t>(modification_.counters().stale_fades)))
      log::warn("tick ", command_tick, ": no fresh stabilizer output for ",
                config_.modification.stale_after_s, " s: fading the modification out");
    update_stabilizer_counters();
    try {
      if (!synchronized_) {
        controller_.resynchronize(sensors_, targets_);
        synchronized_ = true;
        ++resyncs_;
        touchdowns_detector_.reset(targets_);
      }
      const JointSetpoint& setpoint = controller_.step(targets_, sensors_);
      publish_command(setpoint, command_tick, tick, m.stamp_ns());
    } catch (const std::exception& e) {
      if (log::worth_logging(++samples_invalid_)) log::warn("sensor tick ", tick, ": ", e.what());
      note_problem(e.what());
      return;
    }
    have_commanded_ = true;
    last_state_tick_ = tick;
    const bool touchdown = touchdowns_detector_.update(sample_, plan, controller_.executed_targets(),
                                                          sensors_, command_tick);
    if (touchdown) {
      const TouchdownEvent& td = touchdowns_detector_.last();
      ++touchdowns_;
      modification_msg_.touchdown_count(touchdowns_detector_.count());
      modification_msg_.touchdown_step_index(td.step_index);
      modification_msg_.touchdown_side(static_cast<uint8_t>(td.side));
      modification_msg_.touchdown_tick(td.tick);
      modification_msg_.touchdown_position() = {td.position.x(), td.position.y(), td.position.z()};
      modification_msg_.touchdown_yaw(td.yaw);
      // The CoM offset executed at the touchdown's tick, kept with it: the planner starts the
      // re-anchored CoM from it, and the sample it reads may be a later one (latched, last 1),
      // whose com_offset depends on when it read.
      const Eigen::Vector2d com = modification_.com_offset();
      const Eigen::Vector2d com_rate = modification_.com_velocity_offset();
      modification_msg_.touchdown_com_offset() = {com.x(), com.y()};
      modification_msg_.touchdown_com_velocity_offset() = {com_rate.x(), com_rate.y()};
    }
    // Every modification_period on ticks divisible by it (the mpc_stabilizer in lockstep
    // waits for the one of its solve's tick), and at each touchdown.
    if (touchdown || command_tick % modification_period_ticks_ == 0)
      publish_modification(command_tick, m.stamp_ns());
    const int64_t us = (bus::monotonic_ns() - begin_ns) / 1000;
    if (us > compute_us_max_.load(std::memory_order_relaxed)) compute_us_max_.store(us);
  }

  void publish_command(const JointSetpoint& s, uint64_t command_tick, uint64_t state_tick,
                       int64_t state_stamp_ns) {
    command_msg_.tick(command_tick);
    command_msg_.stamp_ns(state_stamp_ns + static_cast<int64_t>(std::llround(config_.algorithm.tick_s * 1e9)));
    command_msg_.state_tick(state_tick);
    command_msg_.sequence_number(++sequence_);
    command_msg_.mode(lola_msgs::msg::JointCommand_Constants::MODE_POSITION);
    Eigen::Map<Eigen::VectorXd>(command_msg_.position().data(), 24) = s.position;
    Eigen::Map<Eigen::VectorXd>(command_msg_.velocity().data(), 24) = s.velocity;
    command_out_.publish(command_msg_);
    ++commands_published_;
  }

  void publish_modification(uint64_t command_tick, int64_t state_stamp_ns) {
    modification_msg_.tick(command_tick);
    modification_msg_.stamp_ns(state_stamp_ns + static_cast<int64_t>(std::llround(config_.algorithm.tick_s * 1e9)));
    modification_msg_.plan_revision(plans_.active().revision);
    // The stabilizer's modification as executed (not the resync blend nor the local
    // stabilizer's own foot corrections): fade w, Delta x_com = (m_b / M) w Delta x_b and its
    // rate, the feet's offsets from w_id.
    modification_msg_.fade(modification_.fade());
    const Eigen::Vector2d com = modification_.com_offset();
    const Eigen::Vector2d com_rate = modification_.com_velocity_offset();
    modification_msg_.com_offset() = {com.x(), com.y()};
    modification_msg_.com_velocity_offset() = {com_rate.x(), com_rate.y()};
    const Eigen::Vector3d swing = modification_.swing_foot_offset();
    modification_msg_.swing_foot_offset() = {swing.x(), swing.y(), swing.z()};
    for (int f = 0; f < 2; ++f) {
      const Eigen::Vector3d& o = modification_.foot_offset(f).position;
      for (int axis = 0; axis < 3; ++axis)
        modification_msg_.foot_offsets()[3 * f + axis] = o[axis];
    }
    modification_out_.publish(modification_msg_);
    last_modification_tick_ = command_tick;
  }

  void note_problem(const std::string& what) {
    std::snprintf(last_problem_.data(), last_problem_.size(), "%s", what.c_str());
    last_problem_ns_ = bus::monotonic_ns();
  }

  // A held-back sample whose input did not come within lockstep_wait_s is answered without.
  void expire_deferred() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (deferred_valid_ &&
        static_cast<double>(bus::monotonic_ns() - deferred_since_ns_) * 1e-9 > config_.lockstep_wait_s)
      answer_deferred(true);
  }

  void update_health() {
    expire_deferred();
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t now = bus::monotonic_ns();
    if (!have_commanded_) {
      ctx_.health().set_state(bus::HealthState::kOk, "waiting for the first sensor sample");
    } else if (static_cast<double>(now - last_sample_ns_) * 1e-9 > config_.sensors_stale_s) {
      ctx_.health().set_state(bus::HealthState::kStale, "no fresh sensors: not commanding");
    } else if (now - last_problem_ns_ < 1000000000LL) {
      ctx_.health().set_state(bus::HealthState::kDegraded, last_problem_.data());
    } else if (controller_.resync_weight() > 0.0) {
      ctx_.health().set_state(bus::HealthState::kOk, "blending from the measured posture");
    } else {
      ctx_.health().set_state(bus::HealthState::kOk);
    }
    ctx_.health().set_tick(last_state_tick_);
  }

  bus::NodeContext& ctx_;
  const NodeConfig& config_;
  std::mutex mutex_;  // guards everything below (two receive callbacks and the health loop)
  LocalStabilizerIk controller_;
  StabilizerModification modification_;
  TouchdownDetector touchdowns_detector_;
  const uint64_t resync_gap_ticks_;
  const uint64_t modification_period_ticks_;
  const uint64_t estimate_stale_ticks_;
  pattern::PlanFollower plans_;
  pattern::PatternSample sample_;
  TaskTargets targets_;
  SensorInput sensors_;
  bus::Writer<lola_msgs::msg::JointCommandPubSubType> command_out_;
  bus::Writer<lola_msgs::msg::ExecutedModificationPubSubType> modification_out_;
  std::atomic<int64_t>& commands_published_;
  std::atomic<int64_t>& samples_without_plan_;
  std::atomic<int64_t>& samples_invalid_;
  std::atomic<int64_t>& samples_stray_;  // sensors ticks that did not continue the count
  device::SensorsIntake intake_{samples_invalid_, samples_stray_};
  std::atomic<int64_t>& resyncs_;
  std::atomic<int64_t>& plans_accepted_;
  std::atomic<int64_t>& plans_refused_;
  std::atomic<int64_t>& plans_late_;  // accepted after their start tick was answered
  std::atomic<int64_t>& touchdowns_;
  std::atomic<int64_t>& lockstep_waits_timed_out_;
  std::atomic<int64_t>& compute_us_max_;
  std::atomic<int64_t>& stabilizer_accepted_;
  std::atomic<int64_t>& stabilizer_rejected_;  // by the translator or the modification's queue
  std::atomic<int64_t>& stabilizer_stale_;     // fade-outs for want of fresh commands
  std::atomic<int64_t>& stabilizer_late_;      // arrived after their apply_tick
  std::atomic<int64_t>& stabilizer_clamped_;   // Gamma or the CoM offset at a limit
  std::atomic<int64_t>& stabilizer_targets_ignored_;
  std::atomic<int64_t>& estimates_used_;   // samples with the observer's inclination
  std::atomic<int64_t>& estimates_stale_;  // samples back on phi_m with an estimate received
  StabilizerCommand stabilizer_command_;   // the translator's scratch (8 kB: not on the stack)
  uint64_t stabilizer_rejections_ = 0;
  lola_msgs::msg::InclinationEstimate estimate_{};
  bool have_estimate_ = false;
  lola_msgs::msg::JointCommand command_msg_{};
  lola_msgs::msg::ExecutedModification modification_msg_{};
  uint32_t sequence_ = 0;
  bool synchronized_ = false;
  bool have_commanded_ = false;
  uint64_t last_state_tick_ = 0;
  uint64_t last_modification_tick_ = 0;
  bool stabilizer_seen_ = false;  // a stabilizer output was accepted
  uint64_t last_apply_tick_ = 0;  // the newest accepted output's apply_tick
  uint32_t newest_plan_revision_ = 0;      // of the plans received (accepted or again)
  uint32_t plan_touchdowns_answered_ = 0;  // the newest plan's touchdowns_answered
  uint64_t next_replan_tick_ = 0;          // the newest plan's next_replan_tick
  lola_msgs::msg::SensorState deferred_{};  // lockstep: a sample waiting for its inputs
  bool deferred_valid_ = false;
  int64_t deferred_since_ns_ = 0;
  int64_t last_sample_ns_ = 0;
  int64_t last_problem_ns_ = -(1LL << 62);
  std::array<char, 200> last_problem_{};
  // Declared last: destroyed first, so no callback runs on a half-destroyed node.
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>> plan_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::StabilizerOutputPubSubType>> stabilizer_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::InclinationEstimatePubSubType>> estimate_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>> sensors_in_;
};

}  // namespace

int run_local_stabilizer_ik_node(bus::NodeContext& ctx, const model::Robot& robot,
                                 const NodeConfig& config) {
  LocalStabilizerIkNode node(ctx, robot, config);
  return node.run();
}

}  // namespace lola::local_stabilizer_ik
