#include "lola/local_stabilizer_ik/damped_least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lola::local_stabilizer_ik {
namespace {

// Directions with a singular value below this fraction of the largest are left out of the
// null-space projector: 1 / sigma_i^2 would amplify the eigen-decomposition's rounding
// (~1e-16 sigma_max^2) into the tasks beyond 1e-10.
constexpr double kRankTolerance = 1e-3;

}  // namespace

BoundedDampedLeastSquares::BoundedDampedLeastSquares(int columns, const DampingConfig& config)
    : config_(config),
      free_jacobian_(TaskJacobian::Zero(kTaskDimension, columns)),
      gram_(Gram::Zero()),
      shifted_gram_(Gram::Zero()),
      cholesky_(kTaskDimension),
      eigen_(kTaskDimension),
      reduced_rhs_(TaskVector::Zero()),
      combination_(TaskVector::Zero()),
      damped_gain_(TaskVector::Zero()),
      held_values_(Eigen::VectorXd::Zero(columns)),
      free_motion_(Eigen::VectorXd::Zero(columns)),
      held_(columns, 0) {
  if (!(config.singular_value_threshold > 0.0) || !(config.max_damping > 0.0))
    throw std::invalid_argument("damping threshold and maximum must be positive");
}

const DampedLeastSquaresReport& BoundedDampedLeastSquares::solve(
    const TaskJacobian& jacobian, const TaskVector& rhs, const Eigen::VectorXd& null_space_motion,
    const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, Eigen::VectorXd& step) {
  const Eigen::Index columns = free_jacobian_.cols();
  if (jacobian.cols() != columns || null_space_motion.size() != columns ||
      lower.size() != columns || upper.size() != columns || step.size() != columns)
    throw std::invalid_argument("BoundedDampedLeastSquares::solve: size mismatch");

  std::fill(held_.begin(), held_.end(), 0);
  held_values_.setZero();
  free_jacobian_ = jacobian;
  free_motion_ = null_space_motion;
  report_ = DampedLeastSquaresReport{};

  // Each round holds at least one more column, so this ends after at most one round per
  // bounded column; the last round has no violation.
  for (;;) {
    reduced_rhs_ = rhs;
    reduced_rhs_.noalias() -= jacobian * held_values_;
    report_.max_damping = solve_free_columns(reduced_rhs_, free_motion_, step);
    if (report_.solves++ == 0) report_.min_singular_value = min_singular_;
    bool violated = false;
    for (Eigen::Index j = 0; j < columns; ++j) {
      if (held_[j]) continue;
      const double bound =
          step[j] < lower[j] ? lower[j] : (step[j] > upper[j] ? upper[j] : step[j]);
      if (bound == step[j]) continue;
      // Hold it at the bound it crossed: its column leaves J_F, its motion goes to x_H.
      held_[j] = 1;
      held_values_[j] = bound;
      free_jacobian_.col(j).setZero();
      free_motion_[j] = 0.0;
      ++report_.held_columns;
      violated = true;
    }
    if (!violated) return report_;
  }
}

double BoundedDampedLeastSquares::solve_free_columns(const TaskVector& rhs,
                                                     const Eigen::VectorXd& null_space_motion,
                                                     Eigen::VectorXd& step) {
  gram_.noalias() = free_jacobian_ * free_jacobian_.transpose();
  const double epsilon = config_.singular_value_threshold;
  // trace >= sigma_max^2, so the shift also covers the rank tolerance.
  const double shift = std::max(epsilon * epsilon, kRankTolerance * kRankTolerance * gram_.trace());
  shifted_gram_ = gram_;
  shifted_gram_.diagonal().array() -= shift;
  cholesky_.compute(shifted_gram_);
  last_undamped_ = cholesky_.info() == Eigen::Success;
  if (!last_undamped_) return solve_with_eigen_decomposition(rhs, null_space_motion, step);

  // Every sigma_i^2 > shift: x = x_H + z + J_F^T (J_F J_F^T)^-1 (rhs - J_F z).
  min_singular_ = std::sqrt(shift);
  cholesky_.compute(gram_);
  combination_ = rhs;
  combination_.noalias() -= free_jacobian_ * null_space_motion;
  cholesky_.solveInPlace(combination_);
  step = held_values_ + null_space_motion;
  step.noalias() += free_jacobian_.transpose() * combination_;
  return 0.0;
}

double BoundedDampedLeastSquares::solve_with_eigen_decomposition(
    const TaskVector& rhs, const Eigen::VectorXd& null_space_motion, Eigen::VectorXd& step) {
  eigen_.compute(gram_);
  const auto& s = eigen_.eigenvalues();  // sigma_i^2, ascending
  const auto& U = eigen_.eigenvectors();
  const double sigma_max = std::sqrt(std::max(s[kTaskDimension - 1], 0.0));
  const double epsilon = config_.singular_value_threshold;
  const double lambda_max2 = config_.max_damping * config_.max_damping;
  min_singular_ = std::sqrt(std::max(s[0], 0.0));

  // In the basis U: damped task part g_i (u_i^T rhs) minus the projection p_i (u_i^T J_F z)
  // of the null-space motion onto the row space; both map back to joint space by J_F^T U.
  const TaskVector task_part = U.transpose() * rhs;
  const TaskVector row_space_part = U.transpose() * (free_jacobian_ * null_space_motion);
  double max_lambda2 = 0.0;
  for (int i = 0; i < kTaskDimension; ++i) {
    const double s_i = std::max(s[i], 0.0);
    const double sigma_i = std::sqrt(s_i);
    const double lambda2 =
        sigma_i < epsilon ? lambda_max2 * (1.0 - (sigma_i / epsilon) * (sigma_i / epsilon)) : 0.0;
    max_lambda2 = std::max(max_lambda2, lambda2);
    const double denominator = s_i + lambda2;
    damped_gain_[i] = denominator > 0.0 ? 1.0 / denominator : 0.0;
    const double projection_gain = sigma_i > kRankTolerance * sigma_max ? 1.0 / s_i : 0.0;
    combination_[i] = damped_gain_[i] * task_part[i] - projection_gain * row_space_part[i];
  }
  step = held_values_ + null_space_motion;
  step.noalias() += free_jacobian_.transpose() * (U * combination_);
  return std::sqrt(max_lambda2);
}

void BoundedDampedLeastSquares::apply_damped_inverse(const TaskVector& rhs, Eigen::VectorXd& step) {
  if (last_undamped_) {
    combination_ = cholesky_.solve(rhs);
    step.noalias() = free_jacobian_.transpose() * combination_;
    return;
  }
  const auto& U = eigen_.eigenvectors();
  combination_ = damped_gain_.cwiseProduct(U.transpose() * rhs);
  step.noalias() = free_jacobian_.transpose() * (U * combination_);
}

}  // namespace lola::local_stabilizer_ik
