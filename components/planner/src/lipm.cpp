#include "lola/planner/lipm.hpp"

#include <cmath>
#include <stdexcept>

namespace lola::planner {
namespace {

/// P^(k)(s) for k = 0..5.
std::array<double, pattern::kCoefficientCount> derivatives(const Coefficients& c, double s) {
  std::array<double, pattern::kCoefficientCount> d{};
  for (int k = 0; k < pattern::kCoefficientCount; ++k) {
    // sum_m m!/(m-k)! c_m s^(m-k), by Horner from the top.
    double v = 0.0;
    for (int m = pattern::kCoefficientCount - 1; m >= k; --m) {
      double falling = 1.0;
      for (int i = 0; i < k; ++i)
        falling *= m - i;
      v = v * s + falling * c[m];
    }
    d[k] = v;
  }
  return d;
}

/// The DCM of the ZMP polynomial's particular solution: sum_k P^(k) / omega^k.
double particular_dcm(const std::array<double, pattern::kCoefficientCount>& d, double omega) {
  double sum = 0.0, scale = 1.0;
  for (double dk : d) {
    sum += dk * scale;
    scale /= omega;
  }
  return sum;
}

/// The CoM particular solution c_p = P + P''/w^2 + P''''/w^4 and its first two derivatives.
ChannelState particular_com(const std::array<double, pattern::kCoefficientCount>& d, double omega) {
  const double w2 = 1.0 / (omega * omega), w4 = w2 * w2;
  return {d[0] + d[2] * w2 + d[4] * w4, d[1] + d[3] * w2 + d[5] * w4, d[2] + d[4] * w2};
}

struct Response {
  double start_dcm = 0.0;    // xi(t_0)
  double last_stable = 0.0;  // B_{N-1}
  std::vector<double> unstable, stable;
  std::vector<ChannelState> knots;
};

/// The LIPM through the ZMP `zmp` from CoM position c0 at t_0, bounded (xi at the end on the
/// resting ZMP).
Response respond(double omega, const std::vector<double>& h, const std::vector<Coefficients>& zmp,
                 double c0) {
  const std::size_t n = h.size();
  Response r;
  r.unstable.resize(n);
  r.stable.resize(n);
  r.knots.resize(n + 1);
  double xi = pattern::evaluate_polynomial(zmp[n - 1], h[n - 1]).position;
  for (std::size_t j = n; j-- > 0;) {
    const double decay = std::exp(-omega * h[j]);
    r.unstable[j] = 0.5 * (xi - particular_dcm(derivatives(zmp[j], h[j]), omega));
    xi = particular_dcm(derivatives(zmp[j], 0.0), omega) + 2.0 * r.unstable[j] * decay;
  }
  r.start_dcm = xi;
  double c = c0;
  r.knots[0].position = c0;
  for (std::size_t j = 0; j < n; ++j) {
    const double decay = std::exp(-omega * h[j]);
    const double a = r.unstable[j];
    const double b = c - particular_com(derivatives(zmp[j], 0.0), omega).position - a * decay;
    r.stable[j] = b;
    const ChannelState p = particular_com(derivatives(zmp[j], h[j]), omega);
    ChannelState& k = r.knots[j + 1];
    k.position = p.position + a + b * decay;
    k.velocity = p.velocity + omega * (a - b * decay);
    k.acceleration = p.acceleration + omega * omega * (a + b * decay);
    c = k.position;
  }
  r.last_stable = r.stable[n - 1];
  return r;
}

}  // namespace

ChannelState LipmAxisSolution::com(int piece, double s) const {
  const auto j = static_cast<std::size_t>(piece);
  const ChannelState p = particular_com(derivatives(zmp[j], s), omega);
  const double grow = unstable[j] * std::exp(omega * (s - durations[j]));
  const double decay = stable[j] * std::exp(-omega * s);
  return {p.position + grow + decay, p.velocity + omega * (grow - decay),
          p.acceleration + omega * omega * (grow + decay)};
}

std::vector<Coefficients> LipmAxisSolution::hermite_pieces() const {
  std::vector<Coefficients> pieces(durations.size());
  for (std::size_t j = 0; j < durations.size(); ++j)
    pieces[j] = pattern::quintic_hermite(knots[j], knots[j + 1], durations[j]);
  return pieces;
}

LipmAxisSolution solve_lipm_axis(const LipmAxisProblem& problem) {
  const std::size_t n = problem.durations.size();
  if (n == 0 || problem.zmp.size() != n || problem.start_shape.size() != n ||
      problem.end_shape.size() != n || !(problem.omega > 0.0))
    throw std::invalid_argument("solve_lipm_axis: empty or inconsistent problem");
  const double w = problem.omega;
  const Response base = respond(w, problem.durations, problem.zmp, problem.initial.position);
  const Response start = respond(w, problem.durations, problem.start_shape, 0.0);
  const Response end = respond(w, problem.durations, problem.end_shape, 0.0);
  // [start.xi0  end.xi0] [alpha]   [xi_target - base.xi0]
  // [start.B    end.B  ] [beta ] = [-base.B             ]
  const double target_dcm = problem.initial.position + problem.initial.velocity / w;
  const double r0 = target_dcm - base.start_dcm;
  const double r1 = -base.last_stable;
  const double det = start.start_dcm * end.last_stable - end.start_dcm * start.last_stable;
  if (!(std::abs(det) > 1e-14))
    throw std::invalid_argument("solve_lipm_axis: the two ZMP adjustments are not independent");
  LipmAxisSolution s;
  s.omega = w;
  s.durations = problem.durations;
  s.start_amplitude = (r0 * end.last_stable - end.start_dcm * r1) / det;
  s.end_amplitude = (start.start_dcm * r1 - r0 * start.last_stable) / det;
  s.zmp.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    s.zmp[j] = pattern::combine_polynomials(1.0, problem.zmp[j], s.start_amplitude,
                                            problem.start_shape[j]);
    s.zmp[j] = pattern::combine_polynomials(1.0, s.zmp[j], s.end_amplitude, problem.end_shape[j]);
  }
  Response final_response = respond(w, s.durations, s.zmp, problem.initial.position);
  s.unstable = std::move(final_response.unstable);
  s.stable = std::move(final_response.stable);
  s.knots = std::move(final_response.knots);
  s.knots[0] = problem.initial;  // the running motion's state, exactly
  return s;
}

}  // namespace lola::planner
