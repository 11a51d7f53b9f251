#include "node.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/device/tick_sequence.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/ExecutedModificationPubSubTypes.h"
#include "lola_msgs/msg/SensorStatePubSubTypes.h"
#include "lola_msgs/msg/UserCommandPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"

namespace lola::planner {
namespace {

using namespace std::chrono_literals;
namespace mode = lola_msgs::msg::UserCommand_Constants;

/// The newest device tick, from whichever topic carries it.
class TickSource {
 public:
  virtual ~TickSource() = default;
  /// Takes what is waiting; false while no sample ever came.
  virtual bool newest(uint64_t& tick, int64_t& stamp_ns) = 0;
  virtual bus::WaitResult wait(std::chrono::nanoseconds timeout) = 0;
  virtual const bus::EndpointCounters& counters() const = 0;
};

template <class PubSubType>
class TopicTickSource : public TickSource {
 public:
  TopicTickSource(bus::Participant& participant, const bus::TopicSpec& topic,
                  bus::ShutdownSignal& shutdown)
      : reader_(participant, topic, shutdown, bus::profiles::kStreamLatest) {}
  bool newest(uint64_t& tick, int64_t& stamp_ns) override {
    if (!reader_.latest(sample_)) return false;
    tick = sample_.tick();
    stamp_ns = sample_.stamp_ns();
    return true;
  }
  bus::WaitResult wait(std::chrono::nanoseconds timeout) override { return reader_.wait(timeout); }
  const bus::EndpointCounters& counters() const override { return reader_.counters(); }

 private:
  bus::Reader<PubSubType> reader_;
  typename PubSubType::type sample_{};
};

/// A UserCommand as the planner's Command; false (and `problem`) for an unknown mode.
bool to_command(const lola_msgs::msg::UserCommand& m, Command& out, std::string& problem) {
  out = Command{};
  out.sequence = m.sequence_number();
  switch (m.mode()) {
    case mode::STAND:
      out.mode = Command::Mode::kStand;
      break;
    case mode::STEP_IN_PLACE:
      out.mode = Command::Mode::kStepInPlace;
      break;
    case mode::WALK:
      out.mode = Command::Mode::kWalk;
      out.velocity = {m.velocity()[0], m.velocity()[1], m.velocity()[2]};
      if (!std::isfinite(out.velocity.vx) || !std::isfinite(out.velocity.vy) ||
          !std::isfinite(out.velocity.yaw_rate)) {
        problem = "WALK velocity is not finite";
        return false;
      }
      break;
    case mode::FOOTSTEPS:
      out.mode = Command::Mode::kFootsteps;
      for (const auto& f : m.footsteps()) {
        if (f.side() > 1) {
          problem = "a footstep's side " + std::to_string(f.side()) + " is neither LEFT nor RIGHT";
          return false;
        }
        FootstepRequest r;
        r.side = static_cast<Foot>(f.side());
        r.target = {{f.position()[0], f.position()[1], f.yaw()}, f.position()[2]};
        out.footsteps.push_back(r);
      }
      break;
    default:
      problem = "unknown mode " + std::to_string(m.mode());
      return false;
  }
  return true;
}

class PlannerNode {
 public:
  PlannerNode(bus::NodeContext& ctx, const model::Robot& robot, const PlannerNodeConfig& config)
      : ctx_(ctx),
        config_(config),
        planner_(config.planner, nominal_stance(robot)),
        lead_(static_cast<Tick>(std::llround(config.replan_lead_s / pattern::kTickPeriodS))),
        min_lead_(static_cast<Tick>(std::llround(config.min_lead_s / pattern::kTickPeriodS))),
        plan_out_(ctx.participant(), bus::topics::kPlan),
        commands_(ctx.participant(), bus::topics::kUserCommand, ctx.shutdown()),
        modifications_(ctx.participant(), bus::topics::kModification, ctx.shutdown()),
        commands_received_(ctx.health().counter("commands_received")),
        commands_answered_(ctx.health().counter("commands_answered")),
        commands_rejected_(ctx.health().counter("commands_rejected")),
        commands_repeated_(ctx.health().counter("commands_repeated")),
        plans_published_(ctx.health().counter("plans_published")),
        extensions_(ctx.health().counter("extensions")),
        reanchors_(ctx.health().counter("reanchors")),
        touchdowns_ignored_(ctx.health().counter("touchdowns_ignored")),
        below_margin_(ctx.health().counter("plans_below_zmp_margin")),
        tick_resets_(ctx.health().counter("tick_resets")),
        ticks_stray_(ctx.health().counter("ticks_stray")) {
    if (config.tick_topic == bus::topics::kDeviceState.name)
      ticks_ = std::make_unique<TopicTickSource<lola_msgs::msg::DeviceStatePubSubType>>(
          ctx.participant(), bus::topics::kDeviceState, ctx.shutdown());
    else
      ticks_ = std::make_unique<TopicTickSource<lola_msgs::msg::SensorStatePubSubType>>(
          ctx.participant(), bus::topics::kSensors, ctx.shutdown());
    ctx.health().watch("plan", plan_out_.counters());
    ctx.health().watch("user_command", commands_.counters());
    ctx.health().watch("modification", modifications_.counters());
    ctx.health().watch("ticks", ticks_->counters());
  }

