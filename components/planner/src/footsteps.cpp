#include "lola/planner/footsteps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace lola::planner {
namespace {

constexpr double kStanceTolerance = 1e-3;     // feet count as standing there within [m]
constexpr double kStanceYawTolerance = 5e-3;  // [rad]
constexpr int kMaxClosingSteps = 6;

}  // namespace

Pose2 integrate_velocity(const Pose2& start, const Velocity& v, double duration_s) {
  const double turn = v.yaw_rate * duration_s;
  double dx, dy;
  if (std::abs(turn) < 1e-9) {  // straight: the series of the arc below, to second order
    dx = v.vx * duration_s - 0.5 * v.vy * turn * duration_s;
    dy = v.vy * duration_s + 0.5 * v.vx * turn * duration_s;
  } else {
    const double w = v.yaw_rate;
    dx = (v.vx * std::sin(turn) + v.vy * (std::cos(turn) - 1.0)) / w;
    dy = (v.vx * (1.0 - std::cos(turn)) + v.vy * std::sin(turn)) / w;
  }
  return compose(start, {dx, dy, turn});
}

void WalkingFrame::reset(Tick tick, const Pose2& pose) {
  pieces_ = {Piece{tick, pose, {}}};
}

void WalkingFrame::set_velocity(Tick from, const Velocity& v) {
  const Pose2 pose = pose_at(from);
  pieces_.erase(std::remove_if(pieces_.begin(), pieces_.end(),
                               [&](const Piece& p) { return p.begin >= from; }),
                pieces_.end());
  pieces_.push_back({from, pose, v});
}

Pose2 WalkingFrame::pose_at(Tick tick) const {
  if (tick <= pieces_.front().begin) return pieces_.front().pose;
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), tick,
                             [](Tick t, const Piece& p) { return t < p.begin; });
  const Piece& p = *(it - 1);
  return integrate_velocity(p.pose, p.velocity,
                            static_cast<double>(tick - p.begin) * pattern::kTickPeriodS);
}

Velocity WalkingFrame::velocity_at(Tick tick) const {
  if (tick < pieces_.front().begin) return {};
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), tick,
                             [](Tick t, const Piece& p) { return t < p.begin; });
  return (it - 1)->velocity;
}

void WalkingFrame::reanchor(const Pose2& planned, const Pose2& actual) {
  for (Piece& p : pieces_)
    p.pose = reanchor_pose(p.pose, planned, actual);
}

Pose2 reanchor_pose(const Pose2& pose, const Pose2& planned, const Pose2& actual) {
  return compose(actual, relative(planned, pose));
}

StepLimits::StepLimits(const StepLimitsConfig& config, const SoleSize& sole)
    : config_(config), sole_(sole) {}

double StepLimits::min_lateral_distance(double relative_yaw) const {
  // A sole turned by psi reaches a |sin psi| + b cos psi towards the other foot (a, b its
  // half length and width); the other sole's half width and the clearance come on top.
  const double a = 0.5 * sole_.length, b = 0.5 * sole_.width;
  const double turned = b + a * std::abs(std::sin(relative_yaw)) +
                        b * std::abs(std::cos(relative_yaw)) + config_.foot_clearance_m;
  return std::max(config_.min_lateral_distance_m, turned);
}

FootPose StepLimits::clamp(const FootPose& stance, Foot side, const FootPose& desired) const {
  const Pose2 rel = relative(stance.pose, desired.pose);
  const double sign = side == Foot::kLeft ? 1.0 : -1.0;
  const double yaw_out =
      std::clamp(sign * wrap_angle(rel.yaw), -config_.max_yaw_in_rad, config_.max_yaw_out_rad);
  const double yaw = sign * yaw_out;
  const double x = std::clamp(rel.x, -config_.max_step_backward_m, config_.max_step_forward_m);
  const double lateral =
      std::clamp(sign * rel.y, min_lateral_distance(yaw),
                 std::max(config_.max_lateral_distance_m, min_lateral_distance(yaw)));
  return {compose(stance.pose, {x, sign * lateral, yaw}), desired.z};
}

std::string StepLimits::check(const FootPose& stance, Foot side, const FootPose& target) const {
  constexpr double kTolerance = 1e-9;
  const Pose2 rel = relative(stance.pose, target.pose);
  const double sign = side == Foot::kLeft ? 1.0 : -1.0;
  const double yaw = wrap_angle(rel.yaw);
  const char* other = side == Foot::kLeft ? "right" : "left";
  std::ostringstream why;
  if (rel.x > config_.max_step_forward_m + kTolerance)
    why << rel.x << " m ahead of the " << other << " foot, more than max_step_forward_m "
        << config_.max_step_forward_m;
  else if (rel.x < -config_.max_step_backward_m - kTolerance)
    why << -rel.x << " m behind the " << other << " foot, more than max_step_backward_m "
        << config_.max_step_backward_m;
  else if (sign * yaw > config_.max_yaw_out_rad + kTolerance)
    why << "turned out by " << sign * yaw << " rad from the " << other
        << " foot, more than max_yaw_out_rad " << config_.max_yaw_out_rad;
  else if (-sign * yaw > config_.max_yaw_in_rad + kTolerance)
    why << "turned in by " << -sign * yaw << " rad towards the " << other
        << " foot, more than max_yaw_in_rad " << config_.max_yaw_in_rad;
  else if (sign * rel.y < min_lateral_distance(yaw) - kTolerance)
    why << sign * rel.y << " m beside the " << other << " foot, closer than "
        << min_lateral_distance(yaw) << " m (the feet would touch or cross)";
  else if (sign * rel.y > config_.max_lateral_distance_m + kTolerance)
    why << sign * rel.y << " m beside the " << other << " foot, farther than "
        << "max_lateral_distance_m " << config_.max_lateral_distance_m;
  return why.str();
}

