#include "lola/planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "lola/pattern/validation.hpp"
#include "lola/planner/lipm.hpp"

namespace lola::planner {
namespace {

using pattern::Channel;
using pattern::FootAxis;
using pattern::Segment;
using pattern::WalkingPattern;

constexpr double kDt = pattern::kTickPeriodS;
Tick to_ticks(double seconds) {
  return static_cast<Tick>(std::llround(seconds / kDt));
}
double to_seconds(Tick ticks) {
  return static_cast<double>(ticks) * kDt;
}
int index_of(Foot f) {
  return pattern::foot_index(f);
}

/// The ZMP shapes the LIPM conditions are solved with, on u in [0, 1], peak 1; zero with zero
/// slope at both ends, so the ZMP stays C1. The early one acts on the DCM at the re-plan
/// time (its weight decays as e^{-omega t}), the late one on the final rest.
constexpr double kShapePeak = 0.03456;  // max of u^2 (1-u)^3 (at u = 0.4)
constexpr Coefficients kEarlyShape{0.0,
                                   0.0,
                                   1.0 / kShapePeak,
                                   -3.0 / kShapePeak,
                                   3.0 / kShapePeak,
                                   -1.0 / kShapePeak};  // u^2 (1-u)^3
constexpr Coefficients kLateShape{
    0.0, 0.0, 0.0, 1.0 / kShapePeak, -2.0 / kShapePeak, 1.0 / kShapePeak};  // u^3 (1-u)^2
/// The double support ZMP transition, 3u^2 - 2u^3: zero slope at both ends.
constexpr Coefficients kTransition{0.0, 0.0, 3.0, -2.0, 0.0, 0.0};

/// A channel under construction: pieces with tick times relative to the new plan's start.
struct Piece {
  Tick begin = 0;
  Tick duration = 0;
  Coefficients c{};  // in s = t - begin [s]
  Tick end() const { return begin + duration; }
};
using Track = std::vector<Piece>;

void append(Track& track, Tick duration, const Coefficients& c) {
  if (duration <= 0) return;
  const Tick begin = track.empty() ? 0 : track.back().end();
  track.push_back({begin, duration, c});
}

ChannelState evaluate(const Track& track, Tick tick) {
  for (const Piece& p : track)
    if (tick < p.end()) return pattern::evaluate_polynomial(p.c, to_seconds(tick - p.begin));
  return pattern::evaluate_polynomial(track.back().c, to_seconds(track.back().duration));
}

/// wa * a + wb * b on the union of their knots (both cover the same span).
Track weighted_sum(const Track& a, double wa, const Track& b, double wb) {
  Track out;
  std::size_t i = 0, j = 0;
  const Tick end = a.back().end();
  for (Tick t = 0; t < end;) {
    while (a[i].end() <= t)
      ++i;
    while (b[j].end() <= t)
      ++j;
    const Tick next = std::min(a[i].end(), b[j].end());
    out.push_back({t, next - t,
                   pattern::combine_polynomials(
                       wa, pattern::shift_polynomial(a[i].c, to_seconds(t - a[i].begin)), wb,
                       pattern::shift_polynomial(b[j].c, to_seconds(t - b[j].begin)))});
    t = next;
  }
  return out;
}

/// The track plus `c` (in s = t - begin) on [begin, begin + duration), its pieces split there.
Track add_term(const Track& track, Tick begin, Tick duration, const Coefficients& c) {
  const Tick end = begin + duration;
  Track out;
  for (const Piece& p : track) {
    Tick cuts[4] = {p.begin, std::clamp(begin, p.begin, p.end()), std::clamp(end, p.begin, p.end()),
                    p.end()};
    for (int k = 0; k < 3; ++k) {
      if (cuts[k + 1] <= cuts[k]) continue;
      Coefficients coefficients = pattern::shift_polynomial(p.c, to_seconds(cuts[k] - p.begin));
      if (cuts[k] >= begin && cuts[k + 1] <= end)
        coefficients = pattern::combine_polynomials(
            1.0, coefficients, 1.0, pattern::shift_polynomial(c, to_seconds(cuts[k] - begin)));
      out.push_back({cuts[k], cuts[k + 1] - cuts[k], coefficients});
    }
  }
  return out;
}

std::vector<Segment> to_segments(const Track& track) {
  std::vector<Segment> segments;
  segments.reserve(track.size());
  for (const Piece& p : track) {
    Segment s;
    s.t_begin_s = to_seconds(p.begin);
    s.duration_s = to_seconds(p.duration);
    s.coefficients = p.c;
    segments.push_back(s);
  }
  return segments;
}

/// Channel `c` of `old` (started at `old_start`) over the absolute ticks [from, to), as pieces
/// of a track that starts at `from`.
Track copy_channel(const WalkingPattern& old, Tick old_start, Channel c, Tick from, Tick to) {
  Track track;
  for (int i = 0; i < old.segment_count(c); ++i) {
    const Segment& s = old.segment(c, i);
    const Tick begin = old_start + to_ticks(s.t_begin_s);
    const Tick end = begin + to_ticks(s.duration_s);
    const Tick a = std::max(begin, from), b = std::min(end, to);
    if (b <= a) continue;
    track.push_back(
        {a - from, b - a, pattern::shift_polynomial(s.coefficients, to_seconds(a - begin))});
  }
  return track;
}

Eigen::Vector2d midpoint(const std::array<FootPose, 2>& feet) {
  return 0.5 * (feet[0].pose.position() + feet[1].pose.position());
}

double jerk_at(const WalkingPattern& p, Channel c, double t) {
  const Segment* s = p.segment_at(c, t);
  return s ? pattern::polynomial_jerk(s->coefficients, t - s->t_begin_s) : 0.0;
}

}  // namespace

struct Planner::Draft {
  WalkingPattern pattern;
  Tick end = 0;
  std::vector<PlannedStep> steps;  // in the air at the start, or later
  std::array<FootPose, 2> feet_at_start;
  std::array<int64_t, 2> feet_at_start_step{-1, -1};
  std::vector<ZmpPhase> phases;
  std::vector<ZmpOffset> offsets;
  Intent intent;
  WalkingFrame frame;
  std::optional<Tick> next_extension;
  double min_margin = 0.0;
  int extra_kept = 0;
  int future_steps_available = 0;  // planned steps that could still be kept
};

Planner::Planner(const PlannerConfig& config, const RobotStance& robot)
    : config_(config), robot_(robot), limits_(config.limits, robot.sole) {
  const TimingConfig& t = config.timing;
  const Tick step = to_ticks(t.step_time_s);
  durations_.double_support = to_ticks(t.step_time_s * t.double_support_ratio);
  durations_.single_support = step - durations_.double_support;
  if (durations_.double_support < 1 || durations_.single_support < 2)
    throw std::invalid_argument(
        "planner: step_time_s and double_support_ratio leave no single "
        "or no double support");
  weight_shift_ = to_ticks(t.start_weight_shift_s);
  final_shift_ = to_ticks(t.final_shift_s);
  final_hold_ = to_ticks(t.final_hold_s);
  blend_ = to_ticks(config.replan.blend_s);
  dcm_adjust_ = to_ticks(config.lipm.dcm_adjust_s);
  max_piece_ = std::max<Tick>(1, to_ticks(config.lipm.max_piece_s));
  min_change_lead_ = to_ticks(config.replan.min_change_lead_s);
  min_retarget_ = to_ticks(config.replan.min_retarget_s);
  check_period_ = std::max<Tick>(1, to_ticks(config.lipm.zmp_check_period_s));
  com_height_ = config.lipm.com_height_m > 0.0 ? config.lipm.com_height_m : robot.com_height_m;
  if (!(com_height_ > 0.0))
    throw std::invalid_argument("planner: no CoM height (lipm.com_height_m and the robot's are 0)");
  omega_ = std::sqrt(config.lipm.gravity / com_height_);
}

void Planner::start(Tick tick) {
  start_ = tick;
  steps_.clear();
  feet_at_start_ = robot_.feet;
  feet_at_start_step_ = {-1, -1};
  const Eigen::Vector2d centre = midpoint(robot_.feet);
  phases_ = {ZmpPhase{tick, tick + final_hold_, centre, centre}};
  offsets_.clear();
  const double mean_yaw = 0.5 * (robot_.feet[0].pose.yaw + robot_.feet[1].pose.yaw);
  frame_.reset(tick, {centre.x(), centre.y(), mean_yaw});
  intent_ = Intent{};
  intent_.stop_tick = tick;
  next_extension_.reset();
  recent_.clear();
  sequence_ = 0;
  revision_ = 1;

  std::array<std::vector<Segment>, pattern::kChannelCount> channels;
  auto hold = [&](Channel c, double value) {
    Segment s;
    s.duration_s = to_seconds(final_hold_);
    s.coefficients = pattern::constant_polynomial(value);
    channels[pattern::channel_index(c)] = {s};
  };
  hold(Channel::kComX, centre.x());
  hold(Channel::kComY, centre.y());
  hold(Channel::kComZ, com_height_);
  hold(Channel::kBodyRoll, 0.0);
  hold(Channel::kBodyPitch, 0.0);
  hold(Channel::kBodyYaw, mean_yaw);
  for (const Foot f : {Foot::kLeft, Foot::kRight}) {
    const FootPose& p = robot_.feet[index_of(f)];
    hold(pattern::foot_channel(f, FootAxis::kX), p.pose.x);
    hold(pattern::foot_channel(f, FootAxis::kY), p.pose.y);
    hold(pattern::foot_channel(f, FootAxis::kZ), p.z);
    hold(pattern::foot_channel(f, FootAxis::kYaw), p.pose.yaw);
    hold(pattern::foot_channel(f, FootAxis::kToe), 0.0);
  }
  pattern_ = WalkingPattern{};
  pattern_.set_segments(channels);
  pattern_.revision = revision_;
  pattern_.start_tick = static_cast<uint64_t>(tick);
  pattern_.tick = static_cast<uint64_t>(tick);
  pattern_.step_time_s = config_.timing.step_time_s;
  pattern_.double_support_ratio = config_.timing.double_support_ratio;
  pattern_.com_height_m = com_height_;
}

void Planner::continue_revisions_after(uint32_t revision) {
  revision_ = std::max(revision_, revision);
}

PlanOutcome Planner::command(const Command& command, Tick tick) {
  const Tick t = std::max(tick, start_);
  Intent intent;
  WalkingFrame frame = frame_;
  const bool after_list = intent_.kind == IntentKind::kFootsteps;
  switch (command.mode) {
    case Command::Mode::kStand:
      intent.kind = IntentKind::kStand;
      intent.stop_tick = t + weight_shift_;
      intent.reset_frame = after_list;
      if (!after_list) frame.set_velocity(intent.stop_tick, {});
      break;
    case Command::Mode::kStepInPlace:
    case Command::Mode::kWalk:
      intent.kind = IntentKind::kWalk;
      intent.velocity =
          command.mode == Command::Mode::kWalk ? limits_.clamp(command.velocity) : Velocity{};
      intent.reset_frame = after_list;
      // The frame starts moving when a first step from standing would lift off, so a walk
      // covers the commanded velocity times the commanded time, starting and stopping alike.
      if (!after_list) frame.set_velocity(t + weight_shift_, intent.velocity);
      break;
    case Command::Mode::kFootsteps: {
      if (command.footsteps.empty())
        return {PlanOutcome::Result::kRejected, "FOOTSTEPS without footsteps"};
      for (std::size_t k = 0; k < command.footsteps.size(); ++k) {
        const FootPose& p = command.footsteps[k].target;
        if (!std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) || !std::isfinite(p.pose.yaw) ||
            !std::isfinite(p.z))
          return {PlanOutcome::Result::kRejected,
                  "footstep " + std::to_string(k) + ": a position or yaw is not finite"};
      }
      intent.kind = IntentKind::kFootsteps;
      intent.footsteps = command.footsteps;
      break;
    }
  }
  PlanOutcome outcome = adopt(t, intent, frame, true, std::nullopt);
  if (outcome.result == PlanOutcome::Result::kNewPlan) {
    sequence_ = command.sequence;
    pattern_.command_sequence = sequence_;
  }
  return outcome;
}

