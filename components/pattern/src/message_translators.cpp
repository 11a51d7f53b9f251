#include "lola/pattern/message_translators.hpp"

#include <sstream>

namespace lola::pattern {
namespace {

Segment to_segment(const lola_msgs::msg::PatternSegment& m) {
  Segment s;
  s.channel = static_cast<Channel>(m.channel());
  s.t_begin_s = m.t_begin_s();
  s.duration_s = m.duration_s();
  for (int k = 0; k < kCoefficientCount; ++k)
    s.coefficients[k] = m.coefficients()[k];
  return s;
}

}  // namespace

void to_message(const WalkingPattern& p, lola_msgs::msg::WalkingPlan& m) {
  m.tick(p.tick);
  m.stamp_ns(p.stamp_ns);
  m.revision(p.revision);
  m.start_tick(p.start_tick);
  m.command_sequence(p.command_sequence);
  m.step_time_s(p.step_time_s);
  m.double_support_ratio(p.double_support_ratio);
  m.com_height_m(p.com_height_m);
  for (int axis = 0; axis < 2; ++axis) {
    m.absorbed_com_offset()[axis] = p.absorbed_com_offset[axis];
    m.absorbed_com_velocity_offset()[axis] = p.absorbed_com_velocity_offset[axis];
  }
  auto& segments = m.segments();
  segments.resize(p.segments().size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = p.segments()[i];
    lola_msgs::msg::PatternSegment& out = segments[i];
    out.channel(static_cast<uint8_t>(s.channel));
    out.t_begin_s(s.t_begin_s);
    out.duration_s(s.duration_s);
    for (int k = 0; k < kCoefficientCount; ++k)
      out.coefficients()[k] = s.coefficients[k];
  }
  auto& footsteps = m.footsteps();
  footsteps.resize(p.footsteps.size());
  for (std::size_t i = 0; i < footsteps.size(); ++i) {
    const Footstep& f = p.footsteps[i];
    lola_msgs::msg::Footstep& out = footsteps[i];
    out.index(f.index);
    out.side(static_cast<uint8_t>(f.side));
    for (int axis = 0; axis < 3; ++axis)
      out.position()[axis] = f.position[axis];
    out.yaw(f.yaw);
    out.t_liftoff_s(f.t_liftoff_s);
    out.t_touchdown_s(f.t_touchdown_s);
  }
}

PatternCheck from_message(const lola_msgs::msg::WalkingPlan& m, WalkingPattern& p) {
  for (std::size_t i = 0; i < m.segments().size(); ++i) {
    if (m.segments()[i].channel() >= kChannelCount) {
      std::ostringstream problem;
      problem << "segment " << i << ": channel " << static_cast<int>(m.segments()[i].channel())
              << " does not exist (CHANNEL_COUNT is " << kChannelCount << ")";
      return {problem.str()};
    }
  }
  p.tick = m.tick();
  p.stamp_ns = m.stamp_ns();
  p.revision = m.revision();
  p.start_tick = m.start_tick();
  p.command_sequence = m.command_sequence();
  p.step_time_s = m.step_time_s();
  p.double_support_ratio = m.double_support_ratio();
  p.com_height_m = m.com_height_m();
  p.absorbed_com_offset = {m.absorbed_com_offset()[0], m.absorbed_com_offset()[1]};
  p.absorbed_com_velocity_offset = {m.absorbed_com_velocity_offset()[0],
                                    m.absorbed_com_velocity_offset()[1]};
  p.assign_segments(m.segments(), to_segment);
  p.footsteps.resize(m.footsteps().size());
  for (std::size_t i = 0; i < m.footsteps().size(); ++i) {
    const lola_msgs::msg::Footstep& in = m.footsteps()[i];
    Footstep& f = p.footsteps[i];
    f.index = in.index();
    f.side = static_cast<Foot>(in.side());
    f.position = Eigen::Vector3d(in.position()[0], in.position()[1], in.position()[2]);
    f.yaw = in.yaw();
    f.t_liftoff_s = in.t_liftoff_s();
    f.t_touchdown_s = in.t_touchdown_s();
  }
  return validate(p);
}

}  // namespace lola::pattern
