// The MPC of one direction: the discrete-adjoint gradient against central finite
// differences (with contact switches in the horizon), and the solver's guarantees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "lola/mpc_stabilizer/horizon_builder.hpp"
#include "lola/mpc_stabilizer/mpc_solver.hpp"
#include "mpc_test_support.hpp"

namespace lola::mpc_stabilizer {
namespace {

constexpr int kSteps = 267;  // 0.8 s of 3 ms

State pushed_state(const ModelParameters& p, double phi = 0.03, double phid = 0.15) {
  State x = State::Zero();
  x[0] = test::static_z(p);
  x[1] = phi;
  x[3] = phid;
  return x;
}

// The model's branch at every grid point of the last forward pass.
std::vector<int> branches(const MpcSolver& solver, const Horizon& h, const std::vector<double>& u, double p) {
  std::vector<int> out;
  for (int k = 0; k < h.steps; ++k) {
    ContactState c;
    solver.model().acceleration(solver.trajectory()[static_cast<std::size_t>(k)].head<4>(),
                                solver.applied_inputs(h, k, u[static_cast<std::size_t>(k)], p), &c);
    out.push_back(c.points + (c.saturated ? 16 : 0));
  }
  return out;
}

// The adjoint gradient at (u, param) against central differences of the cost, for every
// `stride`-th u_k and for Delta L, where the active contact set is the same at +-eps.
struct FdCheck {
  int checked = 0, skipped = 0;
  int switches = 0;  // contact or saturation switches along the horizon
};
FdCheck check_gradient(MpcSolver& solver, const Horizon& h, const std::vector<double>& u,
                       double param, int stride) {
  FdCheck out;
  std::vector<double> g(static_cast<std::size_t>(h.steps));
  double g_p = 0.0;
  solver.gradient(h, u.data(), param, g.data(), g_p);
  const std::vector<int> base = branches(solver, h, u, param);
  for (std::size_t k = 1; k < base.size(); ++k)
    out.switches += base[k] != base[k - 1];
  double g_max = 0.0;
  for (double v : g)
    g_max = std::max(g_max, std::abs(v));
  const double eps = 1e-6;
  for (int k = 0; k < h.steps; k += stride) {
    std::vector<double> up = u, um = u;
    up[static_cast<std::size_t>(k)] += eps;
    um[static_cast<std::size_t>(k)] -= eps;
    const double jp = solver.cost(h, up.data(), param);
    const bool same_p = branches(solver, h, up, param) == base;
    const double jm = solver.cost(h, um.data(), param);
    const bool same_m = branches(solver, h, um, param) == base;
    if (!same_p || !same_m) {
      ++out.skipped;
      continue;
    }
    const double fd = (jp - jm) / (2.0 * eps);
    EXPECT_LT(std::abs(fd - g[static_cast<std::size_t>(k)]) / std::max(g_max, 1e-12), 1e-6)
        << "u_" << k << ": adjoint " << g[static_cast<std::size_t>(k)] << " fd " << fd;
    ++out.checked;
  }
  const double jp = solver.cost(h, u.data(), param + eps);
  const bool same_p = branches(solver, h, u, param + eps) == base;
  const double jm = solver.cost(h, u.data(), param - eps);
  const bool same_m = branches(solver, h, u, param - eps) == base;
  if (same_p && same_m) {
    const double fd = (jp - jm) / (2.0 * eps);
    EXPECT_LT(std::abs(fd - g_p) / std::max(std::abs(fd), 1e-9), 1e-6)
        << "Delta L: adjoint " << g_p << " fd " << fd;
    ++out.checked;
  } else {
    ++out.skipped;
  }
  return out;
}

TEST(MpcSolver, AdjointGradientMatchesCentralDifferencesAcrossContactSwitches) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int checked = 0, skipped = 0;
  for (int trial = 0; trial < 4; ++trial) {
    test::StepInPlace gait;
    gait.x0 = trial % 2 ? 0.1 : 0.0;  // lateral (feet apart) and sagittal
    gait.x1 = trial % 2 ? -0.1 : 0.0;
    gait.sway = 0.02 * uni(rng);
    const Horizon h = gait.make(0.05 * trial, kSteps, pushed_state(p, 0.02 * uni(rng), 0.2 * uni(rng)));
    std::vector<double> u(kSteps);
    for (double& v : u) v = uni(rng);
    const FdCheck c = check_gradient(solver, h, u, 0.05 * uni(rng), 3);
    EXPECT_GT(c.switches, 0) << "the horizon should switch contacts";
    checked += c.checked;
    skipped += c.skipped;
  }
  EXPECT_GT(checked, 4 * 80);
  EXPECT_LT(skipped, checked / 10);
}

// With a reference r_k in the cost (the nominal gait's prediction) the adjoint is as exact,
// and the cost is that of x - r.
TEST(MpcSolver, WithAReferenceTheGradientStillMatchesCentralDifferences) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  test::StepInPlace gait;
  gait.x0 = 0.1;
  gait.x1 = -0.1;
  Horizon h = gait.make(0.05, kSteps, pushed_state(p, 0.02, 0.1));
  std::vector<double> u(kSteps, 0.05);
  const double param = 0.02;
  const double j_plain = solver.cost(h, u.data(), param);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (State& r : h.reference)
    r << 0.0, 0.02 * uni(rng), 0.0, 0.1 * uni(rng), 0.0, 0.0;
  h.use_reference = true;
  EXPECT_NE(solver.cost(h, u.data(), param), j_plain);
  const FdCheck c = check_gradient(solver, h, u, param, 7);
  EXPECT_GT(c.checked, 30);
  EXPECT_LT(c.skipped, c.checked / 10);