  int run() {
    ctx_.health().set_state(bus::HealthState::kStarting,
                            "waiting for the device tick on " + config_.tick_topic);
    while (!ticks_->newest(now_, stamp_ns_)) {
      if (ticks_->wait(100ms) == bus::WaitResult::kShutdown) return 0;
    }
    // TRANSIENT_LOCAL inputs (commands, the latest modification) arrive right after matching.
    ctx_.shutdown().wait_for(
        std::chrono::nanoseconds(static_cast<int64_t>(config_.startup_settle_s * 1e9)));
    if (ctx_.shutdown().requested()) return 0;
    ticks_->newest(now_, stamp_ns_);
    ticks_seen_.offer(now_);
    start_up();
    ctx_.health().set_state(bus::HealthState::kOk);
    ctx_.announce_ready();
    auto last_tick_time = std::chrono::steady_clock::now();
    bool stale = false;
    while (!ctx_.shutdown().requested()) {
      const bus::WaitResult r = ticks_->wait(10ms);
      if (r == bus::WaitResult::kShutdown) break;
      uint64_t tick = now_;
      int64_t stamp_ns = stamp_ns_;
      if (ticks_->newest(tick, stamp_ns) && tick != now_ && is_stray(tick)) {
        // refused (tick_sequence.hpp): time goes on with the device's own count
      } else if (tick != now_) {
        if (tick < now_) restart_standing(tick);
        now_ = tick;
        stamp_ns_ = stamp_ns;
        last_tick_time = std::chrono::steady_clock::now();
        if (stale) ctx_.health().set_state(bus::HealthState::kOk);
        stale = false;
      } else if (!stale && std::chrono::steady_clock::now() - last_tick_time >
                               std::chrono::duration<double>(config_.tick_timeout_s)) {
        stale = true;  // nothing to plan against: plans keep their ticks until time moves
        ctx_.health().set_state(bus::HealthState::kStale,
                                "no device tick on " + config_.tick_topic);
      }
      extend_until(static_cast<Tick>(now_) + lead_);
      commands_.take_each([&](const lola_msgs::msg::UserCommand& m) { handle_command(m); });
      modifications_.take_each(
          [&](const lola_msgs::msg::ExecutedModification& m) { handle_modification(m); });
      ctx_.health().set_tick(now_);
    }
    return 0;
  }

 private:
  /// The tick a command stamped `stamp_tick` takes effect at, received now.
  Tick effective_tick(uint64_t stamp_tick) const {
    const Tick now = static_cast<Tick>(now_);
    const Tick stamped = static_cast<Tick>(stamp_tick) + lead_;
    return stamp_tick != 0 && stamped >= now + min_lead_ ? stamped : now + lead_;
  }

