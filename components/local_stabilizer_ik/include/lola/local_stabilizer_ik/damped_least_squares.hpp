// Box-bounded, selectively damped least squares with a null-space term: the linear solve of
// every IK step (differential and position level).
//
// For a task Jacobian J (20 x c), a task-space right-hand side r (20) and a null-space
// motion z (c), it returns the step x (c) with lower <= x <= upper:
//
//   x = x_H + J_F^# (r - J x_H) + (I - J_F^+ J_F) z_F
//
// where H is the set of columns held at a bound (x_H: their bound values, zero elsewhere),
// J_F is J with the held columns zeroed and z_F is z with them zeroed.
// - J_F^# is the damped inverse. From the eigen-decomposition J_F J_F^T = U diag(sigma_i^2)
//   U^T (the singular values of J_F), J_F^# = J_F^T U diag(1 / (sigma_i^2 + lambda_i^2)) U^T
//   with a damping that rises smoothly below the threshold epsilon (Maciejewski & Klein;
//   per direction, as Chiaverini's selective damping):
//     lambda_i^2 = lambda_max^2 (1 - (sigma_i / epsilon)^2)  for sigma_i < epsilon, else 0.
//   Far from singularities J_F^# is the exact pseudo-inverse; near one, the gain
//   sigma_i / (sigma_i^2 + lambda_i^2) of a weak direction stays bounded instead of growing
//   as 1 / sigma_i (with the default lambda_max = epsilon it is sigma_i / epsilon^2: at most
//   1 / epsilon, falling linearly to 0 at the singularity), and lambda_i and the gain are
//   continuous in sigma_i, so the solution does not jump when a singular value crosses
//   epsilon.
// - I - J_F^+ J_F is the orthogonal projector onto the null space of J_F, undamped (over the
//   directions with sigma_i above the rank tolerance 1e-3 sigma_max, below which the
//   eigen-decomposition's rounding would leak into the tasks), so the null-space motion does
//   not change the task velocity, damped directions or not.
// - Fast path: if J_F J_F^T - s I is positive definite for s = max(epsilon^2, (1e-3)^2
//   trace(J_F J_F^T)) (a Cholesky factorization of the shifted matrix succeeds), every
//   sigma_i^2 exceeds s: no direction is damped or below the rank tolerance, and both
//   operators above reduce to the pseudo-inverse J_F^T (J_F J_F^T)^-1, which one Cholesky
//   factorization gives at a tenth of the eigen-decomposition's cost. Walking away from
//   singularities this is the path taken; the result is the same either way.
// - Bounds by clamping (Baerlocher & Boulic's clamping loop): solve, hold every column that
//   left its box at the violated bound, solve again for the others; at most one solve per
//   bounded column plus one. The result is always within the bounds; with columns held the
//   tasks are met in the damped least-squares sense. Unbounded columns (the floating base)
//   use -inf/+inf bounds.
// No allocation in solve(): every work array is sized in the constructor.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/local_stabilizer_ik/task_kinematics.hpp"

namespace lola::local_stabilizer_ik {

/// Damping of the least-squares inverse near singular configurations. Singular values of
/// the task Jacobian mix m/rad (positions per joint angle) and rad/rad (orientations): for
/// LOLA's legs sigma ~ 0.2 * sin(knee angle) in the leg-length direction, so the default
/// threshold 0.02 starts damping at a knee angle of about 0.1 rad.
struct DampingConfig {
  double singular_value_threshold = 0.02;  // epsilon: damping below this singular value [-]
  double max_damping = 0.02;               // lambda_max: damping at sigma = 0 [-]
  template <class V>
  void visit(V& v) {
    v.field("singular_value_threshold", singular_value_threshold,
            "epsilon: damping below this singular value of J", config::Range{1e-6, 1.0});
    v.field("max_damping", max_damping, "lambda_max: damping at a zero singular value",
            config::Range{1e-6, 1.0});
  }
};

/// What one solve did.
struct DampedLeastSquaresReport {
  // Smallest singular value of J (all columns free) when it is below the fast path's
  // threshold sqrt(s) >= epsilon; otherwise sqrt(s), the lower bound the fast path proved.
  double min_singular_value = 0.0;
  double max_damping = 0.0;  // largest lambda_i of the final solve (0: undamped)
  int held_columns = 0;      // columns held at a bound in the final solve
  int solves = 0;            // factorizations: 1 + clamping rounds
};

class BoundedDampedLeastSquares {
 public:
  BoundedDampedLeastSquares(int columns, const DampingConfig& config);

  /// The step x (module comment) for J (20 x columns), r, z, lower, upper (columns each;
  /// lower <= upper). x must have `columns` entries. No allocation.
  const DampedLeastSquaresReport& solve(const TaskJacobian& jacobian, const TaskVector& rhs,
                                        const Eigen::VectorXd& null_space_motion,
                                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                        Eigen::VectorXd& step);

  /// J_F^# rhs with the held set and decomposition of the last solve() (held columns get
  /// 0), for a second right-hand side at the same configuration. No allocation.
  void apply_damped_inverse(const TaskVector& rhs, Eigen::VectorXd& step);

  const DampedLeastSquaresReport& report() const { return report_; }

 private:
  using Gram = Eigen::Matrix<double, kTaskDimension, kTaskDimension>;
  /// One unbounded solve with the current held set; returns the largest lambda_i used and
  /// sets min_singular_ (the module comment's report value).
  double solve_free_columns(const TaskVector& rhs, const Eigen::VectorXd& null_space_motion,
                            Eigen::VectorXd& step);
  /// The damped solve from the eigen-decomposition of gram_.
  double solve_with_eigen_decomposition(const TaskVector& rhs,
                                        const Eigen::VectorXd& null_space_motion,
                                        Eigen::VectorXd& step);

  DampingConfig config_;
  TaskJacobian free_jacobian_;  // J_F
  Gram gram_;                   // J_F J_F^T
  Gram shifted_gram_;           // J_F J_F^T - s I, the fast path's test
  Eigen::LLT<Gram> cholesky_;
  Eigen::SelfAdjointEigenSolver<Gram> eigen_;
  bool last_undamped_ = false;   // the last solve took the Cholesky path
  double min_singular_ = 0.0;    // of the last solve (see the report)
  TaskVector reduced_rhs_;       // r - J x_H
  TaskVector combination_;       // U^T-space coefficients
  TaskVector damped_gain_;       // 1 / (sigma_i^2 + lambda_i^2) of the last solve
  Eigen::VectorXd held_values_;  // x_H
  Eigen::VectorXd free_motion_;  // z_F
  std::vector<char> held_;       // per column: held at a bound
  DampedLeastSquaresReport report_;
};

}  // namespace lola::local_stabilizer_ik
