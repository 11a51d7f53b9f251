// BoundedDampedLeastSquares against closed-form SVD solutions: exact pseudo-inverse far from
// singularities, the damping law near them, an exact null-space projection, and the bounds.
#include "lola/local_stabilizer_ik/damped_least_squares.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <limits>
#include <random>

namespace lola::local_stabilizer_ik {
namespace {

constexpr int kColumns = 30;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A random orthogonal matrix (Q of a random matrix's QR).
Eigen::MatrixXd random_orthogonal(int size, std::mt19937_64& random) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(size, size);
  for (int i = 0; i < a.size(); ++i)
    a.data()[i] = normal(random);
  return Eigen::HouseholderQR<Eigen::MatrixXd>(a).householderQ();
}

/// J = U diag(sigma) V^T (20 x 30) with the given singular values.
struct Prescribed {
  Eigen::MatrixXd U, V;
  TaskVector sigma;
  TaskJacobian J;
};
Prescribed prescribed(const TaskVector& sigma, std::mt19937_64& random) {
  Prescribed p;
  p.U = random_orthogonal(kTaskDimension, random);
  p.V = random_orthogonal(kColumns, random);
  p.sigma = sigma;
  p.J = p.U * sigma.asDiagonal() * p.V.leftCols(kTaskDimension).transpose();
  return p;
}

/// The damped solution V diag(sigma / (sigma^2 + lambda^2)) U^T r of the module comment.
Eigen::VectorXd damped_solution(const Prescribed& p, const TaskVector& r, const DampingConfig& c) {
  TaskVector gain;
  for (int i = 0; i < kTaskDimension; ++i) {
    const double s = p.sigma[i];
    const double ratio = s / c.singular_value_threshold;
    const double lambda2 = s < c.singular_value_threshold
                               ? c.max_damping * c.max_damping * (1.0 - ratio * ratio)
                               : 0.0;
    gain[i] = s / (s * s + lambda2);
  }
  return p.V.leftCols(kTaskDimension) * gain.asDiagonal() * p.U.transpose() * r;
}

struct Unbounded {
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(kColumns, -kInfinity);
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(kColumns, kInfinity);
};

TEST(DampedLeastSquares, IsThePseudoInverseFarFromSingularities) {
  std::mt19937_64 random(1);
  std::uniform_real_distribution<double> above(0.05, 3.0);
  TaskVector sigma;
  for (int i = 0; i < kTaskDimension; ++i)
    sigma[i] = above(random);
  const Prescribed p = prescribed(sigma, random);
  const TaskVector r = TaskVector::Random();
  BoundedDampedLeastSquares solver(kColumns, DampingConfig{});
  Eigen::VectorXd x(kColumns);
  const Unbounded b;
  const DampedLeastSquaresReport& report =
      solver.solve(p.J, r, Eigen::VectorXd::Zero(kColumns), b.lower, b.upper, x);
  EXPECT_LT((p.J * x - r).cwiseAbs().maxCoeff(), 1e-12);  // tasks met exactly
  // Minimum norm: no component in the null space of J.
  EXPECT_LT((p.V.rightCols(kColumns - kTaskDimension).transpose() * x).cwiseAbs().maxCoeff(),
            1e-12);
  EXPECT_EQ(report.max_damping, 0.0);
  // The Cholesky path ran: it reports the bound it proved, at least epsilon.
  EXPECT_GE(report.min_singular_value, DampingConfig{}.singular_value_threshold);
  EXPECT_LE(report.min_singular_value, sigma.minCoeff());
  EXPECT_EQ(report.solves, 1);
  EXPECT_EQ(report.held_columns, 0);
  // The null-space motion is projected exactly on this (Cholesky) path too.
  const Eigen::VectorXd z = Eigen::VectorXd::Random(kColumns);
  Eigen::VectorXd with(kColumns);
  solver.solve(p.J, r, z, b.lower, b.upper, with);
  const Eigen::MatrixXd null_basis = p.V.rightCols(kColumns - kTaskDimension);
  EXPECT_LT(((with - x) - null_basis * null_basis.transpose() * z).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DampedLeastSquares, NullSpaceMotionDoesNotChangeTheTasks) {
  std::mt19937_64 random(2);
  TaskVector sigma = TaskVector::LinSpaced(0.005, 2.0);  // some directions damped
  const Prescribed p = prescribed(sigma, random);
  const TaskVector r = TaskVector::Random();
  const Eigen::VectorXd z = Eigen::VectorXd::Random(kColumns);
  BoundedDampedLeastSquares solver(kColumns, DampingConfig{});
  Eigen::VectorXd without(kColumns), with(kColumns);
  const Unbounded b;
  solver.solve(p.J, r, Eigen::VectorXd::Zero(kColumns), b.lower, b.upper, without);
  const double damping = solver.solve(p.J, r, z, b.lower, b.upper, with).max_damping;
  EXPECT_GT(damping, 0.0);
  EXPECT_LT((p.J * (with - without)).cwiseAbs().maxCoeff(), 1e-12);  // damped or not
  // ... and it is z's projection onto the null space of J.
  const Eigen::MatrixXd null_basis = p.V.rightCols(kColumns - kTaskDimension);
  EXPECT_LT(((with - without) - null_basis * null_basis.transpose() * z).cwiseAbs().maxCoeff(),
            1e-10);
}

TEST(DampedLeastSquares, DampingRisesSmoothlyBelowTheThreshold) {
  std::mt19937_64 random(3);
  const DampingConfig config;  // epsilon = lambda_max = 0.02
  const TaskVector r = TaskVector::Random();
  BoundedDampedLeastSquares solver(kColumns, config);
  Eigen::VectorXd x(kColumns);
  const Unbounded b;
  // The weakest singular value sweeps through the threshold down to the singularity.
  double previous_gain = 0.0;
  for (double weak : {0.1, 0.0200001, 0.02, 0.0199999, 0.01, 1e-4, 0.0}) {
    TaskVector sigma = TaskVector::LinSpaced(0.5, 2.0);
    sigma[0] = weak;
    const Prescribed p = prescribed(sigma, random);
    solver.solve(p.J, r, Eigen::VectorXd::Zero(kColumns), b.lower, b.upper, x);
    EXPECT_LT((x - damped_solution(p, r, config)).cwiseAbs().maxCoeff(), 1e-9) << "sigma " << weak;
    // The gain of the weak direction: 1 / sigma above epsilon, sigma / epsilon^2 below.
    const double gain = (p.V.col(0).dot(x)) / (p.U.col(0).dot(r));
    const double expected =
        weak >= config.singular_value_threshold
            ? 1.0 / weak
            : weak / (config.singular_value_threshold * config.singular_value_threshold);
    EXPECT_NEAR(gain, expected, 1e-6 * std::max(1.0, expected)) << "sigma " << weak;
    EXPECT_LE(gain, 1.0 / config.singular_value_threshold + 1e-6);  // bounded by 1 / epsilon
    if (weak == 0.0200001) previous_gain = gain;
    if (weak == 0.0199999) {
      EXPECT_NEAR(gain, previous_gain, 1e-3);  // continuous at epsilon
    }
  }
}

TEST(DampedLeastSquares, BoundsHoldAndHeldColumnsSitOnThem) {
  std::mt19937_64 random(4);
  std::uniform_real_distribution<double> above(0.1, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    TaskVector sigma;
    for (int i = 0; i < kTaskDimension; ++i)
      sigma[i] = above(random);
    const Prescribed p = prescribed(sigma, random);
    const TaskVector r = 3.0 * TaskVector::Random();
    const Eigen::VectorXd z = Eigen::VectorXd::Random(kColumns);
    // The first 6 columns unbounded (a floating base), the others within +-0.5.
    Unbounded b;
    b.lower.tail(kColumns - 6).setConstant(-0.5);
    b.upper.tail(kColumns - 6).setConstant(0.5);
    BoundedDampedLeastSquares solver(kColumns, DampingConfig{});
    Eigen::VectorXd x(kColumns);
    const DampedLeastSquaresReport report = solver.solve(p.J, r, z, b.lower, b.upper, x);
    ASSERT_TRUE(x.allFinite());
    EXPECT_TRUE((x.array() >= b.lower.array()).all() && (x.array() <= b.upper.array()).all());
    EXPECT_EQ(report.solves == 1, report.held_columns == 0);  // a clamping round per hold set
    int on_bound = 0;
    for (int j = 6; j < kColumns; ++j)
      on_bound += std::abs(x[j]) == 0.5;
    EXPECT_GE(on_bound, report.held_columns);
    // With no bound active the unbounded solution comes back.
    if (report.held_columns == 0) {
      Eigen::VectorXd free(kColumns);
      const Unbounded none;
      solver.solve(p.J, r, z, none.lower, none.upper, free);
      EXPECT_LT((free - x).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(DampedLeastSquares, SecondRightHandSideReusesTheDecomposition) {
  std::mt19937_64 random(5);
  TaskVector sigma = TaskVector::LinSpaced(0.005, 2.0);
  const Prescribed p = prescribed(sigma, random);
  const DampingConfig config;
  BoundedDampedLeastSquares solver(kColumns, config);
  Eigen::VectorXd x(kColumns), again(kColumns);
  const Unbounded b;
  solver.solve(p.J, TaskVector::Random(), Eigen::VectorXd::Random(kColumns), b.lower, b.upper, x);
  const TaskVector r2 = TaskVector::Random();
  solver.apply_damped_inverse(r2, again);
  EXPECT_LT((again - damped_solution(p, r2, config)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DampedLeastSquares, RefusesMismatchedSizes) {
  BoundedDampedLeastSquares solver(kColumns, DampingConfig{});
  const TaskJacobian J = TaskJacobian::Zero(kTaskDimension, kColumns - 1);
  Eigen::VectorXd v(kColumns);
  EXPECT_THROW(solver.solve(J, TaskVector::Zero(), v, v, v, v), std::invalid_argument);
}

}  // namespace
}  // namespace lola::local_stabilizer_ik
