// The ideal walking pattern w_id (paper section III-B): CoM trajectory, upper body orientation,
// both feet's poses, toe angles and the contact schedule, as the planner sends it on
// rt/lola/plan (lola_msgs WalkingPlan). Every consumer (observer, mpc_stabilizer,
// local_stabilizer_ik, recorder) evaluates it with WalkingPattern::evaluate(), so all see the
// same w_id(t).
//
// Frames and units: positions in the world frame (x forward, y left, z up, the ground plane at
// z = 0 for a flat floor) [m]; angles [rad]; yaw about world z, unwrapped (it keeps counting
// past +-pi, so a turn never jumps); foot poses are the sole centre (the sole frame of
// lola_model: on the sole's bottom surface) and its heading; the body orientation is
// roll-pitch-yaw of the upper body (pelvis) w.r.t. the world.
//
// Time: plan time t [s] counts from the device tick `start_tick` (t = 0 there), at the
// device's 1 kHz: t = (tick - start_tick) * kTickPeriodS. A new revision becomes the one to
// follow at its start_tick (PlanFollower does the switch).
//
// Pieces: each channel is a sequence of polynomial segments in time order, contiguous (each
// begins where the previous one ends), durations > 0. Before the first segment a channel
// holds its first value, after the last one its last value, both with zero velocity and
// acceleration: a plan that ends keeps the robot standing where it ends.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "lola/pattern/polynomial.hpp"

namespace lola::pattern {

/// Device tick period [s] (the 1 kHz control rate of DESIGN.md section 4).
inline constexpr double kTickPeriodS = 1e-3;

/// Channels of the pattern, numbered as lola_msgs PatternSegment_Constants.
enum class Channel : uint8_t {
  kComX = 0,
  kComY = 1,
  kComZ = 2,
  kBodyRoll = 3,
  kBodyPitch = 4,
  kBodyYaw = 5,
  kLeftFootX = 6,
  kLeftFootY = 7,
  kLeftFootZ = 8,
  kLeftFootYaw = 9,
  kLeftToe = 10,
  kRightFootX = 11,
  kRightFootY = 12,
  kRightFootZ = 13,
  kRightFootYaw = 14,
  kRightToe = 15,
};
inline constexpr int kChannelCount = 16;
inline constexpr int channel_index(Channel c) {
  return static_cast<int>(c);
}
/// "COM_X", "LEFT_FOOT_YAW", ... (the IDL constant names), "?" for an invalid value.
const char* channel_name(Channel c);

/// A foot, numbered as lola_msgs Footstep_Constants LEFT / RIGHT.
enum class Foot : uint8_t { kLeft = 0, kRight = 1 };
inline constexpr int foot_index(Foot f) {
  return static_cast<int>(f);
}
inline constexpr Foot other_foot(Foot f) {
  return f == Foot::kLeft ? Foot::kRight : Foot::kLeft;
}
const char* foot_name(Foot f);  // "left", "right"

/// The coordinates of one foot's pose.
enum class FootAxis : uint8_t { kX = 0, kY = 1, kZ = 2, kYaw = 3, kToe = 4 };
/// The channel of `axis` of `foot`, e.g. foot_channel(Foot::kRight, FootAxis::kZ) = kRightFootZ.
inline constexpr Channel foot_channel(Foot foot, FootAxis axis) {
  return static_cast<Channel>((foot == Foot::kLeft ? 6 : 11) + static_cast<int>(axis));
}

/// One polynomial piece of one channel: value(t) = sum_k coefficients[k] (t - t_begin_s)^k
/// for t in [t_begin_s, t_begin_s + duration_s).
struct Segment {
  Channel channel = Channel::kComX;
  double t_begin_s = 0.0;   // plan time [s]
  double duration_s = 0.0;  // [s], > 0
  Coefficients coefficients{};
  double t_end_s() const { return t_begin_s + duration_s; }
};

/// One step of the contact schedule: the foot `side` is in the air from t_liftoff_s to
/// t_touchdown_s and lands with its sole centre at `position`, heading `yaw`.
struct Footstep {
  uint32_t index = 0;  // position in the planner's step sequence, kept across revisions
  Foot side = Foot::kLeft;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // sole centre at touchdown, world [m]
  double yaw = 0.0;                                    // heading at touchdown [rad]
  double t_liftoff_s = 0.0;                            // plan time [s]
  double t_touchdown_s = 0.0;                          // plan time [s], > t_liftoff_s
};

enum class Contact : uint8_t { kStance, kSwing };
/// Which feet carry the robot: both, or only the left or only the right one.
enum class Support : uint8_t { kDouble, kLeft, kRight };

/// The planned motion of one foot at one instant.
struct FootSample {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // sole centre, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  double yaw = 0.0;                                        // heading about world z [rad]
  double yaw_rate = 0.0;                                   // [rad/s]
  double yaw_acceleration = 0.0;                           // [rad/s^2]
  double toe_angle = 0.0;                                  // toe joint angle [rad]
  double toe_rate = 0.0;                                   // [rad/s]
  double toe_acceleration = 0.0;                           // [rad/s^2]
  Contact contact = Contact::kStance;
};

/// w_id at one instant: everything a consumer needs per tick.
struct PatternSample {
  double t = 0.0;                                              // plan time [s]
  Eigen::Vector3d com_position = Eigen::Vector3d::Zero();      // world [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d com_acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  // Upper body orientation as (roll, pitch, yaw) [rad] and their time derivatives [rad/s],
  // [rad/s^2] (Euler angle rates, not the angular velocity vector).
  Eigen::Vector3d body_rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d body_rpy_rate = Eigen::Vector3d::Zero();
  Eigen::Vector3d body_rpy_acceleration = Eigen::Vector3d::Zero();
  std::array<FootSample, 2> feet{};  // [Foot::kLeft, Foot::kRight]
  Support support = Support::kDouble;
  // Position in WalkingPattern::footsteps of the step in the air, or in double support of the
  // next step to lift off; -1 once no step is left.
  int footstep = -1;
  // Progress of the swing of `footstep`: (t - liftoff) / (touchdown - liftoff) in [0, 1) while
  // it is in the air, 0 in double support.
  double swing_phase = 0.0;
};

/// The most a WalkingPlan message carries (its IDL bounds).
inline constexpr int kMaxSegments = 1024;
inline constexpr int kMaxFootsteps = 64;

/// A walking plan as a consumer holds it. Segments are stored channel by channel (each
/// channel's pieces in time order), so evaluate() finds a channel's piece by binary search
/// without allocating.
class WalkingPattern {
 public:
  // Header, as lola_msgs WalkingPlan.
  uint64_t tick = 0;                  // device tick at which the plan was produced
  int64_t stamp_ns = 0;               // device time of that tick [ns]
  uint32_t revision = 0;              // +1 per new plan
  uint64_t start_tick = 0;            // device tick at plan time t = 0
  uint32_t command_sequence = 0;      // UserCommand.sequence_number the plan answers
  double step_time_s = 0.0;           // nominal step duration [s]
  double double_support_ratio = 0.0;  // share of the step time in double support [-]
  double com_height_m = 0.0;          // CoM height of the LIPM over the ground [m]
  // The executed CoM modification this revision took over at start_tick (WalkingPlan
  // absorbed_com_offset), world frame; 0 if none.
  Eigen::Vector2d absorbed_com_offset = Eigen::Vector2d::Zero();           // [m]
  Eigen::Vector2d absorbed_com_velocity_offset = Eigen::Vector2d::Zero();  // [m/s]
  std::vector<Footstep> footsteps;    // contact schedule, in time order