  // The reference is the trajectory of u = 0, p = 0 itself: that costs nothing.
  std::vector<double> zero(kSteps, 0.0);
  Horizon still = h;
  solver.cost(still, zero.data(), 0.0);
  std::copy(solver.trajectory().begin(), solver.trajectory().begin() + kSteps + 1,
            still.reference.begin());
  EXPECT_NEAR(solver.cost(still, zero.data(), 0.0), 0.0, 1e-12)
      << "x = r, u = 0, p = 0 costs nothing";
}

// The step after the modified one moves with Delta L (the planner re-anchors it at the moved
// foot): its share of dJ/dDelta L is exact too, and it changes the cost.
TEST(MpcSolver, TheFollowingStepsShareOfTheGradientMatchesCentralDifferences) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  const double eps = 1e-6;
  int checked = 0;
  for (int trial = 0; trial < 2; ++trial) {
    test::StepInPlace gait;
    gait.x0 = trial ? 0.1 : 0.0;
    gait.x1 = trial ? -0.1 : 0.0;
    gait.liftoff = 0.0;
    gait.touchdown = 0.35;
    gait.follow = true;
    gait.follow_liftoff = 0.45;
    gait.follow_touchdown = 0.75;
    const Horizon h = gait.make(0.05, kSteps, pushed_state(p, 0.01, 0.05));
    ASSERT_GT(h.follow_blend[static_cast<std::size_t>(kSteps)], 0.99);
    std::vector<double> u(kSteps, 0.1);
    const double param = 0.04;
    std::vector<double> g(kSteps);
    double g_p = 0.0;
    solver.gradient(h, u.data(), param, g.data(), g_p);
    const std::vector<int> base = branches(solver, h, u, param);
    const double jp = solver.cost(h, u.data(), param + eps);
    const bool same_p = branches(solver, h, u, param + eps) == base;
    const double jm = solver.cost(h, u.data(), param - eps);
    const bool same_m = branches(solver, h, u, param - eps) == base;
    ASSERT_TRUE(same_p && same_m) << "the active contact set changed at +-eps";
    const double fd = (jp - jm) / (2.0 * eps);
    EXPECT_LT(std::abs(fd - g_p) / std::max(std::abs(fd), 1e-9), 1e-6) << "Delta L: adjoint " << g_p << " fd " << fd;
    ++checked;

    Horizon alone = h;  // the same without the following step's move
    std::fill(alone.follow_blend.begin(), alone.follow_blend.end(), 0.0);
    std::fill(alone.follow_blend_rate.begin(), alone.follow_blend_rate.end(), 0.0);
    std::fill(alone.follow_blend_acceleration.begin(), alone.follow_blend_acceleration.end(), 0.0);
    EXPECT_NE(solver.cost(alone, u.data(), param), solver.cost(h, u.data(), param));
  }
  EXPECT_EQ(checked, 2);
}

// add_equilibrium_torque: on a plan whose CoM sways between two grounded feet (which the
// contacts alone would answer with a tilt), the unmodified plan stays upright; a pushed
// state still falls away from upright, and the gradient stays exact (the torque is an input).
TEST(MpcSolver, TheEquilibriumTorqueHoldsTheUnmodifiedPlanUpright) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  test::StepInPlace gait;
  gait.x0 = 0.1;
  gait.x1 = -0.1;
  gait.sway = 0.05;
  gait.step = false;
  State upright = State::Zero();
  upright[0] = test::static_z(p);
  const std::vector<double> u(kSteps, 0.0);
  const auto max_phi = [&](const Horizon& h) {
    solver.cost(h, u.data(), 0.0);
    double m = 0.0;
    for (const State& x : solver.trajectory()) m = std::max(m, std::abs(x[1]));
    return m;
  };
  Horizon plain = gait.make(0.1, kSteps, upright);
  EXPECT_GT(max_phi(plain), 1e-3) << "the contacts alone tilt the model under the swaying plan";
  add_equilibrium_torque(solver.model(), plain);
  EXPECT_LT(max_phi(plain), 1e-12);

  Horizon pushed = gait.make(0.1, kSteps, pushed_state(p, 0.02, 0.1));
  add_equilibrium_torque(solver.model(), pushed);
  EXPECT_GT(max_phi(pushed), 0.02);
  std::vector<double> g(kSteps), up(u), um(u);
  double g_p = 0.0;
  solver.gradient(pushed, u.data(), 0.0, g.data(), g_p);
  const double eps = 1e-6;
  up[40] += eps;
  um[40] -= eps;
  const double fd = (solver.cost(pushed, up.data(), 0.0) - solver.cost(pushed, um.data(), 0.0)) / (2.0 * eps);
  EXPECT_NEAR(fd, g[40], 1e-6 * std::max(1.0, std::abs(fd)));
}

