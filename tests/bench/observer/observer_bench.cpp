// Per-tick cost of the observer (target: one step of both directions <= 5 us).
// BM_BipedObserverStep is the node's per-sample call: the T frame from the plan sample, the
// model inputs of both directions, each direction's EKF prediction (model step with its
// partials, F P F^T + Q), the frame change, the three scalar updates (the force measurement
// with its Jacobian). The inputs are a stepping-in-place plan (CoM sway, alternating swing
// feet, a slow turn) and noisy sensors, precomputed for 1.6 s so that only the step is timed.
// BM_InclinationObserverStep is one direction's EKF step alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "lola/observer/biped_observer.hpp"

namespace lola::observer {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kTicks = 1600;  // one left-right cycle of 0.8 s steps

struct Tick {
  SensorInput sensors;
  pattern::PatternSample plan;
};

std::vector<Tick> stepping_in_place() {
  std::vector<Tick> ticks(kTicks);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < kTicks; ++k) {
    const double t = 1e-3 * k, w = 2.0 * kPi / 1.6;
    pattern::PatternSample& p = ticks[static_cast<std::size_t>(k)].plan;
    p.com_position << 0.001 * k * 0.0, 0.05 * std::sin(w * t), 0.935;
    p.com_velocity << 0.0, 0.05 * w * std::cos(w * t), 0.0;
    p.com_acceleration << 0.0, -0.05 * w * w * std::sin(w * t), 0.0;
    const double phase = std::fmod(t, 1.6) / 0.8;
    const int swing = phase < 1.0 ? 1 : 0;
    const double s = phase < 1.0 ? phase : phase - 1.0;
    for (int f = 0; f < 2; ++f) {
      pattern::FootSample& foot = p.feet[static_cast<std::size_t>(f)];
      foot.position << 0.0, f == 0 ? 0.09 : -0.09, 0.0;
      foot.yaw = 0.05 * t;  // turning slowly: the frame change's rotation runs too
      if (f == swing && s > 0.1 && s < 0.9) {
        const double a = kPi * (s - 0.1) / 0.8;
        foot.position.z() = 0.05 * std::sin(a) * std::sin(a);
        foot.velocity.z() = 0.05 * std::sin(2.0 * a) * kPi / 0.64;
        foot.contact = pattern::Contact::kSwing;
      }
    }
    SensorInput& in = ticks[static_cast<std::size_t>(k)].sensors;
    in.tick = static_cast<uint64_t>(k + 1);
    in.inclination << 0.005 * std::sin(3.0 * t) + 1e-3 * n(rng),
        0.004 * std::cos(2.0 * t) + 1e-3 * n(rng);
    in.inclination_rate << 0.015 * std::cos(3.0 * t) + 1e-3 * n(rng),
        -0.008 * std::sin(2.0 * t) + 1e-3 * n(rng);
    const double weight = 56.8 * 9.81;
    in.sole_force = {swing == 0 && s > 0.1 && s < 0.9 ? -15.7 : weight / 2,
                     swing == 1 && s > 0.1 && s < 0.9 ? -15.7 : weight / 2};
  }
  return ticks;
}

void BM_BipedObserverStep(benchmark::State& state) {
  std::vector<Tick> ticks = stepping_in_place();
  BipedObserver observer{ObserverConfig{}};
  const std::array<Eigen::Vector3d, 2> offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  uint64_t tick = 0;
  std::size_t i = 0;
  double sink = 0.0;
  for (auto _ : state) {
    Tick& t = ticks[i];
    t.sensors.tick = ++tick;
    sink += observer.step(t.sensors, t.plan, offsets).state[0][kPhi];
    if (++i == ticks.size()) i = 0;
  }
  benchmark::DoNotOptimize(sink);
  state.counters["valid"] = observer.estimate().valid ? 1 : 0;
}
BENCHMARK(BM_BipedObserverStep)->Unit(benchmark::kMicrosecond);

void BM_InclinationObserverStep(benchmark::State& state) {
  const std::vector<Tick> ticks = stepping_in_place();
  const ObserverConfig config;
  InclinationObserver observer(config.model.lateral, config.filter);
  std::vector<mpc_stabilizer::ModelInputs> inputs;
  std::vector<Measurement> measurements;
  const std::array<Eigen::Vector3d, 2> offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (const Tick& t : ticks) {
    const mpc_stabilizer::TFrame frame = BipedObserver::frame_of(t.plan);
    inputs.push_back(mpc_stabilizer::model_inputs(t.plan, frame,
                                                  mpc_stabilizer::Direction::kLateral,
                                                  mpc_stabilizer::MassSplit{60.0, 1.6}, offsets));
    Measurement m;
    m.inclination = mpc_stabilizer::direction_inclination(t.sensors.inclination, frame,
                                                          mpc_stabilizer::Direction::kLateral);
    m.rate = mpc_stabilizer::direction_inclination(t.sensors.inclination_rate, frame,
                                                   mpc_stabilizer::Direction::kLateral);
    m.normal_force = t.sensors.sole_force[0] + t.sensors.sole_force[1];
    measurements.push_back(m);
  }
  std::size_t i = 0;
  double sink = 0.0;
  for (auto _ : state) {
    observer.step(measurements[i], inputs[i]);
    sink += observer.state()[kPhi];
    if (++i == inputs.size()) i = 0;
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_InclinationObserverStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lola::observer

BENCHMARK_MAIN();