  /// The first plan: standing, the answer to commands already there, or, when consumers follow
  /// an earlier planner's plan, that plan rebuilt from its inputs.
  void start_up() {
    std::vector<lola_msgs::msg::UserCommand> history;
    commands_.take_each([&](const lola_msgs::msg::UserCommand& m) {
      ++commands_received_;
      if (answered_.insert(m.sequence_number()).second) history.push_back(m);
    });
    lola_msgs::msg::ExecutedModification modification{};
    const bool consumers_follow =
        modifications_.latest(modification) && modification.plan_revision() > 0;
    const Tick now = static_cast<Tick>(now_);
    if (consumers_follow) {
      // Replay at the ticks the inputs took effect at (commands that arrived in time: tick +
      // lead), extensions in between; then a new revision from now on.
      Tick first = now;
      for (const auto& m : history)
        if (m.tick() != 0) first = std::min(first, static_cast<Tick>(m.tick()) + lead_);
      planner_.start(first);
      struct Event {
        Tick tick;
        const lola_msgs::msg::UserCommand* command;
      };
      std::vector<Event> events;
      for (const auto& m : history)
        events.push_back({m.tick() != 0 ? static_cast<Tick>(m.tick()) + lead_ : now + lead_, &m});
      if (modification.touchdown_count() > 0)
        events.push_back({static_cast<Tick>(modification.touchdown_tick()) + lead_, nullptr});
      std::stable_sort(events.begin(), events.end(),
                       [](const Event& a, const Event& b) { return a.tick < b.tick; });
      for (const Event& e : events) {
        replay_extensions_until(e.tick);
        if (e.command) {
          Command c;
          std::string problem;
          if (to_command(*e.command, c, problem)) planner_.command(c, e.tick);
        } else {
          planner_.touchdown(touchdown_of(modification), e.tick);
        }
      }
      replay_extensions_until(now + lead_);
      last_touchdown_count_ = modification.touchdown_count();
      planner_.continue_revisions_after(modification.plan_revision());
      planner_.replan(now + lead_);
      log::info("restarted: rebuilt the plan from ", history.size(), " commands",
                modification.touchdown_count() > 0 ? " and the latest touchdown" : "",
                "; revision ", planner_.pattern().revision, " from tick ", now + lead_);
      commands_answered_ += static_cast<int64_t>(history.size());
      publish();
    } else {
      planner_.start(now);
      if (modifications_.latest(modification))
        last_touchdown_count_ = modification.touchdown_count();
      // Nobody executed the earlier commands: only the newest one still says what to do.
      if (!history.empty()) commands_answered_ += static_cast<int64_t>(history.size()) - 1;
      if (history.empty() || !answer(history.back(), now + lead_)) publish();
    }
  }

  void replay_extensions_until(Tick tick) {
    while (planner_.next_extension() && *planner_.next_extension() <= tick)
      planner_.replan(*planner_.next_extension());
  }

  /// A newest tick that does not continue the device's count (a second writer, a replayed
  /// sample): counted and refused. A new count that keeps going is a restarted device.
  bool is_stray(uint64_t tick) {
    if (ticks_seen_.offer(tick) != device::TickSequence::Verdict::kStray) return false;
    log::warn_counted(ticks_stray_, "refused tick ", tick, " on ", config_.tick_topic,
                      ": the device's last tick is ", ticks_seen_.last());
    return true;
  }

  /// A tick that went back (a simulator reset): stand again from there.
  void restart_standing(uint64_t tick) {
    ++tick_resets_;
    log::warn("device tick went back from ", now_, " to ", tick,
              ": standing at the nominal stance");
    const uint32_t revision = planner_.pattern().revision;
    planner_.start(static_cast<Tick>(tick));
    planner_.continue_revisions_after(revision);
    planner_.replan(static_cast<Tick>(tick));
    now_ = tick;
    publish();
  }

