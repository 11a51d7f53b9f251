#include "lola/pattern/validation.hpp"

#include <cmath>
#include <sstream>

namespace lola::pattern {
namespace {

// Segment times are sums of tick-rounded durations in floating point: equal to rounding.
constexpr double kContiguityToleranceS = 1e-9;

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

/// The verdict for a problem, its description streamed from `parts` (only built on failure,
/// so checking a good plan allocates nothing).
template <class... Parts>
PatternCheck fail(const Parts&... parts) {
  std::ostringstream text;
  (text << ... << parts);
  return {text.str()};
}

}  // namespace

PatternCheck validate(const WalkingPattern& p) {
  if (!std::isfinite(p.step_time_s) || p.step_time_s <= 0.0) {
    return fail("step_time_s ", p.step_time_s, " is not a positive number");
  }
  if (!std::isfinite(p.double_support_ratio) || p.double_support_ratio < 0.0 ||
      p.double_support_ratio >= 1.0) {
    return fail("double_support_ratio ", p.double_support_ratio, " is outside [0, 1)");
  }
  if (!std::isfinite(p.com_height_m) || p.com_height_m <= 0.0) {
    return fail("com_height_m ", p.com_height_m, " is not a positive number");
  }
  if (!p.absorbed_com_offset.allFinite() || !p.absorbed_com_velocity_offset.allFinite()) {
    return fail("absorbed_com_offset or absorbed_com_velocity_offset is not finite");
  }
  // A stabilizer's CoM modification is centimetres (local_stabilizer_ik clamps it at 0.1 m).
  if (p.absorbed_com_offset.norm() > 0.5 || p.absorbed_com_velocity_offset.norm() > 2.0) {
    return fail("absorbed_com_offset |", p.absorbed_com_offset.norm(),
                "| m or absorbed_com_velocity_offset |", p.absorbed_com_velocity_offset.norm(),
                "| m/s is beyond 0.5 m, 2 m/s");
  }
  for (int ci = 0; ci < kChannelCount; ++ci) {
    const Channel c = static_cast<Channel>(ci);
    const int n = p.segment_count(c);
    if (n == 0) {
      return fail(channel_name(c), ": no segment (every channel needs at least one)");
    }
    for (int i = 0; i < n; ++i) {
      const Segment& s = p.segment(c, i);
      bool coefficients_finite = true;
      for (double k : s.coefficients)
        coefficients_finite = coefficients_finite && std::isfinite(k);
      if (!std::isfinite(s.t_begin_s) || !std::isfinite(s.duration_s) || !coefficients_finite) {
        return fail(channel_name(c), " segment ", i, ": a time or coefficient is not finite");
      }
      if (s.duration_s <= 0.0) {
        return fail(channel_name(c), " segment ", i, ": duration ", s.duration_s,
                    " s is not positive");
      }
      if (i > 0) {
        const double previous_end = p.segment(c, i - 1).t_end_s();
        const double gap = s.t_begin_s - previous_end;
        if (s.t_begin_s < p.segment(c, i - 1).t_begin_s) {
          return fail(channel_name(c), " segment ", i, ": begins at ", s.t_begin_s,
                      " s, before the previous one (segments must be in time order)");
        }
        if (std::abs(gap) > kContiguityToleranceS) {
          return fail(channel_name(c), " segment ", i, ": begins at ", s.t_begin_s, " s, ",
                      std::abs(gap), " s ", (gap > 0 ? "after" : "before"),
                      " the previous one ends (channels must be contiguous)");
        }
      }
    }
  }
  for (std::size_t k = 0; k < p.footsteps.size(); ++k) {
    const Footstep& f = p.footsteps[k];
    if (f.side != Foot::kLeft && f.side != Foot::kRight) {
      return fail("footstep ", k, ": side ", static_cast<int>(f.side),
                  " is neither LEFT (0) nor RIGHT (1)");
    }
    if (!finite(f.position) || !std::isfinite(f.yaw) || !std::isfinite(f.t_liftoff_s) ||
        !std::isfinite(f.t_touchdown_s)) {
      return fail("footstep ", k, ": a position, yaw or time is not finite");
    }
    if (f.t_touchdown_s <= f.t_liftoff_s) {
      return fail("footstep ", k, ": touchdown at ", f.t_touchdown_s,
                  " s is not after its liftoff at ", f.t_liftoff_s, " s");
    }
    if (k > 0) {
      const Footstep& previous = p.footsteps[k - 1];
      if (f.t_liftoff_s < previous.t_touchdown_s - kContiguityToleranceS) {
        return fail("footstep ", k, ": lifts off at ", f.t_liftoff_s, " s, before footstep ", k - 1,
                    " touches down at ", previous.t_touchdown_s,
                    " s (one foot in the air at a time, in time order)");
      }
      if (f.index <= previous.index) {
        return fail("footstep ", k, ": index ", f.index, " does not follow ", previous.index,
                    " (indices must increase)");
      }
    }
  }
  return {};
}

}  // namespace lola::pattern
