// Cost of one simulated millisecond (one RobotSimulation::step(): all physics substeps,
// drives, contacts, sensors, truth) of the 24-joint LOLA model, standing still and while it
// is pushed. Counters: us_per_sim_ms (wall time per simulated ms) and rtf (simulated time per
// wall time), both on wall-clock time (UseRealTime: the real-time factor is about the wall).
// Run with --benchmark_repetitions=N for the median over N runs.
#include <benchmark/benchmark.h>

#include <string>

#include "lola/model/robot_description.hpp"
#include "lola/sim/robot_simulation.hpp"

namespace {

using lola::sim::RobotSimulation;

const lola::model::Robot& lola_robot() {
  static const lola::model::Robot robot = lola::model::load_robot(
      std::string(LOLA_ROBOT_DIR) + "/lola.urdf", std::string(LOLA_ROBOT_DIR) + "/lola.yaml");
  return robot;
}

void report(benchmark::State& state, const RobotSimulation& sim) {
  const double simulated_s = static_cast<double>(state.iterations()) * sim.config().tick_s;
  state.counters["rtf"] = benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
  // Inverted rate of simulated milliseconds: wall time per simulated ms (printed in us).
  state.counters["us_per_sim_ms"] = benchmark::Counter(
      simulated_s * 1e3, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_SimulatedMillisecondStanding(benchmark::State& state) {
  RobotSimulation sim(lola_robot(), lola::sim::SimulationConfig{});
  for (int k = 0; k < 500; ++k)
    sim.step();  // settled
  for (auto _ : state)
    sim.step();
  report(state, sim);
}

void BM_SimulatedMillisecondPushed(benchmark::State& state) {
  // Pushes of 100 ms, +-60 N forward/backward at the torso, every 250 ms: the robot sways,
  // its soles roll on their edges, and stands.
  RobotSimulation sim(lola_robot(), lola::sim::SimulationConfig{});
  lola::sim::Push push;
  push.link = "torso";
  push.point = Eigen::Vector3d(0.0, 0.0, 0.2);
  push.duration_ticks = 100;
  double sign = 1.0;
  for (auto _ : state) {
    if (sim.tick() % 250 == 0) {
      state.PauseTiming();
      if (sim.truth().fallen) sim.reset(sim.robot().description.nominal_posture());
      push.force = Eigen::Vector3d(sign * 60.0, 0.0, 0.0);
      push.start_tick = sim.tick();
      sim.add_push(push);
      sign = -sign;
      state.ResumeTiming();
    }
    sim.step();
  }
  report(state, sim);
}

BENCHMARK(BM_SimulatedMillisecondStanding)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_SimulatedMillisecondPushed)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
