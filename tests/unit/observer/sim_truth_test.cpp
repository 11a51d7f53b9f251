// The observer against the simulator's truth: the real physics (RobotSimulation, the
// configured sensor noise: IMU orientation 1e-3 rad, gyro 1e-3 rad/s, FTS 0.5 N + 1 N bias),
// the hal's sensor conversion, the planner, the local stabilizer + IK, in one process and one
// thread as tools/closed_loop runs them (every command answers the sample of the tick
// before), with the config files of the process graph. The robot steps in place and is pushed
// forward, then sideways; the observer is fed what its node gets on the bus (the sensors, the
// plan sampled at the sensor tick; no foot offsets: the local_stabilizer_ik does not publish
// them yet). Checks per direction over each push and its recovery:
//   RMS(phi_hat - phi_true) < RMS(phi_m - phi_true), and the lag of phi_hat behind phi_true
//   (cross-correlation) within 3 ms.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "lola/config/config.hpp"
#include "lola/hal/sensor_conversion.hpp"
#include "lola/local_stabilizer_ik/local_stabilizer_ik.hpp"
#include "lola/local_stabilizer_ik/node_config.hpp"
#include "lola/local_stabilizer_ik/pattern_targets.hpp"
#include "lola/local_stabilizer_ik/touchdown_detector.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/observer/biped_observer.hpp"
#include "lola/observer/node_config.hpp"
#include "lola/observer/robot_parameters.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola/sim/robot_simulation.hpp"
#include "in_process_loop.hpp"
#include "observer_test_support.hpp"

