#include "lola/pattern/walking_pattern.hpp"

#include <algorithm>

namespace lola::pattern {

const char* channel_name(Channel c) {
  static constexpr const char* kNames[kChannelCount] = {
      "COM_X",        "COM_Y",         "COM_Z",          "BODY_ROLL",
      "BODY_PITCH",   "BODY_YAW",      "LEFT_FOOT_X",    "LEFT_FOOT_Y",
      "LEFT_FOOT_Z",  "LEFT_FOOT_YAW", "LEFT_TOE",       "RIGHT_FOOT_X",
      "RIGHT_FOOT_Y", "RIGHT_FOOT_Z",  "RIGHT_FOOT_YAW", "RIGHT_TOE"};
  const int i = channel_index(c);
  return i < kChannelCount ? kNames[i] : "?";
}

const char* foot_name(Foot f) {
  return f == Foot::kLeft ? "left" : "right";
}

void WalkingPattern::reserve_message_capacity() {
  segments_.reserve(kMaxSegments);
  footsteps.reserve(kMaxFootsteps);
}

void WalkingPattern::set_segments(
    const std::array<std::vector<Segment>, kChannelCount>& per_channel) {
  segments_.clear();
  offsets_[0] = 0;
  for (int c = 0; c < kChannelCount; ++c) {
    for (Segment s : per_channel[c]) {
      s.channel = static_cast<Channel>(c);
      segments_.push_back(s);
    }
    offsets_[c + 1] = static_cast<int>(segments_.size());
  }
}

double WalkingPattern::begin_time() const {
  if (segments_.empty()) return 0.0;
  double t = segments_.front().t_begin_s;
  for (int c = 0; c < kChannelCount; ++c)
    if (offsets_[c] < offsets_[c + 1]) t = std::min(t, segments_[offsets_[c]].t_begin_s);
  return t;
}

double WalkingPattern::end_time() const {
  if (segments_.empty()) return 0.0;
  double t = segments_.front().t_end_s();
  for (int c = 0; c < kChannelCount; ++c)
    if (offsets_[c] < offsets_[c + 1]) t = std::max(t, segments_[offsets_[c + 1] - 1].t_end_s());
  return t;
}

const Segment* WalkingPattern::segment_at(Channel c, double t) const {
  const int i = channel_index(c);
  const auto first = segments_.begin() + offsets_[i];
  const auto last = segments_.begin() + offsets_[i + 1];
  const auto next = std::upper_bound(
      first, last, t, [](double time, const Segment& s) { return time < s.t_begin_s; });
  if (next == first || (next == last && t >= (next - 1)->t_end_s())) return nullptr;
  return &*(next - 1);
}

ChannelState WalkingPattern::evaluate(Channel c, double t) const {
  const int i = channel_index(c);
  const auto first = segments_.begin() + offsets_[i];
  const auto last = segments_.begin() + offsets_[i + 1];
  if (first == last) return {};
  // The piece in force: the last one that begins at or before t.
  const auto next = std::upper_bound(
      first, last, t, [](double time, const Segment& s) { return time < s.t_begin_s; });
  if (next == first) return {evaluate_polynomial(first->coefficients, 0.0).position, 0.0, 0.0};
  const Segment& s = *(next - 1);
  if (next == last && t >= s.t_end_s())
    return {evaluate_polynomial(s.coefficients, s.duration_s).position, 0.0, 0.0};
  return evaluate_polynomial(s.coefficients, t - s.t_begin_s);
}

void WalkingPattern::evaluate(double t, PatternSample& out) const {
  out.t = t;
  for (int axis = 0; axis < 3; ++axis) {
    const ChannelState com =
        evaluate(static_cast<Channel>(channel_index(Channel::kComX) + axis), t);
    out.com_position[axis] = com.position;
    out.com_velocity[axis] = com.velocity;
    out.com_acceleration[axis] = com.acceleration;
    const ChannelState body =
        evaluate(static_cast<Channel>(channel_index(Channel::kBodyRoll) + axis), t);
    out.body_rpy[axis] = body.position;
    out.body_rpy_rate[axis] = body.velocity;
    out.body_rpy_acceleration[axis] = body.acceleration;
  }
  for (const Foot foot : {Foot::kLeft, Foot::kRight}) {
    FootSample& f = out.feet[foot_index(foot)];
    for (int axis = 0; axis < 3; ++axis) {
      const ChannelState s = evaluate(foot_channel(foot, static_cast<FootAxis>(axis)), t);
      f.position[axis] = s.position;
      f.velocity[axis] = s.velocity;
      f.acceleration[axis] = s.acceleration;
    }
    const ChannelState yaw = evaluate(foot_channel(foot, FootAxis::kYaw), t);
    f.yaw = yaw.position;
    f.yaw_rate = yaw.velocity;
    f.yaw_acceleration = yaw.acceleration;
    const ChannelState toe = evaluate(foot_channel(foot, FootAxis::kToe), t);
    f.toe_angle = toe.position;
    f.toe_rate = toe.velocity;
    f.toe_acceleration = toe.acceleration;
    f.contact = Contact::kStance;
  }
  // Contact schedule: the first step not yet down is either in the air or the next to go.
  const auto next =
      std::upper_bound(footsteps.begin(), footsteps.end(), t,
                       [](double time, const Footstep& step) { return time < step.t_touchdown_s; });
  out.support = Support::kDouble;
  out.swing_phase = 0.0;
  out.footstep = next == footsteps.end() ? -1 : static_cast<int>(next - footsteps.begin());
  if (next != footsteps.end() && next->t_liftoff_s <= t) {
    out.feet[foot_index(next->side)].contact = Contact::kSwing;
    out.support = next->side == Foot::kLeft ? Support::kRight : Support::kLeft;
    out.swing_phase = (t - next->t_liftoff_s) / (next->t_touchdown_s - next->t_liftoff_s);
  }
}

}  // namespace lola::pattern