  /// Reserves the message bounds (kMaxSegments, kMaxFootsteps): filling the pattern from a
  /// message then never allocates.
  void reserve_message_capacity();

  /// Replaces all segments: `per_channel[c]` are channel c's pieces in time order (their
  /// `channel` member is overwritten with c).
  void set_segments(const std::array<std::vector<Segment>, kChannelCount>& per_channel);
  /// Replaces all segments from a list in any channel order (each channel's pieces in time
  /// order among themselves); no allocation within the reserved capacity. Segments whose
  /// channel is out of range are dropped (validate() the message first).
  template <class Range, class ToSegment>
  void assign_segments(const Range& source, ToSegment&& to_segment);

  /// All segments, channel by channel.
  const std::vector<Segment>& segments() const { return segments_; }
  /// Number of segments of channel c, and its i-th one.
  int segment_count(Channel c) const {
    return offsets_[channel_index(c) + 1] - offsets_[channel_index(c)];
  }
  const Segment& segment(Channel c, int i) const {
    return segments_[offsets_[channel_index(c)] + i];
  }

  /// Plan time of a device tick [s] (negative before start_tick).
  double time_of(uint64_t device_tick) const {
    return (static_cast<double>(device_tick) - static_cast<double>(start_tick)) * kTickPeriodS;
  }
  /// Earliest segment begin and latest segment end over all channels [s] (0, 0 if empty).
  double begin_time() const;
  double end_time() const;

  /// The segment of channel c in force at plan time t (the last one beginning at or before
  /// t), or nullptr before the first one and from the end of the last one on.
  const Segment* segment_at(Channel c, double t) const;
  /// One channel at plan time t (held before the first and after the last segment).
  ChannelState evaluate(Channel c, double t) const;
  /// Everything at plan time t. No allocation.
  void evaluate(double t, PatternSample& out) const;
  PatternSample evaluate(double t) const {
    PatternSample s;
    evaluate(t, s);
    return s;
  }

 private:
  std::vector<Segment> segments_;
  std::array<int, kChannelCount + 1>
      offsets_{};  // channel c: segments_[offsets_[c], offsets_[c+1])
};

template <class Range, class ToSegment>
void WalkingPattern::assign_segments(const Range& source, ToSegment&& to_segment) {
  // Counting sort by channel: stable (keeps each channel's time order), and it writes into the
  // reserved vector only.
  std::array<int, kChannelCount> counts{};
  int total = 0;
  for (const auto& item : source) {
    const Segment s = to_segment(item);
    const int c = channel_index(s.channel);
    if (c < 0 || c >= kChannelCount) continue;
    ++counts[c];
    ++total;
  }
  offsets_[0] = 0;
  for (int c = 0; c < kChannelCount; ++c)
    offsets_[c + 1] = offsets_[c] + counts[c];
  segments_.resize(static_cast<std::size_t>(total));
  std::array<int, kChannelCount> next{};
  for (int c = 0; c < kChannelCount; ++c)
    next[c] = offsets_[c];
  for (const auto& item : source) {
    const Segment s = to_segment(item);
    const int c = channel_index(s.channel);
    if (c < 0 || c >= kChannelCount) continue;
    segments_[static_cast<std::size_t>(next[c]++)] = s;
  }
}

}  // namespace lola::pattern