namespace lola::observer {
namespace {

using tools::load_section;
using tools::to_device_sample;
using tools::to_sensor_input;

namespace mpc = lola::mpc_stabilizer;

const std::string kConfig = LOLA_CONFIG_DIR;

struct Trace {
  // Per tick and direction [0 sagittal, 1 lateral], in the estimate's T frame.
  std::vector<double> phi_true[2], phi_m[2], phi_hat[2], d_hat[2];
  std::vector<double> rate_true[2], rate_m[2], rate_hat[2];
  std::vector<double> force_m, force_true;
  int invalid_after_settle = 0;
  bool fallen = false;
  uint64_t ticks = 0;
};

struct PushSpec {
  double start_s, duration_s;
  Eigen::Vector3d force;
};

Trace run(planner::Command::Mode gait, double duration_s, const std::vector<PushSpec>& pushes) {
  const model::Robot robot =
      model::load_robot(LOLA_ROBOT_DIR "/lola.urdf", LOLA_ROBOT_DIR "/lola.yaml");
  sim::SimulationConfig sim_config;
  load_section(kConfig + "/lola_sim.yaml", "physics", sim_config);
  hal::SensorCheckConfig sensor_config;
  load_section(kConfig + "/hal.yaml", "sensors", sensor_config);
  planner::PlannerConfig planner_config;
  load_section(kConfig + "/planner.yaml", "planner", planner_config);
  const YAML::Node planner_root = config::read_yaml_file(kConfig + "/planner.yaml");
  const double lead_s =
      planner_root["replan_lead_s"] ? planner_root["replan_lead_s"].as<double>() : 0.25;
  local_stabilizer_ik::NodeConfig lsik_file;
  config::load_file(kConfig + "/local_stabilizer_ik.yaml", lsik_file);
  const local_stabilizer_ik::LocalStabilizerIkConfig& lsik_config = lsik_file.algorithm;
  NodeConfig observer_config;  // LOLA_OBSERVER_CONFIG=FILE: another file, for tuning
  const char* observer_file = std::getenv("LOLA_OBSERVER_CONFIG");
  config::load_file(observer_file ? std::string(observer_file) : kConfig + "/observer.yaml",
                    observer_config);
  apply(robot_mass_properties(robot), observer_config.algorithm.model);

  sim::RobotSimulation sim(robot, sim_config);
  hal::SensorConverter converter(robot, sensor_config);
  planner::Planner planner(planner_config, planner::nominal_stance(robot));
  local_stabilizer_ik::LocalStabilizerIk controller(robot, lsik_config);
  local_stabilizer_ik::TouchdownDetector touchdowns(robot);
  BipedObserver observer(observer_config.algorithm);
  pattern::PlanFollower plans;
  lola_msgs::msg::WalkingPlan message;
  const auto publish = [&] {
    pattern::to_message(planner.pattern(), message);
    if (plans.offer(message) == pattern::PlanFollower::Offer::kRefused)
      throw std::runtime_error("plan refused: " + plans.problem());
  };
  const uint64_t lead = static_cast<uint64_t>(std::llround(lead_s / pattern::kTickPeriodS));
  for (const PushSpec& p : pushes) {
    sim::Push push;
    push.link = "torso";
    push.force = p.force;
    push.start_tick = static_cast<uint64_t>(std::llround(p.start_s / pattern::kTickPeriodS));
    push.duration_ticks = static_cast<uint64_t>(std::llround(p.duration_s / pattern::kTickPeriodS));
    sim.add_push(push);
  }
  planner.start(0);
  publish();
  planner::Command command;
  command.sequence = 1;
  command.mode = gait;
  if (gait != planner::Command::Mode::kStand &&
      planner.command(command, 1 + lead).result == planner::PlanOutcome::Result::kNewPlan)
    publish();

  const std::array<Eigen::Vector3d, 2> no_offsets{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  hal::DeviceSample device;
  hal::SensorSample sensors;
  local_stabilizer_ik::SensorInput input;
  pattern::PatternSample sample, now;
  local_stabilizer_ik::TaskTargets targets;
  SensorInput observed;
  Trace trace;
  const uint64_t end = static_cast<uint64_t>(std::llround(duration_s / pattern::kTickPeriodS));
  const uint64_t settle = static_cast<uint64_t>(std::llround(0.5 / pattern::kTickPeriodS));
  std::ofstream csv;
  if (const char* out = std::getenv("LOLA_OBSERVER_SIM_CSV")) csv.open(out);
  for (uint64_t k = 0; k < end; ++k) {
    const sim::TruthState truth = sim.truth();  // of tick k, as the readings
    to_device_sample(sim.readings(), k, device);
    const bool converted = converter.convert(device, sensors);
    EXPECT_TRUE(converted) << converter.reason();
    to_sensor_input(sensors, input);
    while (planner.next_extension() &&
           *planner.next_extension() <= static_cast<planner::Tick>(k + lead)) {
      if (planner.replan(*planner.next_extension()).result !=
          planner::PlanOutcome::Result::kNewPlan)
        break;
      publish();
    }
    // The observer, as its node: the sensors of tick k, the plan at tick k.
    plans.advance(k);
    plans.active().evaluate(plans.active().time_of(k), now);
    observed.tick = k;
    observed.inclination = sensors.inclination;
    observed.inclination_rate = sensors.inclination_rate;
    observed.imu_valid = converted;
    for (std::size_t f = 0; f < 2; ++f) {
      observed.sole_force[f] = sensors.sole_wrench[f].force.z();
      observed.sole_force_valid[f] = converted;
    }
    const Estimate& e = observer.step(observed, now, no_offsets);
    if (k >= settle && !e.valid) ++trace.invalid_after_settle;
    for (mpc::Direction d : {mpc::Direction::kSagittal, mpc::Direction::kLateral}) {
      const std::size_t i = static_cast<std::size_t>(mpc::direction_index(d));
      trace.phi_true[i].push_back(mpc::direction_inclination(truth.inclination, e.frame, d));
      trace.phi_m[i].push_back(mpc::direction_inclination(sensors.inclination, e.frame, d));
      trace.phi_hat[i].push_back(e.state[i][kPhi]);
      trace.d_hat[i].push_back(e.state[i][kDisturbance]);
      trace.rate_true[i].push_back(mpc::direction_inclination(truth.inclination_rate, e.frame, d));
      trace.rate_m[i].push_back(mpc::direction_inclination(sensors.inclination_rate, e.frame, d));
      trace.rate_hat[i].push_back(e.state[i][kPhidot]);
    }
    trace.force_m.push_back(observed.sole_force[0] + observed.sole_force[1]);
    trace.force_true.push_back(truth.contact_force[0].z() + truth.contact_force[1].z());
    if (csv.is_open())
      csv << k << ',' << trace.phi_true[0].back() << ',' << trace.phi_m[0].back() << ','
          << trace.phi_hat[0].back() << ',' << trace.phi_true[1].back() << ','
          << trace.phi_m[1].back() << ',' << trace.phi_hat[1].back() << ',' << e.state[0][kZ] << ','
          << e.state[1][kZ] << ',' << e.state[0][kDisturbance] << ',' << e.state[1][kDisturbance]
          << ',' << trace.force_m.back() << ',' << trace.force_true.back() << ','
          << observer.direction(mpc::Direction::kSagittal).innovation()[2] << ','
          << (e.valid ? 1 : 0) << '\n';

    // The controller, as lola_closed_loop: the plan at tick k + 1 answers the sample of tick k.
    plans.advance(k + 1);
    const pattern::WalkingPattern& plan = plans.active();
    plan.evaluate(plan.time_of(k + 1), sample);
    local_stabilizer_ik::to_task_targets(sample, targets);
    if (k == 0) {
      controller.resynchronize(input, targets);
      touchdowns.reset(targets);
    }
    const local_stabilizer_ik::JointSetpoint& setpoint = controller.step(targets, input);
    if (touchdowns.update(sample, plan, controller.executed_targets(), input, k + 1)) {
      const local_stabilizer_ik::TouchdownEvent& td = touchdowns.last();
      planner::Touchdown t;
      t.step_index = td.step_index;
      t.side = td.side == 0 ? pattern::Foot::kLeft : pattern::Foot::kRight;
      t.pose = {td.position.x(), td.position.y(), td.yaw};
      if (planner.touchdown(t, td.tick + lead).result == planner::PlanOutcome::Result::kNewPlan)
        publish();
    }
    sim.set_targets(sim::DriveMode::kPosition, setpoint.position, setpoint.velocity);
    sim.step();
    trace.ticks = k + 1;
    if (sim.truth().fallen) {
      trace.fallen = true;
      break;
    }
  }
  return trace;
}

struct Figures {
  double rms_hat, rms_m, lag_ms, peak, rate_rms_hat, rate_rms_m, rate_lag_ms;
};

Figures figures(const Trace& t, int direction, double from_s, double to_s) {
  const std::size_t i = static_cast<std::size_t>(direction);
  const std::size_t a = static_cast<std::size_t>(from_s * 1000),
                    b = static_cast<std::size_t>(to_s * 1000);
  Figures f;
  f.rms_hat = test::rms(t.phi_hat[i], t.phi_true[i], a, b);
  f.rms_m = test::rms(t.phi_m[i], t.phi_true[i], a, b);
  f.lag_ms = test::lag_samples(t.phi_hat[i], t.phi_true[i], a, b, 20);
  f.rate_rms_hat = test::rms(t.rate_hat[i], t.rate_true[i], a, b);
  f.rate_rms_m = test::rms(t.rate_m[i], t.rate_true[i], a, b);
  f.rate_lag_ms = test::lag_samples(t.rate_hat[i], t.rate_true[i], a, b, 20);
  f.peak = 0.0;
  for (std::size_t k = a; k < b; ++k)
    f.peak = std::max(f.peak, std::abs(t.phi_true[i][k]));
  return f;
}

TEST(ObserverOnTheSimulator, PushesWhileSteppingInPlace) {
  // Forward at 3.0 s (6 N s), to the left at 5.2 s (3 N s), at the torso.
  const Trace t = run(planner::Command::Mode::kStepInPlace, 7.0,
                      {{3.0, 0.1, {60.0, 0.0, 0.0}}, {5.2, 0.1, {0.0, 30.0, 0.0}}});
  ASSERT_FALSE(t.fallen) << "fell at tick " << t.ticks;
  EXPECT_EQ(t.invalid_after_settle, 0);
  const char* names[2] = {"sagittal", "lateral"};
  const double windows[2][2] = {{2.9, 3.7}, {5.1, 5.9}};
  for (int d = 0; d < 2; ++d) {
    const Figures push = figures(t, d, windows[d][0], windows[d][1]);
    const Figures all = figures(t, d, 1.0, 7.0);
    std::printf(
        "%s push [%.1f, %.1f] s: peak |phi| %.4f rad; rms(phi_hat - phi) %.2e rad, rms(phi_m - "
        "phi) %.2e rad "
        "(ratio %.2f); lag %.2f ms\n",
        names[d], windows[d][0], windows[d][1], push.peak, push.rms_hat, push.rms_m,
        push.rms_hat / push.rms_m, push.lag_ms);
    std::printf(
        "%s push: rms(phidot_hat - phidot) %.2e rad/s, rms(phidot_m - phidot) %.2e rad/s; lag %.2f "
        "ms\n",
        names[d], push.rate_rms_hat, push.rate_rms_m, push.rate_lag_ms);
    std::printf("%s 1-7 s: rms(phi_hat - phi) %.2e, rms(phi_m - phi) %.2e rad; lag %.2f ms\n",
                names[d], all.rms_hat, all.rms_m, all.lag_ms);
    EXPECT_GT(push.peak, 0.003) << names[d] << ": the push must be visible";
    EXPECT_LT(push.rms_hat, push.rms_m) << names[d];
    EXPECT_LT(std::abs(push.lag_ms), 3.0) << names[d];
    EXPECT_LT(all.rms_hat, all.rms_m) << names[d];
  }
}

// config/scenarios/push_standing.yaml's push (6 N s forward at the torso), standing, then one
// to the left.
TEST(ObserverOnTheSimulator, PushesWhileStanding) {
  const Trace t = run(planner::Command::Mode::kStand, 4.0,
                      {{1.0, 0.1, {60.0, 0.0, 0.0}}, {2.5, 0.1, {0.0, 40.0, 0.0}}});
  ASSERT_FALSE(t.fallen) << "fell at tick " << t.ticks;
  EXPECT_EQ(t.invalid_after_settle, 0);
  const char* names[2] = {"sagittal", "lateral"};
  const double windows[2][2] = {{0.9, 1.7}, {2.4, 3.2}};
  for (int d = 0; d < 2; ++d) {
    const Figures push = figures(t, d, windows[d][0], windows[d][1]);
    std::printf(
        "standing, %s push [%.1f, %.1f] s: peak |phi| %.4f rad; rms(phi_hat - phi) %.2e rad, "
        "rms(phi_m - phi) %.2e rad; lag %.2f ms\n",
        names[d], windows[d][0], windows[d][1], push.peak, push.rms_hat, push.rms_m, push.lag_ms);
    EXPECT_GT(push.peak, 0.003) << names[d];
    EXPECT_LT(push.rms_hat, push.rms_m) << names[d];
    EXPECT_LT(std::abs(push.lag_ms), 3.0) << names[d];
  }
}

}  // namespace
}  // namespace lola::observer
