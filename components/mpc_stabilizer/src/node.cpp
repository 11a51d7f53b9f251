// mpc_stabilizer: the predictive stabilizer (paper section IV, DESIGN.md section 6) every
// period_ticks device ticks.
//
// Ports (QoS from components/bus/include/lola/bus/topics.hpp):
//   in   rt/lola/sensors               SensorState           hal, 1 kHz: phi_m, phidot_m; every
//                                                            period_ticks-th tick starts a solve
//   in   rt/lola/plan                  WalkingPlan           w_id (PlanFollower at the apply tick)
//   in   rt/lola/control/modification  ExecutedModification  executed Delta x_com, foot offsets
//   in   rt/lola/estimate              InclinationEstimate   observer: phi, phidot, z, zdot, d
//                                                            (the hal's phi_m when stale)
//   out  rt/lola/stabilizer            StabilizerOutput      Gamma, u_x, u_y for apply_tick = tick + L
//   out  rt/lola/health                Health                state, counters, solve time
// A solve runs on the receive thread of the input that completes it: the sensor sample of a
// tick divisible by period_ticks, and in lockstep, while an observer (a local stabilizer) is
// matched, also its estimate of that tick (its control/modification of that tick), at most
// lockstep_wait_s later; so a lockstep run does not depend on the processes' timing.
// Without a fresh estimate the state is the hal's phi_m, phidot_m with z at the static
// compression.
#include "node.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/periodic.hpp"
#include "lola/device/sensor_state_check.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/InclinationEstimatePubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/StabilizerOutputPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace lola::mpc_stabilizer {

namespace {

using namespace std::chrono_literals;
namespace valid = lola_msgs::msg::SensorState_Constants;

class MpcStabilizerNode {
 public:
  MpcStabilizerNode(bus::NodeContext& ctx, const model::Robot& robot, const NodeConfig& config)
      : ctx_(ctx),
        config_(config),
        stabilizer_(config.algorithm, mass_split(robot, config.foot_mass_link)),
        output_(ctx.participant(), bus::topics::kStabilizer),
        solves_(ctx.health().counter("solves")),
        samples_stray_(ctx.health().counter("samples_stray")),
        samples_invalid_(ctx.health().counter("samples_invalid")),
        solve_us_max_(ctx.health().counter("solve_us_max")),
        samples_without_plan_(ctx.health().counter("samples_without_plan")),
        plans_refused_(ctx.health().counter("plans_refused")),
        estimates_used_(ctx.health().counter("estimates_used")),
        lockstep_waits_timed_out_(ctx.health().counter("lockstep_waits_timed_out")) {
    message_.u_x().reserve(512);
    message_.u_y().reserve(512);
    const char* profile = config.time_mode == "lockstep" ? bus::profiles::kStream : bus::profiles::kStreamLatest;
    plan_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>>(
        ctx.participant(), bus::topics::kPlan, [this](const lola_msgs::msg::WalkingPlan& m) { on_plan(m); });
    modification_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>>(
        ctx.participant(), bus::topics::kModification,
        [this](const lola_msgs::msg::ExecutedModification& m) { on_modification(m); });
    estimate_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::InclinationEstimatePubSubType>>(
        ctx.participant(), bus::topics::kEstimate,
        [this](const lola_msgs::msg::InclinationEstimate& m) { on_estimate(m); }, profile);
    sensors_in_ = std::make_unique<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>>(
        ctx.participant(), bus::topics::kSensors,
        [this](const lola_msgs::msg::SensorState& m) { on_sensors(m); }, profile);
    ctx.health().watch("sensors", sensors_in_->counters());
    ctx.health().watch("plan", plan_in_->counters());
    ctx.health().watch("stabilizer", output_.counters());
  }

  ~MpcStabilizerNode() {
    sensors_in_.reset();
    estimate_in_.reset();
    modification_in_.reset();
    plan_in_.reset();
  }

