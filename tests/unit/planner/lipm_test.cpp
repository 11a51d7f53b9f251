#include "lola/planner/lipm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace lola::planner {
namespace {

constexpr double kOmega = 3.24;  // sqrt(9.81 / 0.935)

/// A ZMP from 0.09 to -0.09 (cubic) over 0.4 s, held 0.6 s, back to 0 over 0.8 s, held 0.2 s,
/// in pieces of 0.2 s; the CoM starts moving (0.01 m, 0.05 m/s, consistent acceleration).
LipmAxisProblem problem() {
  LipmAxisProblem p;
  p.omega = kOmega;
  auto transition = [](double from, double to, double T, double offset) {
    // from + (to - from)(3u^2 - 2u^3), u = (offset + s) / T
    Coefficients h{0, 0, 3.0 / (T * T), -2.0 / (T * T * T), 0, 0};
    h = pattern::shift_polynomial(h, offset);
    return pattern::combine_polynomials(1.0, pattern::constant_polynomial(from), to - from, h);
  };
  auto add = [&](const Coefficients& zmp, bool start, bool end, double T, double offset) {
    p.durations.push_back(0.2);
    p.zmp.push_back(zmp);
    Coefficients bump{0, 0, 1, -2, 1, 0};  // u^2 (1-u)^2
    bump = pattern::shift_polynomial(pattern::stretch_polynomial(bump, T), offset);
    p.start_shape.push_back(start ? bump : Coefficients{});
    p.end_shape.push_back(end ? pattern::combine_polynomials(1.0, bump, 0.0, bump)
                              : Coefficients{});
  };
  add(transition(0.09, -0.09, 0.4, 0.0), true, false, 0.4, 0.0);
  add(transition(0.09, -0.09, 0.4, 0.2), true, false, 0.4, 0.2);
  for (int i = 0; i < 3; ++i)
    add(pattern::constant_polynomial(-0.09), false, false, 1, 0);
  for (int i = 0; i < 4; ++i)
    add(transition(-0.09, 0.0, 0.8, 0.2 * i), false, true, 0.8, 0.2 * i);
  add(pattern::constant_polynomial(0.0), false, false, 1, 0);
  p.initial = {0.01, 0.05, kOmega * kOmega * (0.01 - 0.09)};
  return p;
}

TEST(Lipm, TheSolutionIsTheLipmJoinedAndAtRest) {
  const LipmAxisProblem p = problem();
  const LipmAxisSolution s = solve_lipm_axis(p);
  const std::size_t n = s.durations.size();
  for (std::size_t j = 0; j < n; ++j) {
    for (double u : {0.0, 0.3, 0.7, 1.0}) {
      const double t = u * s.durations[j];
      const ChannelState c = s.com(static_cast<int>(j), t);
      const double zmp = pattern::evaluate_polynomial(s.zmp[j], t).position;
      EXPECT_NEAR(c.acceleration, kOmega * kOmega * (c.position - zmp), 1e-9) << j;
    }
    if (j > 0) {  // continuous across pieces
      const ChannelState a = s.com(static_cast<int>(j - 1), s.durations[j - 1]);
      const ChannelState b = s.com(static_cast<int>(j), 0.0);
      EXPECT_NEAR(a.position, b.position, 1e-12);
      EXPECT_NEAR(a.velocity, b.velocity, 1e-11);
      EXPECT_NEAR(a.acceleration, b.acceleration, 1e-10);
    }
  }
  const ChannelState first = s.com(0, 0.0);
  EXPECT_NEAR(first.position, p.initial.position, 1e-12);
  EXPECT_NEAR(first.velocity, p.initial.velocity, 1e-12);  // the DCM joined
  EXPECT_NEAR(first.acceleration, p.initial.acceleration, 1e-9);
  const ChannelState last = s.com(static_cast<int>(n - 1), s.durations.back());
  EXPECT_NEAR(last.position, 0.0, 1e-12);  // at rest on the last ZMP, exactly
  EXPECT_NEAR(last.velocity, 0.0, 1e-12);
  EXPECT_NEAR(s.stable.back(), 0.0, 1e-12);
  EXPECT_NE(s.start_amplitude, 0.0);
}

TEST(Lipm, HermitePiecesFollowTheExactSolution) {
  const LipmAxisSolution s = solve_lipm_axis(problem());
  const auto pieces = s.hermite_pieces();
  double position_error = 0.0, zmp_error = 0.0;
  for (std::size_t j = 0; j < pieces.size(); ++j) {
    for (int k = 0; k <= 200; ++k) {
      const double t = s.durations[j] * k / 200.0;
      const ChannelState fit = pattern::evaluate_polynomial(pieces[j], t);
      const ChannelState exact = s.com(static_cast<int>(j), t);
      position_error = std::max(position_error, std::abs(fit.position - exact.position));
      const double fit_zmp = fit.position - fit.acceleration / (kOmega * kOmega);
      zmp_error = std::max(zmp_error,
                           std::abs(fit_zmp - pattern::evaluate_polynomial(s.zmp[j], t).position));
    }
    const ChannelState begin = pattern::evaluate_polynomial(pieces[j], 0.0);
    EXPECT_DOUBLE_EQ(begin.position, s.knots[j].position);
    EXPECT_DOUBLE_EQ(begin.velocity, s.knots[j].velocity);
  }
  std::printf("[figures] CoM pieces of 0.2 s vs the exact LIPM: position %.2e m, ZMP %.2e m\n",
              position_error, zmp_error);
  // This start is far from equilibrium (large exponential terms); the walking plans' own fit
  // error is measured in gait_test (ZMP within 0.2 mm of the foot centre in single support).
  EXPECT_LT(position_error, 5e-5);
  EXPECT_LT(zmp_error, 2e-3);
}

TEST(Lipm, RefusesInconsistentProblems) {
  LipmAxisProblem p = problem();
  p.zmp.pop_back();
  EXPECT_THROW(solve_lipm_axis(p), std::invalid_argument);
  p = problem();
  p.end_shape = p.start_shape;  // the same shape twice: no unique amplitudes
  EXPECT_THROW(solve_lipm_axis(p), std::invalid_argument);
}

}  // namespace
}  // namespace lola::planner
