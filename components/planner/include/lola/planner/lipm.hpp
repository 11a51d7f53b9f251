// The CoM of the linear inverted pendulum (LIPM) for a piecewise-polynomial ZMP, one
// horizontal axis at a time:
//
//   c''(t) = omega^2 (c(t) - p(t)),   omega = sqrt(g / z_c)
//
// On a piece with ZMP polynomial P(s) the general solution is
//   c(s) = c_p(s) + A e^{omega (s - h)} + B e^{-omega s},   c_p = P + P''/omega^2 + P''''/omega^4
// (exact, no numerical integration). The divergent component of motion (DCM, Englsberger et
// al.) xi = c + c'/omega obeys xi' = omega (xi - p): it is integrated backward from the end,
// where the ZMP rests, which fixes the unstable coefficients A; the stable coefficients B
// follow forward from the initial CoM position. Every exponential has a non-positive
// exponent on its piece, so nothing overflows however long the plan.
//
// A plan joins a running motion and ends at rest only if two conditions hold: the DCM at the
// start equals the running motion's (c0 + c0'/omega), and the last B is 0 (then the CoM rests
// exactly on the last ZMP point, not asymptotically). The planner provides two ZMP shapes,
// zero with zero slope at both ends of their windows (early in the plan, and during the final
// weight shift); their amplitudes are the 2x2 linear system these conditions give.
#pragma once

#include <vector>

#include "lola/pattern/polynomial.hpp"

namespace lola::planner {

using pattern::ChannelState;
using pattern::Coefficients;

struct LipmAxisProblem {
  double omega = 0.0;                     // sqrt(g / z_c) [1/s]
  std::vector<double> durations;          // h_j of pieces j = 0..N-1 [s], > 0
  std::vector<Coefficients> zmp;          // reference ZMP of each piece, in s = t - t_j [m]
  std::vector<Coefficients> start_shape;  // unit adjustment near the start (0 elsewhere)
  std::vector<Coefficients> end_shape;    // unit adjustment before the end (0 elsewhere)
  ChannelState initial;  // CoM at t_0; its acceleration must equal omega^2 (c0 - p(t_0))
};
// The last piece's ZMP must be constant: the robot stands on that point after the plan.

struct LipmAxisSolution {
  double omega = 0.0;
  double start_amplitude = 0.0;     // of start_shape [m]
  double end_amplitude = 0.0;       // of end_shape [m]
  std::vector<double> durations;    // [s]
  std::vector<Coefficients> zmp;    // the ZMP planned: reference + both adjustments [m]
  std::vector<double> unstable;     // A_j [m]
  std::vector<double> stable;       // B_j [m]
  std::vector<ChannelState> knots;  // CoM at t_0..t_N; knots[0] is `initial` unchanged

  /// The exact LIPM CoM on piece j at s in [0, h_j].
  ChannelState com(int piece, double s) const;
  /// Quintic Hermite pieces through the knots (C2: position, velocity and acceleration agree
  /// at every knot): what the pattern carries.
  std::vector<Coefficients> hermite_pieces() const;
};

/// Solves one axis. Throws std::invalid_argument for an empty or inconsistent problem.
LipmAxisSolution solve_lipm_axis(const LipmAxisProblem& problem);

}  // namespace lola::planner