PlanOutcome Planner::touchdown(const Touchdown& touchdown, Tick tick) {
  const auto it = std::find_if(recent_.begin(), recent_.end(), [&](const PlannedStep& s) {
    return s.index == touchdown.step_index;
  });
  if (it == recent_.end())
    return {PlanOutcome::Result::kUnchanged,
            "touchdown of step " + std::to_string(touchdown.step_index) + ": not a planned step"};
  if (it->side != touchdown.side)
    return {PlanOutcome::Result::kUnchanged,
            "touchdown of step " + std::to_string(touchdown.step_index) + ": reported for the " +
                pattern::foot_name(touchdown.side) + " foot, planned for the " +
                pattern::foot_name(it->side)};
  const Pose2 planned = it->target.pose;
  const double error = std::hypot(touchdown.pose.x - planned.x, touchdown.pose.y - planned.y);
  const double yaw_error = std::abs(wrap_angle(touchdown.pose.yaw - planned.yaw));
  if (error < config_.replan.reanchor_threshold_m &&
      yaw_error < config_.replan.reanchor_yaw_threshold_rad)
    return {};
  Reanchor reanchor{touchdown.step_index, planned, touchdown.pose, touchdown.com_offset,
                    touchdown.com_velocity_offset, touchdown.com_offset_tick};
  reanchor.actual.yaw = planned.yaw + wrap_angle(touchdown.pose.yaw - planned.yaw);  // unwrapped
  Intent intent = intent_;
  for (std::size_t k = 0; k < intent.footsteps.size(); ++k) {
    if (intent.list_first_index + static_cast<int64_t>(k) > touchdown.step_index) {
      Pose2& p = intent.footsteps[k].target.pose;
      p = reanchor_pose(p, reanchor.planned, reanchor.actual);
    }
  }
  WalkingFrame frame = frame_;
  frame.reanchor(reanchor.planned, reanchor.actual);
  PlanOutcome outcome = adopt(std::max(tick, start_), intent, frame, false, reanchor);
  for (PlannedStep& s : recent_)
    if (s.index == touchdown.step_index) s.target.pose = reanchor.actual;
  return outcome;
}

