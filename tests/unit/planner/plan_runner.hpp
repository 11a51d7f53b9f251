// Runs the planner as the node does and the plans as a consumer does: commands take effect
// kLead ticks after they are given, extensions are made kLead ticks ahead, every plan goes
// through the WalkingPlan message into a PlanFollower, and the followed plan is sampled every
// tick (1 ms).
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "lola/model/robot_description.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"

namespace lola::planner::test {

inline constexpr Tick kLead = 250;  // the node's default replan_lead_s

inline const RobotStance& lola_stance() {
  static const RobotStance stance = nominal_stance(model::load_robot(
      std::string(LOLA_ROBOT_DIR) + "/lola.urdf", std::string(LOLA_ROBOT_DIR) + "/lola.yaml"));
  return stance;
}

inline Command walk(double vx, double vy = 0.0, double yaw_rate = 0.0) {
  Command c;
  c.mode = Command::Mode::kWalk;
  c.velocity = {vx, vy, yaw_rate};
  return c;
}
inline Command stand() {
  return Command{};
}
inline Command step_in_place() {
  Command c;
  c.mode = Command::Mode::kStepInPlace;
  return c;
}

/// One tick of the followed plan.
struct Tick1ms {
  Tick tick = 0;
  pattern::PatternSample sample;
  uint32_t revision = 0;
  bool switched = false;                           // a new revision became the followed one here
  std::optional<pattern::PatternSample> previous;  // on a switch: the old plan at this tick
};

class PlanRunner {
 public:
  explicit PlanRunner(const PlannerConfig& config = PlannerConfig{})
      : planner_(config, lola_stance()) {
    planner_.start(0);
    publish();
  }

  /// Gives `command` at tick `at` (it takes effect kLead later).
  void at(Tick at, Command command) { commands_.emplace(at, std::move(command)); }
  /// A touchdown reported at tick `at`.
  void touchdown_at(Tick at, Touchdown touchdown) { touchdowns_.emplace(at, touchdown); }

  /// Runs ticks up to `end` (inclusive), recording every tick.
  void run_until(Tick end) {
    for (; tick_ <= end; ++tick_) {
      for (auto it = commands_.begin(); it != commands_.end() && it->first == tick_;) {
        outcomes_.push_back(planner_.command(it->second, tick_ + kLead));
        if (outcomes_.back().result == PlanOutcome::Result::kNewPlan) publish();
        it = commands_.erase(it);
      }
      for (auto it = touchdowns_.begin(); it != touchdowns_.end() && it->first == tick_;) {
        outcomes_.push_back(planner_.touchdown(it->second, tick_ + kLead));
        if (outcomes_.back().result == PlanOutcome::Result::kNewPlan) publish();
        it = touchdowns_.erase(it);
      }
      if (planner_.next_extension() && tick_ + kLead >= *planner_.next_extension()) {
        outcomes_.push_back(planner_.replan(*planner_.next_extension()));
        if (outcomes_.back().result == PlanOutcome::Result::kNewPlan) publish();
      }
      Tick1ms record;
      record.tick = tick_;
      std::optional<pattern::PatternSample> before;
      if (follower_.has_pending() && static_cast<uint64_t>(tick_) >= follower_.pending().start_tick)
        before = follower_.active().evaluate(follower_.active().time_of(tick_));
      record.switched = follower_.advance(static_cast<uint64_t>(tick_));
      record.previous = before;
      const pattern::WalkingPattern& p = follower_.active();
      p.evaluate(p.time_of(static_cast<uint64_t>(tick_)), record.sample);
      record.revision = p.revision;
      timeline_.push_back(record);
    }
  }

  const std::vector<Tick1ms>& timeline() const { return timeline_; }
  const std::vector<pattern::WalkingPattern>& plans() const { return plans_; }
  const std::vector<PlanOutcome>& outcomes() const { return outcomes_; }
  const Planner& planner() const { return planner_; }
  /// The footsteps executed: each plan replaces the steps of the one before that had not
  /// landed at its start. Times are absolute [s].
  std::map<uint32_t, pattern::Footstep> footsteps() const {
    std::map<uint32_t, pattern::Footstep> steps;
    for (const auto& p : plans_) {
      const double start = static_cast<double>(p.start_tick) * pattern::kTickPeriodS;
      for (auto it = steps.begin(); it != steps.end();)
        it = it->second.t_touchdown_s > start + 1e-9 ? steps.erase(it) : std::next(it);
      for (const auto& f : p.footsteps) {
        pattern::Footstep absolute = f;
        absolute.t_liftoff_s += start;
        absolute.t_touchdown_s += start;
        steps[f.index] = absolute;
      }
    }
    return steps;
  }

 private:
  void publish() {
    lola_msgs::msg::WalkingPlan message;
    pattern::to_message(planner_.pattern(), message);
    const auto offer = follower_.offer(message);
    EXPECT_EQ(offer, pattern::PlanFollower::Offer::kAccepted) << follower_.problem();
    plans_.push_back(planner_.pattern());
  }

  Planner planner_;
  pattern::PlanFollower follower_;
  std::multimap<Tick, Command> commands_;
  std::multimap<Tick, Touchdown> touchdowns_;
  std::vector<Tick1ms> timeline_;
  std::vector<pattern::WalkingPattern> plans_;
  std::vector<PlanOutcome> outcomes_;
  Tick tick_ = 0;
};

/// The LIPM ZMP of a sample and its signed distance to the support polygon [m].
inline double zmp_margin(const pattern::PatternSample& s, double omega, const SoleSize& sole) {
  std::array<Pose2, 2> stance;
  int count = 0;
  for (int f = 0; f < 2; ++f)
    if (s.feet[f].contact == pattern::Contact::kStance)
      stance[count++] = {s.feet[f].position.x(), s.feet[f].position.y(), s.feet[f].yaw};
  const Eigen::Vector2d zmp =
      s.com_position.head<2>() - s.com_acceleration.head<2>() / (omega * omega);
  return support_margin(zmp, stance, count, sole);
}

}  // namespace lola::planner::test
