// Polynomial pieces of the walking pattern (lola_msgs PatternSegment):
//
//   value(t) = sum_k c[k] * s^k,   s = t - t_begin [s],   k = 0..5 (lowest order first)
//
// Everything here is exact algebra on the coefficients: derivatives are the derivatives of
// the polynomial (not finite differences), so velocities and accelerations of the pattern are
// consistent with its positions to rounding. No allocation.
#pragma once

#include <array>

namespace lola::pattern {

/// Coefficients per piece: up to quintic (PatternSegment.coefficients[6]).
inline constexpr int kCoefficientCount = 6;
using Coefficients = std::array<double, kCoefficientCount>;

/// A channel's value and its first two time derivatives at one instant, in the channel's
/// units ([m] or [rad]) per s^0, s^1, s^2.
struct ChannelState {
  double position = 0.0;
  double velocity = 0.0;
  double acceleration = 0.0;
};

/// Value, first and second derivative of sum_k c[k] s^k at `s` (Horner's scheme).
ChannelState evaluate_polynomial(const Coefficients& c, double s);

/// Third derivative of sum_k c[k] s^k at `s` (the jerk of a position channel).
double polynomial_jerk(const Coefficients& c, double s);

/// The constant polynomial `value`.
Coefficients constant_polynomial(double value);

/// The quintic that starts in `begin` at s = 0 and ends in `end` at s = duration (position,
/// velocity and acceleration at both ends: the unique C2 Hermite interpolant). duration > 0.
Coefficients quintic_hermite(const ChannelState& begin, const ChannelState& end, double duration);

/// Coefficients of q(s) = p(s + delta): the same curve, re-expressed around a later (delta > 0)
/// or earlier origin. Used to start a piece in progress at a new time origin.
Coefficients shift_polynomial(const Coefficients& p, double delta);

/// Coefficients of q(s) = p(s / duration): a shape defined on u in [0, 1] stretched over
/// [0, duration].
Coefficients stretch_polynomial(const Coefficients& p, double duration);

/// a * p + b * q, coefficient-wise.
Coefficients combine_polynomials(double a, const Coefficients& p, double b, const Coefficients& q);

}  // namespace lola::pattern