PlanOutcome Planner::replan(Tick tick) {
  return adopt(std::max(tick, start_), intent_, frame_, false, std::nullopt);
}

PlanOutcome Planner::adopt(Tick tick, const Intent& intent, const WalkingFrame& frame,
                           bool is_command, const std::optional<Reanchor>& reanchor) {
  std::optional<Draft> chosen, best;
  std::string problem;
  for (int extra = 0; extra <= config_.replan.max_extra_kept_steps; ++extra) {
    std::optional<Draft> draft = build(tick, intent, frame, extra, reanchor, problem);
    if (!draft) break;  // infeasible footsteps or a plan that does not fit: keeping more won't help
    if (draft->min_margin >= config_.lipm.zmp_margin_m) {
      chosen = std::move(draft);
      break;
    }
    const bool more = draft->future_steps_available > extra;
    if (!best || draft->min_margin > best->min_margin) best = std::move(draft);
    if (!more) break;
  }
  PlanOutcome outcome;
  if (!chosen) {
    if (!best) {
      outcome.result = PlanOutcome::Result::kRejected;
      outcome.reason = problem;
      return outcome;
    }
    if (is_command) {
      std::ostringstream why;
      why << "the ZMP would come within " << best->min_margin
          << " m of the support polygon's edge (zmp_margin_m " << config_.lipm.zmp_margin_m
          << "), even keeping " << best->extra_kept << " more planned steps";
      outcome.result = PlanOutcome::Result::kRejected;
      outcome.reason = why.str();
      outcome.min_zmp_margin_m = best->min_margin;
      return outcome;
    }
    // An extension or a re-anchor has to happen: the best plan it allows.
    outcome.below_zmp_margin = true;
    chosen = std::move(best);
  }
  Draft& d = *chosen;
  ++revision_;
  pattern_ = std::move(d.pattern);
  pattern_.revision = revision_;
  pattern_.command_sequence = sequence_;
  start_ = tick;
  steps_ = std::move(d.steps);
  feet_at_start_ = d.feet_at_start;
  feet_at_start_step_ = d.feet_at_start_step;
  phases_ = std::move(d.phases);
  offsets_ = std::move(d.offsets);
  intent_ = std::move(d.intent);
  frame_ = std::move(d.frame);
  next_extension_ = d.next_extension;
  remember(steps_);
  outcome.result = PlanOutcome::Result::kNewPlan;
  outcome.extra_kept_steps = d.extra_kept;
  outcome.min_zmp_margin_m = d.min_margin;
  return outcome;
}

