#include "lola/mpc_stabilizer/nominal_gait.hpp"

#include <cmath>
#include <stdexcept>

namespace lola::mpc_stabilizer {

NominalGait::NominalGait(const NominalGaitConfig& config) : config_(config) {
  if (!(config.bin_s > 0.0) || !(config.max_phase_s > 0.0))
    throw std::invalid_argument(
        "mpc_stabilizer: nominal_gait.bin_s and max_phase_s must be positive");
  const double n = std::ceil(config.max_phase_s / config.bin_s);
  if (n > 10000.0)
    throw std::invalid_argument("mpc_stabilizer: nominal_gait.max_phase_s / bin_s = " +
                                std::to_string(n) + " bins (at most 10000)");
  bins_ = static_cast<int>(n) + 1;
  mean_.assign(static_cast<std::size_t>(2 * bins_), Vector4d::Zero());
  learned_.assign(static_cast<std::size_t>(2 * bins_), 0);
}

int NominalGait::index(int side, double t) const {
  if ((side != 0 && side != 1) || !std::isfinite(t) || t < -0.5 * config_.bin_s) return -1;
  const long b = std::lround(t / config_.bin_s);
  if (b >= bins_) return -1;
  return side * bins_ + static_cast<int>(std::max(b, 0L));
}

bool NominalGait::lookup(int side, double t, Vector4d& state) const {
  const int i = index(side, t);
  if (i < 0 || !learned_[static_cast<std::size_t>(i)]) return false;
  state = mean_[static_cast<std::size_t>(i)];
  return true;
}

bool NominalGait::learn(int side, double t, const Vector4d& state) {
  const int i = index(side, t);
  if (i < 0 || !state.allFinite()) return false;
  const auto ii = static_cast<std::size_t>(i);
  const Vector4d base = learned_[ii] ? mean_[ii] : Vector4d::Zero();
  const double lean = std::abs((state[1] - base[1]) + config_.rate_time_s * (state[3] - base[3]));
  if (lean >= config_.learn_below_rad) return false;
  if (learned_[ii]) {
    mean_[ii] += config_.learning_rate * (state - mean_[ii]);
  } else {
    mean_[ii] = state;
    learned_[ii] = 1;
  }
  return true;
}

void NominalGait::clear() {
  std::fill(learned_.begin(), learned_.end(), 0);
  for (Vector4d& m : mean_)
    m.setZero();
}

}  // namespace lola::mpc_stabilizer
