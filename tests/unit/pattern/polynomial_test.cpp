#include "lola/pattern/polynomial.hpp"

#include <gtest/gtest.h>

#include <random>

namespace lola::pattern {
namespace {

Coefficients random_coefficients(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Coefficients c{};
  for (double& k : c)
    k = u(rng);
  return c;
}

double value(const Coefficients& c, double s) {
  return evaluate_polynomial(c, s).position;
}

TEST(Polynomial, ValueIsTheSumOfPowers) {
  const Coefficients c{1.0, -2.0, 0.5, 3.0, -1.5, 0.25};
  for (double s : {-1.3, 0.0, 0.4, 2.0}) {
    double expected = 0.0;
    for (int k = 0; k < kCoefficientCount; ++k)
      expected += c[k] * std::pow(s, k);
    EXPECT_NEAR(value(c, s), expected, 1e-12) << "s = " << s;
  }
}

TEST(Polynomial, DerivativesMatchCentralFiniteDifferences) {
  std::mt19937 rng(1);
  const double h = 1e-4;
  for (int trial = 0; trial < 50; ++trial) {
    const Coefficients c = random_coefficients(rng);
    const double s = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    const ChannelState x = evaluate_polynomial(c, s);
    const double fd_velocity = (value(c, s + h) - value(c, s - h)) / (2 * h);
    const double fd_acceleration = (value(c, s + h) - 2 * x.position + value(c, s - h)) / (h * h);
    const double fd_jerk =
        (evaluate_polynomial(c, s + h).acceleration - evaluate_polynomial(c, s - h).acceleration) /
        (2 * h);
    EXPECT_NEAR(x.velocity, fd_velocity, 1e-6);
    EXPECT_NEAR(x.acceleration, fd_acceleration, 1e-5);
    EXPECT_NEAR(polynomial_jerk(c, s), fd_jerk, 1e-6);
  }
}

TEST(Polynomial, QuinticHermiteMeetsBothEnds) {
  const ChannelState begin{0.2, -0.5, 3.0};
  const ChannelState end{-0.1, 0.7, -2.0};
  const double T = 0.37;
  const Coefficients c = quintic_hermite(begin, end, T);
  const ChannelState at_begin = evaluate_polynomial(c, 0.0);
  const ChannelState at_end = evaluate_polynomial(c, T);
  EXPECT_NEAR(at_begin.position, begin.position, 1e-12);
  EXPECT_NEAR(at_begin.velocity, begin.velocity, 1e-12);
  EXPECT_NEAR(at_begin.acceleration, begin.acceleration, 1e-12);
  EXPECT_NEAR(at_end.position, end.position, 1e-12);
  EXPECT_NEAR(at_end.velocity, end.velocity, 1e-11);
  EXPECT_NEAR(at_end.acceleration, end.acceleration, 1e-10);
}

TEST(Polynomial, ShiftAndStretchKeepTheCurve) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const Coefficients c = random_coefficients(rng);
    const double delta = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    const Coefficients shifted = shift_polynomial(c, delta);
    const Coefficients stretched = stretch_polynomial(c, 0.6);
    for (double s : {-0.5, 0.0, 0.3, 0.9}) {
      EXPECT_NEAR(value(shifted, s), value(c, s + delta), 1e-11);
      EXPECT_NEAR(value(stretched, s), value(c, s / 0.6), 1e-10);
    }
  }
  const Coefficients sum =
      combine_polynomials(2.0, constant_polynomial(1.0), -1.0, constant_polynomial(0.5));
  EXPECT_DOUBLE_EQ(value(sum, 0.7), 1.5);
}

}  // namespace
}  // namespace lola::pattern