  void extend_until(Tick tick) {
    while (planner_.next_extension() && *planner_.next_extension() <= tick) {
      const PlanOutcome o = planner_.replan(*planner_.next_extension());
      ++extensions_;
      note(o, "extension");
      if (o.result == PlanOutcome::Result::kNewPlan) publish();
      if (o.result != PlanOutcome::Result::kNewPlan) break;
    }
  }

  void handle_command(const lola_msgs::msg::UserCommand& m) {
    ++commands_received_;
    if (!answered_.insert(m.sequence_number()).second) {
      ++commands_repeated_;  // a redelivery: answered once already
      return;
    }
    answer(m, effective_tick(m.tick()));
  }

  /// A WALK velocity beyond the configured bounds is refused at the boundary, not clamped: a
  /// clamped 20 m/s request from a stray writer would still make the robot walk at full speed.
  bool within_velocity_limits(const Command& c, std::string& problem) const {
    if (c.mode != Command::Mode::kWalk) return true;
    const auto& l = config_.planner.limits;
    const auto& v = c.velocity;
    if (v.vx <= l.max_forward_velocity && v.vx >= -l.max_backward_velocity &&
        std::abs(v.vy) <= l.max_lateral_velocity && std::abs(v.yaw_rate) <= l.max_yaw_rate)
      return true;
    problem = "WALK velocity (" + std::to_string(v.vx) + ", " + std::to_string(v.vy) + ", " +
              std::to_string(v.yaw_rate) + ") is outside the limits (forward " +
              std::to_string(l.max_forward_velocity) + ", backward " +
              std::to_string(l.max_backward_velocity) + ", lateral " +
              std::to_string(l.max_lateral_velocity) + " m/s, yaw rate " +
              std::to_string(l.max_yaw_rate) + " rad/s)";
    return false;
  }

  /// Answers a command; true if that published a new plan.
  bool answer(const lola_msgs::msg::UserCommand& m, Tick tick) {
    Command c;
    std::string problem;
    if (!to_command(m, c, problem) || !within_velocity_limits(c, problem)) {
      ++commands_rejected_;
      log::warn("user/command ", m.sequence_number(), " rejected: ", problem);
      return false;
    }
    const PlanOutcome o = planner_.command(c, tick);
    note(o, "user/command " + std::to_string(m.sequence_number()));
    if (o.result == PlanOutcome::Result::kRejected) {
      ++commands_rejected_;
      return false;
    }
    ++commands_answered_;
    if (o.result != PlanOutcome::Result::kNewPlan) return false;
    publish();
    return true;
  }

  static Touchdown touchdown_of(const lola_msgs::msg::ExecutedModification& m) {
    Touchdown td;
    td.step_index = m.touchdown_step_index();
    td.side = m.touchdown_side() == 0 ? Foot::kLeft : Foot::kRight;
    td.pose = {m.touchdown_position()[0], m.touchdown_position()[1], m.touchdown_yaw()};
    // The CoM offset of the touchdown's tick, not the sample's: the sample read may be a later
    // one (the topic keeps the last), and which one depends on when this process read it.
    td.com_offset = {m.touchdown_com_offset()[0], m.touchdown_com_offset()[1]};
    td.com_velocity_offset = {m.touchdown_com_velocity_offset()[0],
                              m.touchdown_com_velocity_offset()[1]};
    td.com_offset_tick = static_cast<Tick>(m.touchdown_tick());
    return td;
  }

  void handle_modification(const lola_msgs::msg::ExecutedModification& m) {
    if (m.touchdown_count() <= last_touchdown_count_) return;  // no new touchdown
    last_touchdown_count_ = m.touchdown_count();
    answer_touchdown(m);
    // Every touchdown is answered on `plan` (touchdowns_answered): by the re-anchored
    // revision, or by the current one again when the plan stays or the touchdown is ignored.
    publish();
  }