void Planner::remember(const std::vector<PlannedStep>& steps) {
  constexpr std::size_t kRemembered = 32;
  for (const PlannedStep& s : steps) {
    auto it = std::find_if(recent_.begin(), recent_.end(),
                           [&](const PlannedStep& r) { return r.index == s.index; });
    if (it != recent_.end())
      *it = s;
    else
      recent_.push_back(s);
  }
  std::sort(recent_.begin(), recent_.end(),
            [](const PlannedStep& a, const PlannedStep& b) { return a.index < b.index; });
  while (recent_.size() > kRemembered)
    recent_.pop_front();
}

std::optional<Planner::Draft> Planner::build(Tick t_r, const Intent& intent_in,
                                             const WalkingFrame& frame_in, int extra_kept,
                                             const std::optional<Reanchor>& reanchor,
                                             std::string& problem) const {
  Draft d;
  d.intent = intent_in;
  d.frame = frame_in;
  d.extra_kept = extra_kept;
  const double t_old = pattern_.time_of(static_cast<uint64_t>(t_r));

  // 1. Where the feet are at t_r, which step is in the air, which planned steps are kept.
  std::array<FootPose, 2> feet = feet_at_start_;
  std::array<int64_t, 2> feet_step = feet_at_start_step_;
  std::optional<PlannedStep> in_flight;
  bool retarget = false;
  std::vector<PlannedStep> kept, dropped;
  int extra = 0;
  for (PlannedStep s : steps_) {
    const bool moved = reanchor && s.index >= reanchor->step_index;
    if (s.touchdown <= t_r) {
      feet[index_of(s.side)] = s.target;
      feet_step[index_of(s.side)] = s.index;
    } else if (s.liftoff <= t_r) {
      // Re-aimed only with time left to do it smoothly; otherwise it lands as planned.
      retarget = moved && s.touchdown - t_r >= min_retarget_;
      if (retarget)
        s.target.pose = reanchor_pose(s.target.pose, reanchor->planned, reanchor->actual);
      in_flight = s;
    } else {
      if (moved) s.target.pose = reanchor_pose(s.target.pose, reanchor->planned, reanchor->actual);
      if (dropped.empty() && s.liftoff <= t_r + min_change_lead_) {
        kept.push_back(s);
      } else if (dropped.empty() && extra < extra_kept) {
        kept.push_back(s);
        ++extra;
      } else {
        dropped.push_back(s);
      }
    }
  }
  d.future_steps_available =
      static_cast<int>(std::count_if(steps_.begin(), steps_.end(), [&](const PlannedStep& s) {
        return s.liftoff > t_r + min_change_lead_;
      }));
  for (int f = 0; f < 2; ++f)
    if (reanchor && feet_step[f] == reanchor->step_index) feet[f].pose = reanchor->actual;
  d.feet_at_start = feet;
  d.feet_at_start_step = feet_step;

  // 2. The new steps after the kept ones.
  std::array<FootPose, 2> feet_after = feet;
  std::optional<PlannedStep> last = in_flight;
  if (in_flight) feet_after[index_of(in_flight->side)] = in_flight->target;
  for (const PlannedStep& s : kept) {
    feet_after[index_of(s.side)] = s.target;
    last = s;
  }
  StepSequenceStart sequence;
  sequence.feet = feet_after;
  sequence.first_index =
      last ? last->index + 1
           : static_cast<uint32_t>(std::max<int64_t>(0, std::max(feet_step[0], feet_step[1]) + 1));
  if (!dropped.empty()) {
    sequence.first_liftoff = dropped.front().liftoff;  // the step clock goes on
  } else {
    // Standing, or stopping after the kept steps: a weight shift precedes a first step.
    sequence.first_liftoff = std::max(last ? last->touchdown : t_r, t_r) + weight_shift_;
  }
  if (last)
    sequence.first_side = pattern::other_foot(last->side);
  else if (!dropped.empty())
    sequence.first_side = dropped.front().side;  // the weight may already be shifting for it
  const Tick motion_onset = t_r + weight_shift_;
  if (d.intent.reset_frame) {
    const Eigen::Vector2d c = midpoint(feet_after);
    d.frame.reset(motion_onset,
                  {c.x(), c.y(), 0.5 * (feet_after[0].pose.yaw + feet_after[1].pose.yaw)});
    if (d.intent.kind == IntentKind::kWalk) d.frame.set_velocity(motion_onset, d.intent.velocity);
    d.intent.reset_frame = false;
  }
  std::vector<PlannedStep> fresh;
  const int horizon = config_.replan.horizon_steps;
  switch (d.intent.kind) {
    case IntentKind::kWalk:
      fresh = frame_steps(d.frame, Gait::kWalk, 0, horizon, sequence, durations_, limits_);
      if (!fresh.empty()) d.next_extension = fresh.front().liftoff;
      break;
    case IntentKind::kStand:
      fresh =
          frame_steps(d.frame, Gait::kStand, d.intent.stop_tick, 0, sequence, durations_, limits_);
      break;
    case IntentKind::kFootsteps: {
      std::vector<FootstepRequest>& list = d.intent.footsteps;
      if (d.intent.list_first_index < 0) d.intent.list_first_index = sequence.first_index;
      const int64_t planned_for_good =
          static_cast<int64_t>(sequence.first_index) - d.intent.list_first_index;
      if (planned_for_good > 0) {
        list.erase(list.begin(), list.begin() + std::min<int64_t>(planned_for_good, list.size()));
        d.intent.list_first_index = sequence.first_index;
      }
      const std::vector<FootstepRequest> now(
          list.begin(), list.begin() + std::min<std::size_t>(list.size(), horizon));
      fresh = requested_steps(now, sequence, durations_, limits_, problem);
      if (!problem.empty()) return std::nullopt;
      if (list.size() > now.size() && !fresh.empty()) d.next_extension = fresh.front().liftoff;
      break;
    }
  }
  d.steps.clear();
  if (in_flight) d.steps.push_back(*in_flight);
  d.steps.insert(d.steps.end(), kept.begin(), kept.end());
  d.steps.insert(d.steps.end(), fresh.begin(), fresh.end());
  if (static_cast<int>(d.steps.size()) > pattern::kMaxFootsteps) {
    problem = "the plan has more footsteps than a WalkingPlan carries";
    return std::nullopt;
  }

  // 3. ZMP reference phases from t_r.
  const auto current = std::find_if(phases_.rbegin(), phases_.rend(),
                                    [&](const ZmpPhase& p) { return p.begin <= t_r; });
  const ZmpPhase in_progress = current != phases_.rend() ? *current : phases_.front();
  std::vector<ZmpPhase>& phases = d.phases;
  std::array<FootPose, 2> ground = feet;
  std::size_t next = 0;
  std::vector<PlannedStep> rest(kept);
  rest.insert(rest.end(), fresh.begin(), fresh.end());
  // The last piece must rest on a constant ZMP: every ZMP term still running ends before it.
  Tick terms_end = t_r + blend_;
  for (const ZmpOffset& o : offsets_)
    if (o.begin <= t_r && t_r < o.end) terms_end = std::max(terms_end, o.end);
  Eigen::Vector2d point;
  Tick t = t_r;
  bool ended = false;
  auto support_of = [&](const PlannedStep& s) {
    return ground[index_of(pattern::other_foot(s.side))].pose.position();
  };
  if (in_flight) {
    point = support_of(*in_flight);
    phases.push_back({t_r, in_flight->touchdown, point, point});
    ground[index_of(in_flight->side)] = in_flight->target;
    t = in_flight->touchdown;
  } else {
    // A double support (or standing) in progress: a transition keeps its start and origin.
    const bool transition = in_progress.from != in_progress.to && in_progress.end > t_r;
    const Tick begin = transition ? in_progress.begin : t_r;
    const Eigen::Vector2d from = transition ? in_progress.from : in_progress.to;
    if (!rest.empty()) {
      point = support_of(rest[0]);
      phases.push_back({begin, rest[0].liftoff, from, point});
      t = rest[0].liftoff;
    } else {
      point = midpoint(ground);
      const bool same = transition && (in_progress.to - point).norm() < 1e-12;
      const Tick end = std::max(same ? in_progress.end : t_r + final_shift_, terms_end);
      phases.push_back({begin, end, from, point});
      phases.push_back({end, end + final_hold_, point, point});
      ended = true;
    }
  }
  if (!ended) {
    for (; next < rest.size(); ++next) {
      const PlannedStep& s = rest[next];
      const Eigen::Vector2d support = support_of(s);
      if (s.liftoff > t) phases.push_back({t, s.liftoff, point, support});
      phases.push_back({s.liftoff, s.touchdown, support, support});
      ground[index_of(s.side)] = s.target;
      point = support;
      t = s.touchdown;
    }
    const Eigen::Vector2d centre = midpoint(ground);
    const Tick rest_from = std::max(t + final_shift_, terms_end);
    phases.push_back({t, rest_from, point, centre});
    phases.push_back({rest_from, rest_from + final_hold_, centre, centre});
  }
  d.end = phases.back().end;
  const ZmpPhase& last_transition = phases[phases.size() - 2];

  // 4. ZMP terms: those of the old plan still running, the blend into the new reference, and
  // the two adjustments the LIPM conditions are solved with.
  for (const ZmpOffset& o : offsets_)
    if (o.begin <= t_r && t_r < o.end) d.offsets.push_back(o);
  auto reference = [&](int axis, Tick a) {
    // The reference ZMP polynomial in s = t - a, for a tick a inside a phase (and offsets).
    const auto phase = std::find_if(phases.rbegin(), phases.rend(),
                                    [&](const ZmpPhase& p) { return p.begin <= a; });
    const ZmpPhase& p = phase != phases.rend() ? *phase : phases.front();
    Coefficients c = pattern::constant_polynomial(p.from[axis]);
    if (p.from[axis] != p.to[axis]) {
      const Coefficients h = pattern::shift_polynomial(
          pattern::stretch_polynomial(kTransition, to_seconds(p.end - p.begin)),
          to_seconds(a - p.begin));
      c = pattern::combine_polynomials(1.0, c, p.to[axis] - p.from[axis], h);
    }
    for (const ZmpOffset& o : d.offsets)
      if (o.begin <= a && a < o.end)
        c = pattern::combine_polynomials(
            1.0, c, 1.0, pattern::shift_polynomial(axis == 0 ? o.x : o.y, to_seconds(a - o.begin)));
    return c;
  };
  const Channel com_channels[2] = {Channel::kComX, Channel::kComY};
  ChannelState com_start[2];
  Eigen::Vector2d absorbed = Eigen::Vector2d::Zero(), absorbed_rate = Eigen::Vector2d::Zero();
  if (reanchor && reanchor->com_offset.allFinite() && reanchor->com_velocity_offset.allFinite()) {
    const double ahead = t_r > reanchor->com_offset_tick ? to_seconds(t_r - reanchor->com_offset_tick) : 0.0;
    absorbed = reanchor->com_offset + ahead * reanchor->com_velocity_offset;
    absorbed_rate = reanchor->com_velocity_offset;
  }
  {
    ZmpOffset blend{t_r, t_r + blend_, {}, {}};
    const double w2 = 1.0 / (omega_ * omega_);
    for (int axis = 0; axis < 2; ++axis) {
      com_start[axis] = pattern_.evaluate(com_channels[axis], t_old);
      com_start[axis].position += absorbed[axis];
      com_start[axis].velocity += absorbed_rate[axis];
      // The ZMP the running plan implies, from the CoM the consumers evaluate.
      const double p = com_start[axis].position - com_start[axis].acceleration * w2;
      const double p_rate =
          com_start[axis].velocity - jerk_at(pattern_, com_channels[axis], t_old) * w2;
      const ChannelState ref = pattern::evaluate_polynomial(reference(axis, t_r), 0.0);
      (axis == 0 ? blend.x : blend.y) = pattern::quintic_hermite(
          {p - ref.position, p_rate - ref.velocity, 0.0}, {}, to_seconds(blend_));
    }
    d.offsets.push_back(blend);
  }
  const ZmpOffset start_window{t_r, t_r + std::min(dcm_adjust_, phases.back().begin - t_r), {}, {}};
  const ZmpOffset end_window{std::max(last_transition.begin, t_r), last_transition.end, {}, {}};

  // 5. Knots: every boundary, then pieces no longer than max_piece_s.
  std::vector<Tick> bounds{t_r, d.end};
  for (const ZmpPhase& p : phases) {
    bounds.push_back(p.begin);
    bounds.push_back(p.end);
  }
  for (const ZmpOffset& o : d.offsets) {
    bounds.push_back(o.begin);
    bounds.push_back(o.end);
  }
  for (const ZmpOffset* o : {&start_window, &end_window}) {
    bounds.push_back(o->begin);
    bounds.push_back(o->end);
  }
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  std::vector<Tick> knots;
  for (std::size_t i = 0; i + 1 < bounds.size(); ++i) {
    if (bounds[i] < t_r || bounds[i + 1] > d.end) continue;
    const Tick span = bounds[i + 1] - bounds[i];
    const Tick parts = (span + max_piece_ - 1) / max_piece_;
    for (Tick k = 0; k < parts; ++k)
      knots.push_back(bounds[i] + span * k / parts);
  }
  knots.push_back(d.end);

  // 6. The CoM of the LIPM, both axes.
  LipmAxisSolution solution[2];
  for (int axis = 0; axis < 2; ++axis) {
    LipmAxisProblem problem_axis;
    problem_axis.omega = omega_;
    problem_axis.initial = com_start[axis];
    for (std::size_t j = 0; j + 1 < knots.size(); ++j) {
      const Tick a = knots[j];
      problem_axis.durations.push_back(to_seconds(knots[j + 1] - a));
      problem_axis.zmp.push_back(reference(axis, a));
      auto shape = [&](const ZmpOffset& w, const Coefficients& unit) {
        if (a < w.begin || a >= w.end) return Coefficients{};
        return pattern::shift_polynomial(
            pattern::stretch_polynomial(unit, to_seconds(w.end - w.begin)),
            to_seconds(a - w.begin));
      };
      problem_axis.start_shape.push_back(shape(start_window, kEarlyShape));
      problem_axis.end_shape.push_back(shape(end_window, kLateShape));
    }
    try {
      solution[axis] = solve_lipm_axis(problem_axis);
    } catch (const std::invalid_argument& e) {
      problem = e.what();
      return std::nullopt;
    }
  }
  for (const auto& [window, unit, is_start] :
       {std::tuple{start_window, kEarlyShape, true}, std::tuple{end_window, kLateShape, false}}) {
    ZmpOffset o = window;
    const Coefficients shape = pattern::stretch_polynomial(unit, to_seconds(o.end - o.begin));
    const double ax = is_start ? solution[0].start_amplitude : solution[0].end_amplitude;
    const double ay = is_start ? solution[1].start_amplitude : solution[1].end_amplitude;
    o.x = pattern::combine_polynomials(ax, shape, 0.0, shape);
    o.y = pattern::combine_polynomials(ay, shape, 0.0, shape);
    d.offsets.push_back(o);
  }

  // 7. The channels, as tracks from t_r.
  const Tick span = d.end - t_r;
  std::array<Track, pattern::kChannelCount> tracks;
  auto track = [&](Channel c) -> Track& { return tracks[pattern::channel_index(c)]; };
  for (int axis = 0; axis < 2; ++axis) {
    const std::vector<Coefficients> pieces = solution[axis].hermite_pieces();
    Track& com = track(com_channels[axis]);
    for (std::size_t j = 0; j < pieces.size(); ++j)
      com.push_back({knots[j] - t_r, knots[j + 1] - knots[j], pieces[j]});
  }
  append(track(Channel::kComZ), span, pattern::constant_polynomial(com_height_));
  append(track(Channel::kBodyRoll), span, pattern::constant_polynomial(0.0));
  append(track(Channel::kBodyPitch), span, pattern::constant_polynomial(0.0));
  const double step_height = config_.swing.step_height_m;
  for (const Foot f : {Foot::kLeft, Foot::kRight}) {
    Track& x = track(pattern::foot_channel(f, FootAxis::kX));
    Track& y = track(pattern::foot_channel(f, FootAxis::kY));
    Track& z = track(pattern::foot_channel(f, FootAxis::kZ));
    Track& yaw = track(pattern::foot_channel(f, FootAxis::kYaw));
    append(track(pattern::foot_channel(f, FootAxis::kToe)), span,
           pattern::constant_polynomial(0.0));
    FootPose pose = feet[index_of(f)];
    Tick cursor = 0;
    auto stand = [&](Tick until) {
      const Tick duration = until - cursor;
      append(x, duration, pattern::constant_polynomial(pose.pose.x));
      append(y, duration, pattern::constant_polynomial(pose.pose.y));
      append(z, duration, pattern::constant_polynomial(pose.z));
      append(yaw, duration, pattern::constant_polynomial(pose.pose.yaw));
      cursor = std::max(cursor, until);
    };
    if (in_flight && in_flight->side == f) {
      const Tick touchdown = in_flight->touchdown;
      const Channel axes[3] = {pattern::foot_channel(f, FootAxis::kX),
                               pattern::foot_channel(f, FootAxis::kY),
                               pattern::foot_channel(f, FootAxis::kYaw)};
      const double targets[3] = {in_flight->target.pose.x, in_flight->target.pose.y,
                                 in_flight->target.pose.yaw};
      for (int k = 0; k < 3; ++k) {
        if (retarget)
          append(track(axes[k]), touchdown - t_r,
                 pattern::quintic_hermite(pattern_.evaluate(axes[k], t_old), {targets[k], 0.0, 0.0},
                                          to_seconds(touchdown - t_r)));
        else
          track(axes[k]) = copy_channel(pattern_, start_, axes[k], t_r, touchdown);
      }
      z = copy_channel(pattern_, start_, pattern::foot_channel(f, FootAxis::kZ), t_r, touchdown);
      cursor = touchdown - t_r;
      pose = in_flight->target;
    }
    for (const PlannedStep& s : rest) {
      if (s.side != f) continue;
      stand(s.liftoff - t_r);
      const Tick air = s.touchdown - s.liftoff;
      const double T = to_seconds(air);
      append(x, air, pattern::quintic_hermite({pose.pose.x, 0, 0}, {s.target.pose.x, 0, 0}, T));
      append(y, air, pattern::quintic_hermite({pose.pose.y, 0, 0}, {s.target.pose.y, 0, 0}, T));
      append(yaw, air,
             pattern::quintic_hermite({pose.pose.yaw, 0, 0}, {s.target.pose.yaw, 0, 0}, T));
      // Up and down: the two halves of 64 h u^3 (1-u)^3 matched at the apex (position,
      // velocity 0 and its acceleration -24 h / T^2), so the height is C2 through the apex.
      const double apex = std::max(pose.z, s.target.z) + step_height;
      const double apex_acceleration = -24.0 * step_height / (T * T);
      const Tick up = air / 2;
      append(
          z, up,
          pattern::quintic_hermite({pose.z, 0, 0}, {apex, 0, apex_acceleration}, to_seconds(up)));
      append(z, air - up,
             pattern::quintic_hermite({apex, 0, apex_acceleration}, {s.target.z, 0, 0},
                                      to_seconds(air - up)));
      cursor = s.touchdown - t_r;
      pose = s.target;
    }
    stand(span);
  }
  {
    // Upper body yaw: the mean of the feet's, joined to the running plan's within blend_s.
    Track body =
        weighted_sum(track(Channel::kLeftFootYaw), 0.5, track(Channel::kRightFootYaw), 0.5);
    const ChannelState running = pattern_.evaluate(Channel::kBodyYaw, t_old);
    const ChannelState mean = evaluate(body, 0);
    const Tick blend = std::min(blend_, span);
    body = add_term(body, 0, blend,
                    pattern::quintic_hermite(
                        {running.position - mean.position, running.velocity - mean.velocity,
                         running.acceleration - mean.acceleration},
                        {}, to_seconds(blend)));
    track(Channel::kBodyYaw) = std::move(body);
  }

  // 8. The pattern.
  std::array<std::vector<Segment>, pattern::kChannelCount> channels;
  std::size_t segment_count = 0;
  for (int c = 0; c < pattern::kChannelCount; ++c) {
    channels[c] = to_segments(tracks[c]);
    segment_count += channels[c].size();
  }
  if (segment_count > static_cast<std::size_t>(pattern::kMaxSegments)) {
    problem = "the plan has " + std::to_string(segment_count) +
              " segments, more than a WalkingPlan carries (" +
              std::to_string(pattern::kMaxSegments) + ")";
    return std::nullopt;
  }
  WalkingPattern& p = d.pattern;
  p.set_segments(channels);
  p.start_tick = static_cast<uint64_t>(t_r);
  p.tick = static_cast<uint64_t>(t_r);
  p.step_time_s = config_.timing.step_time_s;
  p.double_support_ratio = config_.timing.double_support_ratio;
  p.com_height_m = com_height_;
  p.absorbed_com_offset = absorbed;
  p.absorbed_com_velocity_offset = absorbed_rate;
  for (const PlannedStep& s : d.steps) {
    pattern::Footstep f;
    f.index = s.index;
    f.side = s.side;
    f.position = {s.target.pose.x, s.target.pose.y, s.target.z};
    f.yaw = s.target.pose.yaw;
    f.t_liftoff_s = to_seconds(s.liftoff - t_r);
    f.t_touchdown_s = to_seconds(s.touchdown - t_r);
    p.footsteps.push_back(f);
  }
  const pattern::PatternCheck check = pattern::validate(p);
  if (!check.ok()) {
    problem = "internal error, the plan is invalid: " + check.problem;
    return std::nullopt;
  }

  // 9. Its LIPM ZMP against the support polygon, sampled. After a re-anchor the ZMP first
  // blends from the planned to the actual foot: the check starts once it has.
  d.min_margin = std::numeric_limits<double>::infinity();
  pattern::PatternSample sample;
  const double w2 = 1.0 / (omega_ * omega_);
  for (Tick k = reanchor ? std::min(blend_, span) : 0; k <= span; k += check_period_) {
    p.evaluate(to_seconds(k), sample);
    std::array<Pose2, 2> stance;
    int count = 0;
    for (const Foot f : {Foot::kLeft, Foot::kRight}) {
      const pattern::FootSample& fs = sample.feet[index_of(f)];
      if (fs.contact == pattern::Contact::kStance)
        stance[count++] = {fs.position.x(), fs.position.y(), fs.yaw};
    }
    const Eigen::Vector2d zmp =
        sample.com_position.head<2>() - sample.com_acceleration.head<2>() * w2;
    d.min_margin = std::min(d.min_margin, support_margin(zmp, stance, count, robot_.sole));
  }
  return d;
}

}  // namespace lola::planner