Velocity StepLimits::clamp(const Velocity& v) const {
  return {std::clamp(v.vx, -config_.max_backward_velocity, config_.max_forward_velocity),
          std::clamp(v.vy, -config_.max_lateral_velocity, config_.max_lateral_velocity),
          std::clamp(v.yaw_rate, -config_.max_yaw_rate, config_.max_yaw_rate)};
}

std::array<FootPose, 2> stance_around(const Pose2& centre, double lateral_distance, double z) {
  return {FootPose{compose(centre, {0.0, 0.5 * lateral_distance, 0.0}), z},
          FootPose{compose(centre, {0.0, -0.5 * lateral_distance, 0.0}), z}};
}

namespace {

bool near(const FootPose& a, const FootPose& b) {
  return std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) < kStanceTolerance &&
         std::abs(a.pose.yaw - b.pose.yaw) < kStanceYawTolerance;
}

double distance(const FootPose& a, const FootPose& b) {
  return std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) +
         0.1 * std::abs(a.pose.yaw - b.pose.yaw);  // 0.1 m per rad: a turn counts too
}

}  // namespace

std::vector<PlannedStep> frame_steps(const WalkingFrame& frame, Gait gait, Tick stop_tick,
                                     int max_steps, const StepSequenceStart& start,
                                     const StepDurations& durations, const StepLimits& limits) {
  const double d = limits.config().lateral_distance_m;
  std::array<FootPose, 2> feet = start.feet;
  Tick liftoff = start.first_liftoff;
  uint32_t index = start.first_index;
  Tick freeze = gait == Gait::kStand ? stop_tick : std::numeric_limits<Tick>::max();
  auto final_stance = [&] { return stance_around(frame.pose_at(freeze), d, feet[0].z); };
  std::optional<Foot> side = start.first_side;
  if (!side) {
    const Velocity v = frame.velocity_at(liftoff);
    constexpr double kMoving = 1e-6;
    if (std::abs(v.vy) > kMoving)
      side = v.vy > 0 ? Foot::kLeft : Foot::kRight;  // open sideways with the leading foot
    else if (std::abs(v.yaw_rate) > kMoving)
      side = v.yaw_rate > 0 ? Foot::kLeft : Foot::kRight;  // and turn with it
    else if (gait == Gait::kStand) {
      const auto target = final_stance();
      side =
          distance(feet[1], target[1]) > distance(feet[0], target[0]) ? Foot::kRight : Foot::kLeft;
    } else {
      side = Foot::kLeft;
    }
  }
  std::vector<PlannedStep> steps;
  int walking = 0, closing = 0;
  for (;;) {
    if (gait == Gait::kWalk && walking >= max_steps) {
      gait = Gait::kStand;  // a provisional stop: the next extension replaces it
      freeze = steps.empty() ? liftoff : steps.back().touchdown;
    }
    if (gait == Gait::kStand && liftoff >= freeze) {
      const auto target = final_stance();
      if (near(feet[0], target[0]) && near(feet[1], target[1])) break;
      if (++closing > kMaxClosingSteps) break;
    }
    const Foot swing = *side;
    const Foot stance = pattern::other_foot(swing);
    const Tick touchdown = liftoff + durations.single_support;
    const Pose2 centre = frame.pose_at(std::min(touchdown, freeze));
    const FootPose desired =
        stance_around(centre, d, feet[pattern::foot_index(stance)].z)[pattern::foot_index(swing)];
    PlannedStep step;
    step.index = index++;
    step.side = swing;
    step.target = limits.clamp(feet[pattern::foot_index(stance)], swing, desired);
    step.liftoff = liftoff;
    step.touchdown = touchdown;
    steps.push_back(step);
    feet[pattern::foot_index(swing)] = step.target;
    if (gait == Gait::kWalk) ++walking;
    liftoff = touchdown + durations.double_support;
    side = stance;
  }
  return steps;
}

std::vector<PlannedStep> requested_steps(const std::vector<FootstepRequest>& requests,
                                         const StepSequenceStart& start,
                                         const StepDurations& durations, const StepLimits& limits,
                                         std::string& problem) {
  std::array<FootPose, 2> feet = start.feet;
  Tick liftoff = start.first_liftoff;
  std::vector<PlannedStep> steps;
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const FootstepRequest& r = requests[k];
    const int stance = pattern::foot_index(pattern::other_foot(r.side));
    const std::string why = limits.check(feet[stance], r.side, r.target);
    if (!why.empty()) {
      problem = "footstep " + std::to_string(k) + " (" + pattern::foot_name(r.side) + "): " + why;
      return {};
    }
    PlannedStep step;
    step.index = start.first_index + static_cast<uint32_t>(k);
    step.side = r.side;
    step.target = r.target;
    step.liftoff = liftoff;
    step.touchdown = liftoff + durations.single_support;
    steps.push_back(step);
    feet[pattern::foot_index(r.side)] = r.target;
    liftoff = step.touchdown + durations.double_support;
  }
  return steps;
}

}  // namespace lola::planner
