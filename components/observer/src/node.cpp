// observer: the EKF per direction on the prediction model (paper section IV-A, IV-D;
// DESIGN.md sections 2, 5), at every sensor tick.
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/sensors               SensorState           from the hal, 1 kHz: each sample
//                                                            of tick k is answered at once
//   in   rt/lola/plan                  WalkingPlan           w_id, latched; PlanFollower
//                                                            switches revisions at their tick
//   in   rt/lola/control/modification  ExecutedModification  latched: the executed foot
//                                                            offsets (held until the next)
//   out  rt/lola/estimate              InclinationEstimate   tick k's estimate, for every
//                                                            sensor sample (valid = false
//                                                            without a plan or while settling)
//   out  rt/lola/health                Health                state, counters
// All inputs are handled on the middleware's receive thread (CallbackReader: the estimate of
// tick k leaves within the callback of its sensor sample), serialized by one mutex.
#include "node.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/sensor_state_check.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/InclinationEstimatePubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace lola::observer {
namespace {

using namespace std::chrono_literals;
namespace valid = lola_msgs::msg::SensorState_Constants;

void from_message(const lola_msgs::msg::SensorState& m, SensorInput& s) {
  s.tick = m.tick();
  s.inclination = {m.inclination()[0], m.inclination()[1]};
  s.inclination_rate = {m.inclination_rate()[0], m.inclination_rate()[1]};
  s.imu_valid = (m.valid() & valid::VALID_IMU) != 0;
  const uint32_t foot_bits[2] = {valid::VALID_FOOT_LEFT, valid::VALID_FOOT_RIGHT};
  for (std::size_t f = 0; f < 2; ++f) {
    s.sole_force[f] = m.foot_wrench()[f].force()[2];
    s.sole_force_valid[f] = (m.valid() & foot_bits[f]) != 0;
  }
}

void to_message(const Estimate& e, int64_t stamp_ns, lola_msgs::msg::InclinationEstimate& m) {
  m.tick(e.tick);
  m.stamp_ns(stamp_ns);
  m.valid(e.valid);
  m.frame_yaw(e.frame.yaw);
  using RowMajor = Eigen::Matrix<double, 5, 5, Eigen::RowMajor>;
  Eigen::Map<State>(m.state_x().data()) = e.state[0];
  Eigen::Map<State>(m.state_y().data()) = e.state[1];
  Eigen::Map<RowMajor>(m.covariance_x().data()) = e.covariance[0];
  Eigen::Map<RowMajor>(m.covariance_y().data()) = e.covariance[1];
}

class ObserverNode {
 public:
  ObserverNode(bus::NodeContext& ctx, const NodeConfig& config)
      : ctx_(ctx),
        config_(config),
        observer_(config.algorithm),
        estimate_out_(ctx.participant(), bus::topics::kEstimate),
        estimates_published_(ctx.health().counter("estimates_published")),
        estimates_invalid_(ctx.health().counter("estimates_invalid")),
        samples_stray_(ctx.health().counter("samples_stray")),
        samples_invalid_(ctx.health().counter("samples_invalid")),
        samples_without_plan_(ctx.health().counter("samples_without_plan")),
        restarts_(ctx.health().counter("filter_restarts")),
        non_finite_inputs_(ctx.health().counter("non_finite_inputs")),
        divergences_(ctx.health().counter("divergences")),
        plans_accepted_(ctx.health().counter("plans_accepted")),
        plans_refused_(ctx.health().counter("plans_refused")),
        modifications_(ctx.health().counter("modifications_received")),
        modifications_refused_(ctx.health().counter("modifications_refused")),
        compute_us_max_(ctx.health().counter("compute_us_max")) {
    offsets_ = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    const char* profile =
        config.time_mode == "lockstep" ? bus::profiles::kStream : bus::profiles::kStreamLatest;
    plan_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>>(
        ctx.participant(), bus::topics::kPlan,
        [this](const lola_msgs::msg::WalkingPlan& m) { on_plan(m); });
    modification_in_ =
        std::make_unique<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>>(
            ctx.participant(), bus::topics::kModification,
            [this](const lola_msgs::msg::ExecutedModification& m) { on_modification(m); });
    sensors_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>>(
        ctx.participant(), bus::topics::kSensors,
        [this](const lola_msgs::msg::SensorState& m) { on_sensors(m); }, profile);
    ctx.health().watch("sensors", sensors_in_->counters());
    ctx.health().watch("plan", plan_in_->counters());
    ctx.health().watch("modification", modification_in_->counters());
    ctx.health().watch("estimate", estimate_out_.counters());
  }

