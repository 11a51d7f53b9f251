#include "lola/pattern/polynomial.hpp"

namespace lola::pattern {

ChannelState evaluate_polynomial(const Coefficients& c, double s) {
  ChannelState out;
  double p = c[5];
  double v = 5.0 * c[5];
  double a = 20.0 * c[5];
  for (int k = 4; k >= 0; --k)
    p = p * s + c[k];
  for (int k = 4; k >= 1; --k)
    v = v * s + k * c[k];
  for (int k = 4; k >= 2; --k)
    a = a * s + k * (k - 1) * c[k];
  out.position = p;
  out.velocity = v;
  out.acceleration = a;
  return out;
}

double polynomial_jerk(const Coefficients& c, double s) {
  return 6.0 * c[3] + s * (24.0 * c[4] + s * 60.0 * c[5]);
}

Coefficients constant_polynomial(double value) {
  return {value, 0.0, 0.0, 0.0, 0.0, 0.0};
}

Coefficients quintic_hermite(const ChannelState& begin, const ChannelState& end, double duration) {
  const double T = duration;
  const double T2 = T * T;
  const double p0 = begin.position, v0 = begin.velocity, a0 = begin.acceleration;
  const double p1 = end.position, v1 = end.velocity, a1 = end.acceleration;
  Coefficients c{};
  c[0] = p0;
  c[1] = v0;
  c[2] = 0.5 * a0;
  c[3] = (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T2) / (2.0 * T2 * T);
  c[4] = (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T2) /
         (2.0 * T2 * T2);
  c[5] = (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * T - (a0 - a1) * T2) / (2.0 * T2 * T2 * T);
  return c;
}

Coefficients shift_polynomial(const Coefficients& p, double delta) {
  // Taylor expansion around delta: q_j = sum_{k >= j} binom(k, j) p_k delta^(k - j).
  static constexpr double kBinomial[kCoefficientCount][kCoefficientCount] = {
      {1, 0, 0, 0, 0, 0}, {1, 1, 0, 0, 0, 0}, {1, 2, 1, 0, 0, 0},
      {1, 3, 3, 1, 0, 0}, {1, 4, 6, 4, 1, 0}, {1, 5, 10, 10, 5, 1}};
  Coefficients q{};
  for (int j = 0; j < kCoefficientCount; ++j) {
    double sum = 0.0;
    double power = 1.0;  // delta^(k - j)
    for (int k = j; k < kCoefficientCount; ++k) {
      sum += kBinomial[k][j] * p[k] * power;
      power *= delta;
    }
    q[j] = sum;
  }
  return q;
}

Coefficients stretch_polynomial(const Coefficients& p, double duration) {
  Coefficients q{};
  double scale = 1.0;  // duration^-k
  for (int k = 0; k < kCoefficientCount; ++k) {
    q[k] = p[k] * scale;
    scale /= duration;
  }
  return q;
}

Coefficients combine_polynomials(double a, const Coefficients& p, double b, const Coefficients& q) {
  Coefficients r{};
  for (int k = 0; k < kCoefficientCount; ++k)
    r[k] = a * p[k] + b * q[k];
  return r;
}

}  // namespace lola::pattern