  int run() {
    ctx_.health().set_state(bus::HealthState::kStarting, "waiting for a plan and sensors");
    while (!ready()) {
      if (ctx_.shutdown().wait_for(5ms)) return 0;
      expire_deferred();  // e.g. the estimate of the first tick went out before we matched
    }
    ctx_.announce_ready();
    while (!ctx_.shutdown().wait_for(10ms)) {
      expire_deferred();
      std::lock_guard<std::mutex> lock(mutex_);
      ctx_.health().set_state(bus::HealthState::kOk, std::string("mode ") + mode_name(stabilizer_.mode()));
      ctx_.health().set_tick(last_tick_);
    }
    return 0;
  }

 private:
  // A solve whose inputs did not come within lockstep_wait_s runs without them.
  void expire_deferred() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (deferred_valid_ &&
        static_cast<double>(bus::monotonic_ns() - deferred_since_ns_) * 1e-9 > config_.lockstep_wait_s)
      solve_deferred(true);
  }

  bool ready() {
    std::lock_guard<std::mutex> lock(mutex_);
    return plans_.has_plan() && sensors_in_->matched() > 0;
  }

  void on_plan(const lola_msgs::msg::WalkingPlan& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto offer = plans_.offer(m);
    if (offer == pattern::PlanFollower::Offer::kRefused || offer == pattern::PlanFollower::Offer::kOverflow) {
      ++plans_refused_;
      log::warn("plan revision ", m.revision(), " refused: ", plans_.problem());
    }
  }

  void on_modification(const lola_msgs::msg::ExecutedModification& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& o = m.foot_offsets();
    Eigen::Vector2d com(m.com_offset()[0], m.com_offset()[1]);
    Eigen::Vector2d rate(m.com_velocity_offset()[0], m.com_velocity_offset()[1]);
    std::array<Eigen::Vector3d, 2> feet{Eigen::Vector3d(o[0], o[1], o[2]), Eigen::Vector3d(o[3], o[4], o[5])};
    if (!com.allFinite() || !rate.allFinite() || !feet[0].allFinite() || !feet[1].allFinite()) {
      log::warn("control/modification of tick ", m.tick(), ": non-finite offsets, ignored");
      return;
    }
    // Kept by tick: a solve takes the newest of its tick or before (in lockstep the local
    // stabilizer may already have published a later one, e.g. at a touchdown).
    ModificationSample& slot = modifications_[m.tick() % kHistory];
    slot = {m.tick(), com, rate, feet, true};
    have_modification_ = true;
    modification_tick_ = std::max(modification_tick_, m.tick());
    solve_deferred(false);
  }

  void on_estimate(const lola_msgs::msg::InclinationEstimate& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    // Kept by tick: in lockstep the observer can be a few ticks ahead of a solve.
    estimates_[m.tick() % kHistory] = m;
    estimate_slot_used_[m.tick() % kHistory] = true;
    if (!have_estimate_ || m.tick() > estimate_tick_) estimate_tick_ = m.tick();
    have_estimate_ = true;
    solve_deferred(false);
  }

  // Lockstep: the estimate and the executed modification of `tick` are there (once their
  // writers have published at all).
  bool inputs_ready(uint64_t tick) const {
    if (config_.time_mode != "lockstep" || !estimate_in_ || !modification_in_) return true;
    if (estimate_in_->matched() > 0 && (!have_estimate_ || estimate_tick_ < tick)) return false;
    // The local stabilizer publishes its modification on ticks divisible by the period from
    // its first period on.
    if (modification_in_->matched() > 0 && tick >= static_cast<uint64_t>(config_.period_ticks) &&
        (!have_modification_ || modification_tick_ < tick))
      return false;
    return true;
  }

  void solve_deferred(bool timed_out) {
    if (!deferred_valid_ || (!timed_out && !inputs_ready(deferred_.tick()))) return;
    if (timed_out) {
      ++lockstep_waits_timed_out_;
      log::warn("tick ", deferred_.tick(), ": no estimate / modification after ", config_.lockstep_wait_s,
                " s: solving without");
    }
    deferred_valid_ = false;
    solve(deferred_);
  }