  /// Re-anchors the following steps at the touchdown, if it is valid and changes the plan.
  void answer_touchdown(const lola_msgs::msg::ExecutedModification& m) {
    const Touchdown td = touchdown_of(m);
    if (!std::isfinite(td.pose.x) || !std::isfinite(td.pose.y) || !std::isfinite(td.pose.yaw) ||
        !td.com_offset.allFinite() || !td.com_velocity_offset.allFinite() ||
        m.touchdown_side() > 1) {
      ++touchdowns_ignored_;
      log::warn("touchdown of step ", td.step_index,
                " ignored: pose or CoM offset not finite, or no such foot");
      return;
    }
    const Tick at = effective_tick(m.touchdown_tick());
    if (at != static_cast<Tick>(m.touchdown_tick()) + lead_)
      log::warn("touchdown of step ", td.step_index, " at tick ", m.touchdown_tick(),
                " arrived at tick ", now_, ", too late for its lead: re-anchored from tick ", at);
    const PlanOutcome o = planner_.touchdown(td, at);
    if (o.result == PlanOutcome::Result::kUnchanged && !o.reason.empty()) {
      ++touchdowns_ignored_;
      log::warn(o.reason);
      return;
    }
    note(o, "touchdown of step " + std::to_string(td.step_index));
    if (o.result == PlanOutcome::Result::kNewPlan) ++reanchors_;
  }

  void note(const PlanOutcome& o, const std::string& what) {
    if (o.result == PlanOutcome::Result::kRejected) log::warn(what, " rejected: ", o.reason);
    if (o.below_zmp_margin) {
      ++below_margin_;
      log::warn(what, ": the best plan keeps the ZMP only ", o.min_zmp_margin_m,
                " m inside the support polygon");
    }
    if (o.extra_kept_steps > 0)
      log::info(what, ": ", o.extra_kept_steps, " more planned steps kept to stay feasible");
  }

  void publish() {
    pattern::to_message(planner_.pattern(), message_);
    message_.tick(now_);
    message_.stamp_ns(stamp_ns_);
    message_.touchdowns_answered(last_touchdown_count_);
    // extend_until() publishes the extension starting at E once now + lead reaches E.
    const auto extension = planner_.next_extension();
    message_.next_replan_tick(
        extension ? static_cast<uint64_t>(std::max<Tick>(*extension - lead_, 1)) : 0);
    if (plan_out_.publish(message_)) ++plans_published_;
    log::debug("plan revision ", message_.revision(), " from tick ", message_.start_tick(), ": ",
               message_.segments().size(), " segments, ", message_.footsteps().size(),
               " footsteps");
  }

  bus::NodeContext& ctx_;
  const PlannerNodeConfig& config_;
  Planner planner_;
  const Tick lead_;
  const Tick min_lead_;
  bus::Writer<lola_msgs::msg::WalkingPlanPubSubType> plan_out_;
  bus::Reader<lola_msgs::msg::UserCommandPubSubType> commands_;
  bus::Reader<lola_msgs::msg::ExecutedModificationPubSubType> modifications_;
  std::unique_ptr<TickSource> ticks_;
  std::atomic<int64_t>& commands_received_;
  std::atomic<int64_t>& commands_answered_;
  std::atomic<int64_t>& commands_rejected_;
  std::atomic<int64_t>& commands_repeated_;
  std::atomic<int64_t>& plans_published_;
  std::atomic<int64_t>& extensions_;
  std::atomic<int64_t>& reanchors_;
  std::atomic<int64_t>& touchdowns_ignored_;
  std::atomic<int64_t>& below_margin_;
  std::atomic<int64_t>& tick_resets_;
  std::atomic<int64_t>& ticks_stray_;  // newest ticks that did not continue the device's count
  device::TickSequence ticks_seen_;
  std::set<uint32_t> answered_;  // sequence numbers of the commands answered
  uint32_t last_touchdown_count_ = 0;
  uint64_t now_ = 0;
  int64_t stamp_ns_ = 0;
  lola_msgs::msg::WalkingPlan message_{};
};

}  // namespace

int run_planner_node(bus::NodeContext& ctx, const model::Robot& robot,
                     const PlannerNodeConfig& config) {
  PlannerNode node(ctx, robot, config);
  return node.run();
}

}  // namespace lola::planner
