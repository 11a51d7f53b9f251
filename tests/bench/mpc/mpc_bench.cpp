// The MPC's cost per call: one prediction over 0.8 s (267 explicit Euler steps of 3 ms; the
// paper: 40 us), one gradient (prediction with partials plus the discrete adjoint), and one
// full solve of one direction (3 Fletcher-Reeves iterations with line search; the paper:
// < 3.5 ms), from a pushed state while stepping in place, warm started from zero; and the
// whole cycle the mpc_stabilizer process runs every 20 ms (PredictiveStabilizer::solve: both
// directions, the horizon built from the plan, the warm start, the heuristic's Delta L^0) on
// the planner's stepping in place with config/mpc_stabilizer.yaml.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/model/inclination.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/node_config.hpp"
#include "lola/mpc_stabilizer/predictive_stabilizer.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "mpc_test_support.hpp"

namespace {

using namespace lola::mpc_stabilizer;
namespace config = lola::config;
namespace model = lola::model;
namespace pattern = lola::pattern;
namespace planner = lola::planner;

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
  for (auto _ : state)
    benchmark::DoNotOptimize(solver.cost(h, u.data(), 0.02));
}
BENCHMARK(BM_Prediction)->Unit(benchmark::kMicrosecond);

void BM_Gradient(benchmark::State& state) {
  const ModelParameters p = test::test_model();
  MpcSolver solver(p, CostWeights{}, SolverConfig{}, kSteps);
  const Horizon h = test::StepInPlace{}.make(0.0, kSteps, pushed(p));
  std::vector<double> u(kSteps, 0.1), g(kSteps);
  double gp = 0.0;
  for (auto _ : state)
    benchmark::DoNotOptimize(solver.gradient(h, u.data(), 0.02, g.data(), gp));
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

// One solve every 20 ms through a step's swing and the double support after it (40 solves,
// the first of the step from the heuristic, the rest warm started), a lean that changes.
void BM_StabilizerCycle(benchmark::State& state) {
  const model::Robot robot = model::load_robot(std::string(LOLA_ROBOT_DIR) + "/lola.urdf",
                                               std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  NodeConfig config;
  config::load_file(std::string(LOLA_SOURCE_DIR) + "/config/mpc_stabilizer.yaml", config);
  // Every cycle solves: engaged (on_lean, the default, skips the solve until a push) is the
  // cycle that counts for the 20 ms budget.
  config.algorithm.engage.mode = "always";
  planner::Planner planner(planner::PlannerConfig{}, planner::nominal_stance(robot));
  planner.start(0);
  planner::Command step_in_place;
  step_in_place.mode = planner::Command::Mode::kStepInPlace;
  planner.command(step_in_place, 0);
  const pattern::WalkingPattern plan = planner.pattern();
  PredictiveStabilizer stabilizer(config.algorithm, mass_split(robot, config.foot_mass_link));
  const auto first = static_cast<uint64_t>(std::lround(plan.footsteps.at(0).t_liftoff_s * 1000.0));
  StabilizerInput in;
  in.z = {std::nan(""), std::nan("")};
  int k = 0;
  for (auto _ : state) {
    in.tick = first + static_cast<uint64_t>(20 * (k % 40));
    in.inclination_rate = model::inclination_of_lean(0.2 * std::sin(0.3 * k), 0.1, 0.0);
    ++k;
    benchmark::DoNotOptimize(stabilizer.solve(in, plan).step_offset);
  }
}
BENCHMARK(BM_StabilizerCycle)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
