#include "lola/local_stabilizer_ik/stabilizer_messages.hpp"

#include <cmath>

#include "lola/model/inclination.hpp"

namespace lola::local_stabilizer_ik {

const char* from_message(const lola_msgs::msg::StabilizerOutput& m, StabilizerCommand& c) {
  if (m.mode() > static_cast<uint8_t>(StabilizerMode::kMpc)) return "unknown mode";
  if (m.u_x().size() > static_cast<std::size_t>(kMaxStabilizerSamples))
    return "u_x: more than 512 samples";
  if (m.u_y().size() > static_cast<std::size_t>(kMaxStabilizerSamples))
    return "u_y: more than 512 samples";
  c.tick = m.tick();
  c.apply_tick = m.apply_tick();
  c.plan_revision = m.plan_revision();
  c.step_index = m.step_index();
  c.mode = static_cast<StabilizerMode>(m.mode());
  c.frame_yaw = m.frame_yaw();
  c.step_offset = {m.step_offset()[0], m.step_offset()[1]};
  c.foot_rotation = {m.foot_rotation()[0], m.foot_rotation()[1]};
  c.foot_height = m.foot_height();
  c.u_step_s = m.u_step_s();
  c.u_x_count = static_cast<int>(m.u_x().size());
  c.u_y_count = static_cast<int>(m.u_y().size());
  for (int i = 0; i < c.u_x_count; ++i)
    c.u_x[i] = m.u_x()[i];
  for (int i = 0; i < c.u_y_count; ++i)
    c.u_y[i] = m.u_y()[i];
  return check_command(c);
}

bool estimate_inclination(const lola_msgs::msg::InclinationEstimate& e, uint64_t sensor_tick,
                          uint64_t max_age_ticks, Eigen::Vector2d& inclination,
                          Eigen::Vector2d& inclination_rate) {
  if (!e.valid() || e.tick() > sensor_tick || sensor_tick - e.tick() > max_age_ticks) return false;
  // The T frame's [sagittal, lateral] lean back to the world's [about x, about y] (the IDL).
  const Eigen::Vector2d phi = model::inclination_of_lean(e.state_x()[1], e.state_y()[1], e.frame_yaw());
  const Eigen::Vector2d rate = model::inclination_of_lean(e.state_x()[3], e.state_y()[3], e.frame_yaw());
  if (!std::isfinite(e.frame_yaw()) || !phi.allFinite() || !rate.allFinite()) return false;
  inclination = phi;
  inclination_rate = rate;
  return true;
}

}  // namespace lola::local_stabilizer_ik
