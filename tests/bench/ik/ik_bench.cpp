// Per-tick cost of lola_wbik on the 24-joint LOLA model. BM_LocalStabilizerIkTick is the
// node's 1 kHz call (blend, local stabilization, whole-body IK) on a stepping-in-place
// pattern; its counters give the per-tick distribution (p50, p99, max in microseconds),
// the figure with the target (median <= 100 us). The others time its parts and the
// IK's slow path (damped and clamped).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "ik_test_support.hpp"
#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"

namespace lola::local_stabilizer_ik {
namespace {

constexpr double kTick = 0.001;  // [s]
constexpr double kPi = 3.14159265358979323846;
constexpr double kStepTime = 0.8;     // [s], one step; a left-right cycle is two
constexpr double kSway = 0.05;        // lateral CoM amplitude [m]
constexpr double kStepHeight = 0.04;  // swing foot lift [m]

/// A smooth stepping-in-place pattern (not a planner's, but the same kind of motion): the CoM
/// sways over the stance foot while the other foot lifts, alternately.
void stepping_in_place(const TaskTargets& standing, double t, TaskTargets& targets) {
  targets = standing;
  const double w = 2.0 * kPi / (2.0 * kStepTime);
  targets.com_position.y() += kSway * std::sin(w * t);
  targets.com_velocity.y() = kSway * w * std::cos(w * t);
  targets.com_acceleration.y() = -kSway * w * w * std::sin(w * t);
  // The CoM over the left foot during the first half cycle: the right foot swings then.
  const double phase = std::fmod(t, 2.0 * kStepTime) / kStepTime;  // [0, 2)
  const model::Side swing = phase < 1.0 ? model::kRight : model::kLeft;
  const double s = phase < 1.0 ? phase : phase - 1.0;
  const double lift = std::sin(kPi * s);
  targets.feet[swing].position.z() += kStepHeight * lift * lift;
  targets.feet[swing].linear_velocity.z() =
      kStepHeight * 2.0 * lift * std::cos(kPi * s) * kPi / kStepTime;
  targets.contact[swing] = lift * lift < 1e-3;
}

/// Sensors of a robot following the pattern, with a small inclination error.
void sensors_at(const model::Robot& robot, const TaskTargets& targets, double t,
                SensorInput& sensors) {
  sensors.inclination = Eigen::Vector2d(0.01 * std::sin(3.0 * t), 0.015 * std::cos(2.0 * t));
  sensors.inclination_rate = Eigen::Vector2d(0.03 * std::cos(3.0 * t), -0.03 * std::sin(2.0 * t));
  sensors.inclination_valid = true;
  const double weight = robot.model.total_mass() * 9.81;
  const int stance = targets.contact[model::kLeft] + targets.contact[model::kRight];
  for (model::Side side : model::kSides) {
    sensors.contact[side] = targets.contact[side];
    sensors.sole_wrench_valid[side] = true;
    const double f = targets.contact[side] ? weight / stance : 0.0;
    sensors.sole_wrench[side].force = Eigen::Vector3d(0.0, 0.0, f);
    sensors.sole_wrench[side].torque = Eigen::Vector3d(0.002 * f, -0.003 * f, 0.0);
  }
}

struct Fixture {
  const model::Robot& robot = testing::lola_robot();
  TaskTargets standing = testing::targets_of(robot, testing::nominal_stance(robot),
                                             robot.description.nominal_posture());
  TaskTargets targets = standing;
  SensorInput sensors;
  Fixture() { sensors.joint_position = robot.description.nominal_posture(); }
};

void BM_LocalStabilizerIkTick(benchmark::State& state) {
  Fixture f;
  LocalStabilizerIk controller(f.robot, LocalStabilizerIkConfig{});
  controller.resynchronize(f.sensors, f.standing);
  std::vector<double> tick_us;
  tick_us.reserve(1 << 20);
  long k = 0;
  for (auto _ : state) {
    const double t = kTick * static_cast<double>(k++);
    stepping_in_place(f.standing, t, f.targets);
    sensors_at(f.robot, f.targets, t, f.sensors);
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(controller.step(f.targets, f.sensors).position.data());
    const auto stop = std::chrono::steady_clock::now();
    if (tick_us.size() < tick_us.capacity())
      tick_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
  }
  std::sort(tick_us.begin(), tick_us.end());
  auto at = [&](double fraction) {
    return tick_us[static_cast<std::size_t>(fraction * static_cast<double>(tick_us.size() - 1))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = tick_us.back();
}
BENCHMARK(BM_LocalStabilizerIkTick)->Unit(benchmark::kMicrosecond);

void BM_WholeBodyIkStep(benchmark::State& state) {
  Fixture f;
  WholeBodyIk ik(f.robot, WholeBodyIkConfig{}, kTick);
  long k = 0;
  for (auto _ : state) {
    stepping_in_place(f.standing, kTick * static_cast<double>(k++), f.targets);
    benchmark::DoNotOptimize(ik.step(f.targets).position.data());
  }
}
BENCHMARK(BM_WholeBodyIkStep)->Unit(benchmark::kMicrosecond);

// The slow path: a stretched, clamped knee (damping active, so the eigen-decomposition
// instead of the Cholesky factorization, and a clamping round).
void BM_WholeBodyIkStepStretchedKnee(benchmark::State& state) {
  Fixture f;
  WholeBodyIk ik(f.robot, WholeBodyIkConfig{}, kTick);
  f.targets.feet[model::kRight].position.z() -= 0.12;
  f.targets.com_position.z() -= 0.06;
  for (int k = 0; k < 3000; ++k)
    ik.step(f.targets);  // settle on the stretched leg
  for (auto _ : state)
    benchmark::DoNotOptimize(ik.step(f.targets).position.data());
  state.counters["held"] = ik.tick_report().solver.held_columns;
  state.counters["damping"] = ik.tick_report().solver.max_damping;
}
BENCHMARK(BM_WholeBodyIkStepStretchedKnee)->Unit(benchmark::kMicrosecond);

void BM_LocalStabilizerStep(benchmark::State& state) {
  Fixture f;
  LocalStabilizer stabilizer(f.robot, LocalStabilizerConfig{}, kTick);
  long k = 0;
  for (auto _ : state) {
    const double t = kTick * static_cast<double>(k++);
    stepping_in_place(f.standing, t, f.targets);
    sensors_at(f.robot, f.targets, t, f.sensors);
    benchmark::DoNotOptimize(stabilizer.step(f.targets, f.sensors, true).fade);
  }
}
BENCHMARK(BM_LocalStabilizerStep)->Unit(benchmark::kMicrosecond);

void BM_TaskKinematicsEvaluate(benchmark::State& state) {
  Fixture f;
  TaskKinematics kinematics(f.robot);
  const Eigen::Isometry3d base = testing::nominal_stance(f.robot);
  for (auto _ : state) {
    kinematics.evaluate(base, f.sensors.joint_position);
    benchmark::DoNotOptimize(kinematics.jacobian().data());
  }
}
BENCHMARK(BM_TaskKinematicsEvaluate)->Unit(benchmark::kMicrosecond);

void BM_DampedLeastSquaresSolve(benchmark::State& state) {
  Fixture f;
  TaskKinematics kinematics(f.robot);
  kinematics.evaluate(testing::nominal_stance(f.robot), f.sensors.joint_position);
  const int columns = f.robot.model.velocity_count();
  BoundedDampedLeastSquares solver(columns, DampingConfig{});
  const TaskVector rhs = TaskVector::Constant(0.01);
  const Eigen::VectorXd z = Eigen::VectorXd::Constant(columns, 0.1);
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(columns, -1e9);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(columns, 1e9);
  Eigen::VectorXd step(columns);
  for (auto _ : state) {
    solver.solve(kinematics.jacobian(), rhs, z, lower, upper, step);
    benchmark::DoNotOptimize(step.data());
  }
}
BENCHMARK(BM_DampedLeastSquaresSolve)->Unit(benchmark::kMicrosecond);

void BM_PositionSolveFromNominal(benchmark::State& state) {
  Fixture f;
  std::mt19937_64 random(42);
  const TaskTargets target =
      testing::targets_of(f.robot, testing::nominal_stance(f.robot),
                          testing::random_posture(f.robot, random, 0.25, 0.05));
  WholeBodyIk ik(f.robot, WholeBodyIkConfig{}, kTick);
  const Eigen::Isometry3d base = ik.base_pose();
  for (auto _ : state) {
    ik.reset(base, f.robot.description.nominal_posture());
    benchmark::DoNotOptimize(ik.solve(target, 10, 1e-6).iterations);
  }
}
BENCHMARK(BM_PositionSolveFromNominal)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace lola::local_stabilizer_ik

BENCHMARK_MAIN();