  void on_sensors(const lola_msgs::msg::SensorState& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    const uint64_t tick = m.tick();
    // Bad content or a tick that does not continue the hal's count: refused, not taken. A new
    // count that keeps going is a restarted device: solve from scratch.
    const device::SensorsIntake::Result& in = intake_.offer(m);
    if (!in.taken())
      return log::warn_counted(*in.refused_by, "refused sensors of tick ", tick, ": ", in.reason);
    switch (in.tick) {
      case device::TickSequence::Verdict::kRestart:
        log::warn("sensor tick went back to ", tick, ": device restarted, solving afresh");
        solved_once_ = false;
        deferred_valid_ = false;
        stabilizer_.reset();
        break;
      default:
        break;
    }
    if (solved_once_ && tick == last_tick_ && message_.tick() == tick) {
      // A redelivery (a paused device repeats its tick): the output again, for a consumer
      // that matched after it went out. In lockstep local_stabilizer_ik waits for it at tick
      // apply - 1; a solve of the paused tick 0 that it missed cost it 3 s and changed the run.
      output_.publish(message_);
      return;
    }
    if (tick % static_cast<uint64_t>(config_.period_ticks) != 0 || (solved_once_ && tick <= last_tick_)) return;
    if (deferred_valid_) {
      if (deferred_.tick() == tick) return;  // a redelivery of the waiting sample
      solve_deferred(true);
    }
    if (!inputs_ready(tick)) {
      deferred_ = m;
      deferred_valid_ = true;
      deferred_since_ns_ = bus::monotonic_ns();
      return;
    }
    solve(m);
  }