  ~ObserverNode() {
    sensors_in_.reset();  // no callback after this
    modification_in_.reset();
    plan_in_.reset();
  }

  int run() {
    // READY once sensors and plan are matched and an estimate went out (an invalid one
    // without a plan: consumers see the observer and fall back to phi_m until it is valid).
    ctx_.health().set_state(bus::HealthState::kStarting, "waiting for sensors and a plan");
    while (!ready()) {
      if (ctx_.shutdown().wait_for(5ms)) return 0;
      update_health();
    }
    ctx_.announce_ready();
    while (!ctx_.shutdown().wait_for(10ms))
      update_health();
    return 0;
  }

 private:
  bool ready() {
    std::lock_guard<std::mutex> lock(mutex_);
    // An estimate from the filter, not only the "no plan" one: a lockstep scenario starts
    // after READY, and the filter must start at the same tick in every run.
    return published_ && stepped_once_ && sensors_in_->matched() > 0 && plan_in_->matched() > 0;
  }

  void on_plan(const lola_msgs::msg::WalkingPlan& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    switch (plans_.offer(m)) {
      case pattern::PlanFollower::Offer::kAccepted:
        ++plans_accepted_;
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
  }

  void on_modification(const lola_msgs::msg::ExecutedModification& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Eigen::Map<const Eigen::Matrix<double, 6, 1>> o(m.foot_offsets().data());
    if (!o.allFinite()) {
      if (log::worth_logging(++modifications_refused_))
        log::warn("control/modification of tick ", m.tick(), ": foot offsets not finite, ignored");
      note_problem("control/modification not finite");
      return;
    }
    // Kept by tick; a sample of tick k uses the newest one before k: the local stabilizer
    // publishes the modification of command tick k just before the device can reach k, so
    // whether it is here at sample k would depend on timing (lockstep runs must not).
    OffsetSample& slot = offset_history_[m.tick() % kOffsetHistory];
    slot.tick = m.tick();
    slot.offsets = {o.head<3>(), o.tail<3>()};
    slot.valid = true;
    ++modifications_;
  }

  void on_sensors(const lola_msgs::msg::SensorState& m) {
    const int64_t begin_ns = bus::monotonic_ns();
    std::lock_guard<std::mutex> lock(mutex_);
    // Bad content or a tick that does not continue the hal's count: refused, not taken.
    const device::SensorsIntake::Result& in = intake_.offer(m);
    if (!in.taken())
      return log::warn_counted(*in.refused_by, "refused sensors of tick ", m.tick(), ": ",
                               in.reason);
    last_sample_ns_ = begin_ns;
    const uint64_t tick = m.tick();
    if (published_ && tick == last_tick_ && stepped_last_) {
      // A redelivery (a paused device repeats its tick): send the estimate again, for a
      // consumer that matched after it went out and waits for this tick's estimate. (One
      // answered without a plan is answered again with the plan once it is there: the
      // filter starts at the same tick whatever the plan's arrival.)
      estimate_out_.publish(estimate_msg_);
      return;
    }
    plans_.advance(tick);
    if (!plans_.has_plan()) {
      if (log::worth_logging(++samples_without_plan_))
        log::warn("sensor tick ", tick, ": no plan yet");
      Estimate none;
      none.tick = tick;
      none.validity = {Validity::kUninitialized, Validity::kUninitialized};
      publish(none, m.stamp_ns());
      stepped_last_ = false;
      return;
    }
    const pattern::WalkingPattern& plan = plans_.active();
    plan.evaluate(plan.time_of(tick), sample_);
    from_message(m, sensors_);
    const int64_t restarts_before = observer_.restarts();
    const OffsetSample* newest = nullptr;
    for (const OffsetSample& c : offset_history_)
      if (c.valid && c.tick < tick && (!newest || c.tick > newest->tick)) newest = &c;
    if (newest) offsets_ = newest->offsets;
    const Estimate& e = observer_.step(sensors_, sample_, offsets_);
    if (observer_.restarts() != restarts_before) {
      ++restarts_;
      log::warn("sensor tick ", tick, " after ", last_tick_, ": observer restarted (",
                validity_name(e.reason()), ")");
    }
    const Validity reason = e.reason();
    if (reason != last_reason_) {
      if (reason == Validity::kNonFiniteInput) {
        ++non_finite_inputs_;
        note_problem("a non-finite input: the filter restarts");
      } else if (reason == Validity::kDiverged) {
        ++divergences_;
        note_problem("the filter diverged: it restarts");
      }
      last_reason_ = reason;
    }
    publish(e, m.stamp_ns());
    stepped_last_ = true;
    stepped_once_ = true;
    const int64_t us = (bus::monotonic_ns() - begin_ns) / 1000;
    if (us > compute_us_max_.load(std::memory_order_relaxed)) compute_us_max_.store(us);
  }

  void publish(const Estimate& e, int64_t stamp_ns) {
    to_message(e, stamp_ns, estimate_msg_);
    estimate_out_.publish(estimate_msg_);
    ++estimates_published_;
    if (!e.valid) ++estimates_invalid_;
    published_ = true;
    last_tick_ = e.tick;
    last_valid_ = e.valid;
    last_reason_published_ = e.reason();
  }

  void note_problem(const std::string& what) {
    std::snprintf(last_problem_.data(), last_problem_.size(), "%s", what.c_str());
    last_problem_ns_ = bus::monotonic_ns();
  }

  void update_health() {
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t now = bus::monotonic_ns();
    if (!published_) {
      ctx_.health().set_state(bus::HealthState::kStarting, "waiting for sensors and a plan");
    } else if (static_cast<double>(now - last_sample_ns_) * 1e-9 > config_.sensors_stale_s) {
      ctx_.health().set_state(bus::HealthState::kStale, "no fresh sensors: no estimate");
    } else if (now - last_problem_ns_ < 1000000000LL) {
      ctx_.health().set_state(bus::HealthState::kDegraded, last_problem_.data());
    } else if (!plans_.has_plan()) {
      ctx_.health().set_state(bus::HealthState::kDegraded, "no plan: estimates invalid");
    } else if (!last_valid_) {
      ctx_.health().set_state(
          bus::HealthState::kDegraded,
          std::string("estimate invalid: ") + validity_name(last_reason_published_));
    } else {
      ctx_.health().set_state(bus::HealthState::kOk);
    }
    ctx_.health().set_tick(last_tick_);
  }

  bus::NodeContext& ctx_;
  const NodeConfig& config_;
  std::mutex mutex_;  // guards everything below (three receive callbacks and the health loop)
  BipedObserver observer_;
  pattern::PlanFollower plans_;
  pattern::PatternSample sample_;
  SensorInput sensors_;
  std::array<Eigen::Vector3d, 2> offsets_;
  static constexpr std::size_t kOffsetHistory = 16;
  struct OffsetSample {
    uint64_t tick = 0;
    std::array<Eigen::Vector3d, 2> offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    bool valid = false;
  };
  std::array<OffsetSample, kOffsetHistory> offset_history_{};
  bool stepped_last_ = false;  // the last published estimate came from the filter (a plan was there)
  bool stepped_once_ = false;
  bus::Writer<lola_msgs::msg::InclinationEstimatePubSubType> estimate_out_;
  std::atomic<int64_t>& estimates_published_;
  std::atomic<int64_t>& estimates_invalid_;
  std::atomic<int64_t>& samples_stray_;  // sensors ticks that did not continue the count
  std::atomic<int64_t>& samples_invalid_;  // sensors samples sensor_state_problem() refused
  device::SensorsIntake intake_{samples_invalid_, samples_stray_};
  std::atomic<int64_t>& samples_without_plan_;
  std::atomic<int64_t>& restarts_;
  std::atomic<int64_t>& non_finite_inputs_;
  std::atomic<int64_t>& divergences_;
  std::atomic<int64_t>& plans_accepted_;
  std::atomic<int64_t>& plans_refused_;
  std::atomic<int64_t>& modifications_;
  std::atomic<int64_t>& modifications_refused_;
  std::atomic<int64_t>& compute_us_max_;
  lola_msgs::msg::InclinationEstimate estimate_msg_{};
  bool published_ = false;
  bool last_valid_ = false;
  Validity last_reason_ = Validity::kUninitialized;            // of the observer's last step
  Validity last_reason_published_ = Validity::kUninitialized;  // of the last estimate sent
  uint64_t last_tick_ = 0;
  int64_t last_sample_ns_ = 0;
  int64_t last_problem_ns_ = -(1LL << 62);
  std::array<char, 200> last_problem_{};
  // Declared last: destroyed first, so no callback runs on a half-destroyed node.
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>> plan_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>>
      modification_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>> sensors_in_;
};

}  // namespace

int run_observer_node(bus::NodeContext& ctx, const NodeConfig& config) {
  ObserverNode node(ctx, config);
  return node.run();
}

}  // namespace lola::observer