TEST(MpcSolver, CostNeverIncreasesAndBoundsHold) {
  const ModelParameters p = test::test_model();
  SolverConfig config;
  config.u_max = 2.0;
  MpcSolver solver(p, CostWeights{}, config, 512);
  test::StepInPlace gait;
  Horizon h = gait.make(0.0, kSteps, pushed_state(p, 0.06, 0.4));  // a hard push
  h.parameter_min = -0.05;
  h.parameter_max = 0.05;
  std::vector<double> u(kSteps, 0.0);
  double param = 0.0;
  double previous = solver.cost(h, u.data(), param);
  for (int it = 0; it < 30; ++it) {
    const SolveStats stats = solver.solve(h, u.data(), param, 1);
    EXPECT_LE(stats.final_cost, stats.initial_cost);
    EXPECT_LE(stats.final_cost, previous + 1e-12 * std::abs(previous));
    previous = stats.final_cost;
    for (double v : u) {
      EXPECT_LE(v, config.u_max);
      EXPECT_GE(v, -config.u_max);
    }
    EXPECT_LE(param, h.parameter_max);
    EXPECT_GE(param, h.parameter_min);
  }
  // The push is large: the step bound and the acceleration bound are reached.
  EXPECT_DOUBLE_EQ(param, h.parameter_max);
  EXPECT_GT(*std::max_element(u.begin(), u.end()), 0.99 * config.u_max);
}

TEST(MpcSolver, AStepForwardReducesTheCostOfAForwardPush) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  const Horizon h = test::StepInPlace{}.make(0.0, kSteps, pushed_state(p));
  std::vector<double> u(kSteps, 0.0);
  double param = 0.0;
  const SolveStats stats = solver.solve(h, u.data(), param, 10);
  EXPECT_LT(stats.final_cost, 0.8 * stats.initial_cost);
  EXPECT_GT(param, 0.0);  // pushed forward: step forward
  EXPECT_EQ(stats.iterations, 10);
}

TEST(MpcSolver, WarmStartBeatsColdStartAfterTheSameIterations) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, 512);
  const test::StepInPlace gait;
  // First solve at t = 0, then the next one 20 ms later from the state the model reaches.
  const Horizon h0 = gait.make(0.0, kSteps, pushed_state(p));
  std::vector<double> u0(kSteps, 0.0);
  double p0 = 0.0;
  solver.solve(h0, u0.data(), p0, 20);
  solver.cost(h0, u0.data(), p0);
  const int shift = 7;  // 21 ms of 3 ms steps
  const Horizon h1 = gait.make(shift * 0.003, kSteps, solver.trajectory()[shift]);
  std::vector<double> warm(kSteps, 0.0), cold(kSteps, 0.0);
  for (int k = 0; k + shift < kSteps; ++k) warm[static_cast<std::size_t>(k)] = u0[static_cast<std::size_t>(k + shift)];
  double p_warm = p0, p_cold = 0.0;
  const SolveStats sw = solver.solve(h1, warm.data(), p_warm, 3);
  const SolveStats sc = solver.solve(h1, cold.data(), p_cold, 3);
  EXPECT_LT(sw.final_cost, sc.final_cost);
}

TEST(MpcSolver, ConvergesWithoutContactSwitches) {
  const ModelParameters p = test::test_model();
  SolverConfig config;
  config.relative_tolerance = 0.0;
  MpcSolver solver(p, CostWeights{}, config, 512);
  test::StepInPlace gait;
  gait.step = false;  // both feet stay on the ground; a small lean, T_s not saturated
  gait.x0 = 0.1;
  gait.x1 = -0.1;
  const Horizon h = gait.make(0.0, kSteps, pushed_state(p, 0.005, 0.02));
  std::vector<double> u(kSteps, 0.0);
  double param = 0.0;
  const SolveStats stats = solver.solve(h, u.data(), param, 200);
  std::vector<double> g(kSteps);
  double g_p = 0.0;
  solver.gradient(h, u.data(), param, g.data(), g_p);
  double norm2 = 0.0;
  for (double v : g) norm2 += v * v / h.step_s;
  EXPECT_LT(std::sqrt(norm2), 1e-4 * stats.initial_gradient_norm)
      << "after " << stats.iterations << " iterations";
}

TEST(MpcSolver, RejectsAHorizonBeyondItsCapacity) {
  MpcSolver solver(test::test_model(), CostWeights{}, SolverConfig{}, 100);
  const Horizon h = test::StepInPlace{}.make(0.0, 200, State::Zero());
  std::vector<double> u(200, 0.0);
  EXPECT_THROW(solver.cost(h, u.data(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace lola::mpc_stabilizer