  void solve(const lola_msgs::msg::SensorState& m) {
    const uint64_t tick = m.tick();
    if ((m.valid() & valid::VALID_IMU) == 0) return;
    const Eigen::Vector2d incl(m.inclination()[0], m.inclination()[1]);
    const Eigen::Vector2d rate(m.inclination_rate()[0], m.inclination_rate()[1]);
    if (!incl.allFinite() || !rate.allFinite()) return;
    plans_.advance(tick + static_cast<uint64_t>(config_.algorithm.apply_delay_ticks));
    if (!plans_.has_plan()) {
      ++samples_without_plan_;
      return;
    }
    input_.tick = tick;
    input_.inclination = incl;
    input_.inclination_rate = rate;
    input_.z = {NAN, NAN};
    input_.zd = {0.0, 0.0};
    input_.disturbance.setZero();
    // The executed modification and the estimate of this tick or the newest before it.
    const ModificationSample* mod = nullptr;
    for (const ModificationSample& c : modifications_)
      if (c.valid && c.tick <= tick && (!mod || c.tick > mod->tick)) mod = &c;
    input_.com_offset = mod ? mod->com : Eigen::Vector2d::Zero();
    input_.com_velocity_offset = mod ? mod->rate : Eigen::Vector2d::Zero();
    input_.foot_offsets = mod ? mod->feet : std::array<Eigen::Vector3d, 2>{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    const lola_msgs::msg::InclinationEstimate* est = nullptr;
    for (std::size_t i = 0; i < kHistory; ++i)
      if (estimate_slot_used_[i] && estimates_[i].tick() <= tick && (!est || estimates_[i].tick() > est->tick()))
        est = &estimates_[i];
    const auto stale = static_cast<uint64_t>(std::llround(config_.estimate_stale_s / pattern::kTickPeriodS));
    if (est && est->valid() && tick - est->tick() <= stale) {
      const auto& sx = est->state_x();
      const auto& sy = est->state_y();
      const double yaw = est->frame_yaw();
      const Eigen::Vector2d phi = model::inclination_of_lean(sx[1], sy[1], yaw);
      const Eigen::Vector2d phid = model::inclination_of_lean(sx[3], sy[3], yaw);
      if (phi.allFinite() && phid.allFinite() && std::isfinite(sx[0] + sx[2] + sy[0] + sy[2] + sx[4] + sy[4])) {
        input_.inclination = phi;
        input_.inclination_rate = phid;
        // z, zdot: each direction model's own vertical states, taken over as they are; d, a
        // torque per direction of the observer's frame (the feet's mean yaw), goes through the
        // world like the lean, since the horizon heads along the stance foot.
        if (config_.estimate_states == "all") {
          input_.z = {sx[0], sy[0]};
          input_.zd = {sx[2], sy[2]};
          input_.disturbance = model::inclination_of_lean(sx[4], sy[4], yaw);
        }
        ++estimates_used_;
      }
    }
    const int64_t begin = bus::monotonic_ns();
    const StabilizerResult& r = stabilizer_.solve(input_, plans_.active());
    const double solve_ms = static_cast<double>(bus::monotonic_ns() - begin) * 1e-6;
    publish(r, m.stamp_ns(), solve_ms);
    ++solves_;
    const auto us = static_cast<int64_t>(solve_ms * 1e3);
    if (us > solve_us_max_.load()) solve_us_max_.store(us);
    last_tick_ = tick;
    solved_once_ = true;
  }

  void publish(const StabilizerResult& r, int64_t stamp_ns, double solve_ms) {
    message_.tick(r.tick);
    message_.stamp_ns(stamp_ns);
    message_.apply_tick(r.apply_tick);
    message_.plan_revision(r.plan_revision);
    message_.step_index(r.step_index);
    message_.mode(static_cast<uint8_t>(r.mode));
    message_.frame_yaw(r.frame_yaw);
    message_.step_offset() = {r.step_offset[0], r.step_offset[1]};
    message_.foot_rotation() = {r.foot_rotation[0], r.foot_rotation[1]};
    message_.foot_height(r.foot_height);
    message_.u_step_s(r.u_step_s);
    const bool with_u = r.mode == StabilizerMode::kMpc;
    message_.u_x().assign(r.u[0].begin(), with_u ? r.u[0].end() : r.u[0].begin());
    message_.u_y().assign(r.u[1].begin(), with_u ? r.u[1].end() : r.u[1].begin());
    message_.cost() = {r.stats[0].final_cost, r.stats[1].final_cost};
    message_.iterations() = {static_cast<uint32_t>(r.stats[0].iterations), static_cast<uint32_t>(r.stats[1].iterations)};
    message_.solve_time_ms(solve_ms);
    output_.publish(message_);
  }

  bus::NodeContext& ctx_;
  const NodeConfig& config_;
  std::mutex mutex_;
  PredictiveStabilizer stabilizer_;
  pattern::PlanFollower plans_;
  StabilizerInput input_;
  bus::Writer<lola_msgs::msg::StabilizerOutputPubSubType> output_;
  std::atomic<int64_t>& solves_;
  std::atomic<int64_t>& samples_stray_;  // sensors ticks that did not continue the count
  std::atomic<int64_t>& samples_invalid_;  // sensors samples sensor_state_problem() refused
  device::SensorsIntake intake_{samples_invalid_, samples_stray_};
  std::atomic<int64_t>& solve_us_max_;
  std::atomic<int64_t>& samples_without_plan_;
  std::atomic<int64_t>& plans_refused_;
  std::atomic<int64_t>& estimates_used_;
  std::atomic<int64_t>& lockstep_waits_timed_out_;
  lola_msgs::msg::StabilizerOutput message_{};
  static constexpr std::size_t kHistory = 64;  // ticks of estimates and modifications kept
  struct ModificationSample {
    uint64_t tick = 0;
    Eigen::Vector2d com = Eigen::Vector2d::Zero(), rate = Eigen::Vector2d::Zero();
    std::array<Eigen::Vector3d, 2> feet{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    bool valid = false;
  };
  std::array<ModificationSample, kHistory> modifications_{};
  std::array<lola_msgs::msg::InclinationEstimate, kHistory> estimates_{};
  std::array<bool, kHistory> estimate_slot_used_{};
  uint64_t estimate_tick_ = 0;
  bool have_estimate_ = false;
  bool have_modification_ = false;
  uint64_t modification_tick_ = 0;
  lola_msgs::msg::SensorState deferred_{};  // lockstep: a solve waiting for its inputs
  bool deferred_valid_ = false;
  int64_t deferred_since_ns_ = 0;
  uint64_t last_tick_ = 0;
  bool solved_once_ = false;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType>> plan_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::ExecutedModificationPubSubType>> modification_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::InclinationEstimatePubSubType>> estimate_in_;
  std::unique_ptr<bus::CallbackReader<lola_msgs::msg::SensorStatePubSubType>> sensors_in_;
};

}  // namespace

int run_mpc_stabilizer_node(bus::NodeContext& ctx, const model::Robot& robot, const NodeConfig& config) {
  MpcStabilizerNode node(ctx, robot, config);
  return node.run();
}

}  // namespace lola::mpc_stabilizer
