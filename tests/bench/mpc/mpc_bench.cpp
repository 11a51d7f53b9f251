// The MPC's cost per call: one prediction over 0.8 s (267 explicit Euler steps of 3 ms; the
// paper: 40 us), one gradient (prediction with partials plus the discrete adjoint), and one
// full solve of one direction (3 Fletcher-Reeves iterations with line search; the paper:
// < 3.5 ms), from a pushed state while stepping in place, warm started from zero.
#include <benchmark/benchmark.h>

#include <vector>

#include "mpc_test_support.hpp"

namespace {

using namespace lola::mpc_stabilizer;

constexpr int kSteps = 267;

State pushed(const ModelParameters& p) {
  State x = State::Zero();
  x[0] = test::static_z(p);
  x[1] = 0.03;
  x[3] = 0.15;
  return x;
}

void BM_Prediction(benchmark::State& state) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, kSteps);
  const Horizon h = test::StepInPlace{}.make(0.0, kSteps, pushed(p));
  std::vector<double> u(kSteps, 0.1);
  for (auto _ : state) benchmark::DoNotOptimize(solver.cost(h, u.data(), 0.02));
}
BENCHMARK(BM_Prediction)->Unit(benchmark::kMicrosecond);

void BM_Gradient(benchmark::State& state) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, kSteps);
  const Horizon h = test::StepInPlace{}.make(0.0, kSteps, pushed(p));
  std::vector<double> u(kSteps, 0.1), g(kSteps);
  double gp = 0.0;
  for (auto _ : state) benchmark::DoNotOptimize(solver.gradient(h, u.data(), 0.02, g.data(), gp));
}
BENCHMARK(BM_Gradient)->Unit(benchmark::kMicrosecond);

void BM_SolveOneDirection(benchmark::State& state) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, kSteps);
  const Horizon h = test::StepInPlace{}.make(0.0, kSteps, pushed(p));
  std::vector<double> u(kSteps);
  for (auto _ : state) {
    std::fill(u.begin(), u.end(), 0.0);
    double param = 0.0;
    benchmark::DoNotOptimize(solver.solve(h, u.data(), param, 3));
  }
}
BENCHMARK(BM_SolveOneDirection)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
