// lola_closed_loop: the walking controllers and the simulated robot in one process, one
// thread, without the bus: planner -> plan (through the WalkingPlan message translators and
// PlanFollower, as on the bus) -> local_stabilizer_ik -> RobotSimulation -> SensorConverter
// (the hal's) -> local_stabilizer_ik, tick by tick, with the same config files as the
// process graph. It is the graph's control loop with its latencies removed (every command
// answers the sample of the tick before, as in lockstep), for tuning the controllers in
// seconds and as a fast deterministic regression check; `deploy/compose run` remains the
// system (processes, bus, health, faults).
//
//   lola_closed_loop --scenario config/scenarios/step_in_place.yaml [--out log.csv]
//
// The scenario's stabilizer.mode runs the predictive stabilizer (lola_mpc) every 20 ms, its
// result applied from tick + L through the local_stabilizer_ik's StabilizerModification, as
// the graph does. The observer (lola_observer) runs as its node does: its estimate is the
// inclination both controllers use and gives the MPC z, zdot and d, as in the graph.
// --no-observer leaves it out: both controllers use the hal's phi_m and the MPC starts from
// its model's static z (the identification's runs: the robot with its local stabilization
// on the sensor itself, whatever estimator runs on it; before the observer was the default,
// every closed-loop run).
// --identify F / --validate: the MPC's prediction model against this run's physics
// (model_identification.hpp); --u-probes adds known CoM accelerations to check its input
// response.
//
// LOLA_CL_DEBUG=1 prints each touchdown (odometry, commanded, true) on stderr;
// LOLA_CL_MPC=1 each solve, LOLA_CL_MPC_PRED=1 also its predictions.
// Prints one JSON object of metrics; the CSV has one row per tick (truth, plan, executed,
// local stabilizer). Exit code 0 iff the scenario's success criteria hold, 4 if not.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "lola/bus/command_line.hpp"
#include "lola/config/config.hpp"
#include "lola/hal/sensor_conversion.hpp"
#include "lola/local_stabilizer_ik/node_config.hpp"
#include "lola/local_stabilizer_ik/pattern_targets.hpp"
#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"
#include "lola/local_stabilizer_ik/touchdown_detector.hpp"
#include "lola/model/inclination.hpp"
#include "lola/model/robot_description.hpp"
#include "lola/mpc_stabilizer/node_config.hpp"
#include "lola/mpc_stabilizer/predictive_stabilizer.hpp"
#include "lola/observer/node_config.hpp"
#include "lola/observer/robot_parameters.hpp"
#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "lola/planner/planner.hpp"
#include "lola/planner/robot_stance.hpp"
#include "lola/sim/robot_simulation.hpp"
#include "in_process_loop.hpp"
#include "model_identification.hpp"
#include "planned_touchdowns.hpp"
#include "scenario_config.hpp"
#include "scenario_metrics.hpp"

namespace {

using lola::tools::load_section;
using lola::tools::to_device_sample;
using lola::tools::to_sensor_input;

using namespace lola;

struct Files {
  std::string scenario;
  std::string out;
  std::string urdf = LOLA_SOURCE_DIR "/config/robot/lola.urdf";
  std::string robot = LOLA_SOURCE_DIR "/config/robot/lola.yaml";
  std::string sim = LOLA_SOURCE_DIR "/config/lola_sim.yaml";
  std::string hal = LOLA_SOURCE_DIR "/config/hal.yaml";
  std::string planner = LOLA_SOURCE_DIR "/config/planner.yaml";
  std::string lsik = LOLA_SOURCE_DIR "/config/local_stabilizer_ik.yaml";
  std::string mpc = LOLA_SOURCE_DIR "/config/mpc_stabilizer.yaml";
  std::string observer_config = LOLA_SOURCE_DIR "/config/observer.yaml";
  bool observer_flag = false;  // --observer given (the default, kept for explicit commands)
  bool no_observer = false;    // --no-observer: phi_m for both controllers, else the observer's
                               // estimate as in the graph
  std::string identify;  // fit the prediction model, write the mpc config here
  bool validate = false;   // check the prediction against the truth after each push
  std::string u_probes;    // "T:UX:UY:D;...": known CoM acceleration modifications (identification)
};

// The predictive stabilizer's result as the local_stabilizer_ik receives it.
void to_command(const mpc_stabilizer::StabilizerResult& r, local_stabilizer_ik::StabilizerCommand& c) {
  c.tick = r.tick;
  c.apply_tick = r.apply_tick;
  c.plan_revision = r.plan_revision;
  c.step_index = r.step_index;
  c.mode = static_cast<local_stabilizer_ik::StabilizerMode>(r.mode);
  c.frame_yaw = r.frame_yaw;
  c.step_offset = r.step_offset;
  c.foot_rotation = r.foot_rotation;
  c.foot_height = r.foot_height;
  c.u_step_s = r.u_step_s;
  const bool with_u = r.mode == mpc_stabilizer::StabilizerMode::kMpc;
  c.u_x_count = with_u ? static_cast<int>(r.u[0].size()) : 0;
  c.u_y_count = with_u ? static_cast<int>(r.u[1].size()) : 0;
  for (int i = 0; i < c.u_x_count; ++i) c.u_x[static_cast<std::size_t>(i)] = r.u[0][static_cast<std::size_t>(i)];
  for (int i = 0; i < c.u_y_count; ++i) c.u_y[static_cast<std::size_t>(i)] = r.u[1][static_cast<std::size_t>(i)];
}

planner::Command::Mode gait_mode(const std::string& m) {
  if (m == "step_in_place") return planner::Command::Mode::kStepInPlace;
  if (m == "walk") return planner::Command::Mode::kWalk;
  if (m == "footsteps") return planner::Command::Mode::kFootsteps;
  return planner::Command::Mode::kStand;
}

planner::Command gait_command(const scenario::ScenarioConfig& s) {
  planner::Command c;
  c.sequence = 1;
  const std::string& m = s.gait.mode;
  c.mode = gait_mode(m);
  if (m == "walk") c.velocity = {s.gait.velocity[0], s.gait.velocity[1], s.gait.velocity[2]};
  if (m == "footsteps") {
    for (const auto& f : s.gait.footsteps) {
      planner::FootstepRequest r;
      r.side = f.side == "left" ? pattern::Foot::kLeft : pattern::Foot::kRight;
      r.target = {{f.position[0], f.position[1], f.yaw}, f.position[2]};
      c.footsteps.push_back(r);
    }
  }
  return c;
}

int run(const Files& files) {
  scenario::ScenarioConfig scenario;
  config::load_file(files.scenario, scenario);
  const model::Robot robot = model::load_robot(files.urdf, files.robot);

  sim::SimulationConfig sim_config;
  load_section(files.sim, "physics", sim_config);
  sim_config.seed = scenario.seed;
  sim_config.terrain.type = scenario.terrain.kind;
  sim_config.terrain.step_distance = scenario.terrain.step_distance_m;
  sim_config.terrain.step_height = scenario.terrain.step_height_m;
  sim_config.terrain.soft_begin = scenario.terrain.soft_begin_m;
  sim_config.terrain.soft_end = scenario.terrain.soft_end_m;
  sim_config.terrain.soft_stiffness_scale = scenario.terrain.soft_stiffness_scale;
  hal::SensorCheckConfig sensor_config;
  load_section(files.hal, "sensors", sensor_config);
  planner::PlannerConfig planner_config;
  load_section(files.planner, "planner", planner_config);
  const YAML::Node planner_root = config::read_yaml_file(files.planner);
  const double lead_s = planner_root["replan_lead_s"] ? planner_root["replan_lead_s"].as<double>() : 0.25;
  planner_config.timing.step_time_s = scenario.gait.step_time_s;
  local_stabilizer_ik::NodeConfig lsik_config;
  config::load_file(files.lsik, lsik_config);

  // The predictive stabilizer (mode from the scenario), every period_ticks, its result applied
  // from tick + L through the local_stabilizer_ik's StabilizerModification.
  mpc_stabilizer::NodeConfig mpc_config;
  config::load_file(files.mpc, mpc_config);
  const std::string file_mode = mpc_config.algorithm.mode;
  mpc_config.algorithm.mode = scenario.stabilizer.mode;
  mpc_config.algorithm.horizon_s = scenario.stabilizer.horizon_s;
  mpc_stabilizer::PredictiveStabilizer predictive(
      mpc_config.algorithm, mpc_stabilizer::mass_split(robot, mpc_config.foot_mass_link));
  local_stabilizer_ik::StabilizerModification modification(lsik_config.modification, robot);
  const bool stabilizing = scenario.stabilizer.mode != "off";
  mpc_stabilizer::StabilizerInput mpc_input;
  local_stabilizer_ik::StabilizerCommand mpc_command;

  // The observer (unless --no-observer) as its node runs it (components/observer/src/node.cpp):
  // each sample with the plan at its tick and the executed foot offsets of the tick before; its
  // valid estimate replaces phi_m for the local stabilizer and starts the MPC (z, zdot, d).
  std::optional<observer::BipedObserver> observer;
  if (!files.no_observer) {
    observer::NodeConfig observer_config;
    config::load_file(files.observer_config, observer_config);
    if (observer_config.algorithm.mass_properties_from_robot)
      observer::apply(observer::robot_mass_properties(robot), observer_config.algorithm.model);
    observer.emplace(observer_config.algorithm);
  }
  observer::SensorInput observer_input;
  pattern::PatternSample observer_sample;
  // The executed foot offsets of the command tick before (the observer's input for sample k).
  std::array<Eigen::Vector3d, 2> offsets_before{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  const observer::Estimate* estimate = nullptr;  // this tick's, if valid
  double solve_ms_max = 0.0, solve_ms_sum = 0.0;
  int solves = 0;

  // Prediction windows after each push (--identify, --validate): every 50 ms from the end of
  // the push for 0.3 s, each one horizon long.
  tools::ModelIdentification identification;
  std::vector<uint64_t> window_ticks;
  std::vector<Eigen::Vector2d> window_push;  // the push's horizontal force, world
  if (!files.identify.empty() || files.validate) {
    for (const auto& p : scenario.pushes)
      for (int i = 0; i <= 6; ++i) {
        window_ticks.push_back(static_cast<uint64_t>(std::llround((p.start_s + p.duration_s) / pattern::kTickPeriodS)) + 50u * i);
        window_push.emplace_back(p.force_N[0], p.force_N[1]);
      }
    // Undisturbed stepping before the first push, every 0.2 s from 2 s on: the model must
    // also keep the robot upright on the plan alone (no push: both directions scored).
    const double first_push = scenario.pushes.empty() ? scenario.duration_s : scenario.pushes.front().start_s;
    for (double t = 2.0; t + mpc_config.algorithm.horizon_s + 0.1 < first_push; t += 0.2) {
      window_ticks.push_back(static_cast<uint64_t>(std::llround(t / pattern::kTickPeriodS)));
      window_push.emplace_back(0.0, 0.0);
    }
    std::vector<std::size_t> order(window_ticks.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return window_ticks[a] < window_ticks[b]; });
    std::vector<uint64_t> ticks_sorted;
    std::vector<Eigen::Vector2d> push_sorted;
    for (std::size_t i : order) {
      ticks_sorted.push_back(window_ticks[i]);
      push_sorted.push_back(window_push[i]);
    }
    window_ticks = ticks_sorted;
    window_push = push_sorted;
  }
  std::size_t next_window = 0;
  struct Probe {
    uint64_t tick;
    Eigen::Vector2d u;
    double duration_s;
  };
  std::vector<Probe> probes;
  for (std::size_t at = 0; at < files.u_probes.size();) {
    const std::size_t end = std::min(files.u_probes.find(';', at), files.u_probes.size());
    double t = 0, ux = 0, uy = 0, d = 0;
    if (std::sscanf(files.u_probes.substr(at, end - at).c_str(), "%lf:%lf:%lf:%lf", &t, &ux, &uy, &d) != 4 || d <= 0.0 || t <= 0.0)
      throw std::invalid_argument("--u-probes: '" + files.u_probes.substr(at, end - at) + "' is not T_S:UX:UY:DURATION_S");
    const auto tick = static_cast<uint64_t>(std::llround(t / pattern::kTickPeriodS));
    if ((tick - 4) % 20 != 0)
      throw std::invalid_argument("--u-probes: " + std::to_string(t) + " s is not on the 20 ms grid of apply ticks (k + 4, k divisible by 20)");
    probes.push_back({tick, {ux, uy}, d});
    at = end + 1;
  }
  std::sort(probes.begin(), probes.end(), [](const Probe& a, const Probe& b) { return a.tick < b.tick; });
  std::size_t next_probe = 0;
  Eigen::Vector2d bump_u = Eigen::Vector2d::Zero();
  double bump_duration = 0.0;

  sim::RobotSimulation sim(robot, sim_config);
  hal::SensorConverter converter(robot, sensor_config);
  planner::Planner planner(planner_config, planner::nominal_stance(robot));
  local_stabilizer_ik::LocalStabilizerIk controller(robot, lsik_config.algorithm);
  pattern::PlanFollower plans;
  local_stabilizer_ik::TouchdownDetector touchdowns(robot);
  lola_msgs::msg::WalkingPlan message;
  const auto publish = [&] {
    pattern::to_message(planner.pattern(), message);
    if (plans.offer(message) == pattern::PlanFollower::Offer::kRefused)
      throw std::runtime_error("plan refused: " + plans.problem());
  };

  const uint64_t lead = static_cast<uint64_t>(std::llround(lead_s / pattern::kTickPeriodS));
  const uint64_t end = static_cast<uint64_t>(std::llround(scenario.duration_s / pattern::kTickPeriodS));
  for (const auto& p : scenario.pushes) {
    sim::Push push;
    push.link = p.link;
    push.point = {p.offset_m[0], p.offset_m[1], p.offset_m[2]};
    push.force = {p.force_N[0], p.force_N[1], p.force_N[2]};
    push.start_tick = static_cast<uint64_t>(std::llround(p.start_s / pattern::kTickPeriodS));
    push.duration_ticks = static_cast<uint64_t>(std::llround(p.duration_s / pattern::kTickPeriodS));
    sim.add_push(push);
  }
  planner.start(0);
  publish();
  const planner::Command command = gait_command(scenario);
  const planner::PlanOutcome answered = planner.command(command, 1 + lead);  // as lola_scenario stamps it
  if (answered.result == planner::PlanOutcome::Result::kRejected)
    throw std::runtime_error("the planner rejected the gait: " + answered.reason);
  if (answered.result == planner::PlanOutcome::Result::kNewPlan) publish();

  std::ofstream csv;
  if (!files.out.empty()) {
    csv.open(files.out);
    if (!csv) throw std::runtime_error("cannot write " + files.out);
    csv << "tick,phi_x,phi_y,true_phi_x,true_phi_y,com_x,com_y,com_z,plan_com_x,plan_com_y,"
           "exec_com_x,exec_com_y,left_x,left_y,left_z,right_x,right_y,right_z,plan_left_z,"
           "plan_right_z,fz_l,fz_r,tau_l_x,tau_l_y,tau_r_x,tau_r_y,dT_x,dT_y,cop_d_x,cop_d_y,"
           "rot_l_x,rot_l_y,rot_r_x,rot_r_y,height,fallen,zmp_x,zmp_y,cop_x,cop_y,place_l_x,place_l_y,place_l_z,place_r_x,place_r_y,place_r_z,"
           "exec_left_x,exec_left_y,exec_left_z,exec_right_x,exec_right_y,exec_right_z,"
           "est_z_sag,est_z_lat,est_zd_sag,est_zd_lat,est_d_sag,est_d_lat\n";
  }
  hal::DeviceSample device;
  hal::SensorSample sensors;
  local_stabilizer_ik::SensorInput input;
  pattern::PatternSample sample;
  local_stabilizer_ik::TaskTargets targets;
  scenario::ScenarioMetrics metrics(scenario, pattern::kTickPeriodS);
  scenario::PlannedTouchdowns planned_touchdowns;
  scenario::StepPlacement step_placement;
  std::size_t next_change = 0;
  std::optional<double> fall_time;
  uint64_t reanchors = 0, rejected = 0;
  char line[1024];
  for (uint64_t k = 0; k < end; ++k) {
    to_device_sample(sim.readings(), k, device);
    // A rejected sample is not forwarded (as the hal): the controller answers the last good one.
    estimate = nullptr;
    if (converter.convert(device, sensors)) {
      to_sensor_input(sensors, input);
      if (observer && plans.has_plan()) {
        observer_input.tick = k;
        observer_input.inclination = sensors.inclination;
        observer_input.inclination_rate = sensors.inclination_rate;
        for (std::size_t f = 0; f < 2; ++f)
          observer_input.sole_force[f] = sensors.sole_wrench[f].force.z();
        const pattern::WalkingPattern& now = plans.active();
        now.evaluate(now.time_of(k), observer_sample);
        // offsets_before: command tick k - 1's, as the node takes the newest before the sample.
        const observer::Estimate& e =
            observer->step(observer_input, observer_sample, offsets_before);
        const Eigen::Vector2d phi =
            model::inclination_of_lean(e.state[0][1], e.state[1][1], e.frame.yaw);
        const Eigen::Vector2d rate =
            model::inclination_of_lean(e.state[0][3], e.state[1][3], e.frame.yaw);
        if (e.valid && phi.allFinite() && rate.allFinite() && e.state[0].allFinite() &&
            e.state[1].allFinite()) {
          input.inclination = phi;
          input.inclination_rate = rate;
          estimate = &e;
        }
      }
    } else {
      ++rejected;
      if (rejected == 1) std::fprintf(stderr, "tick %llu: the hal rejects the sample: %s\n",
                                      static_cast<unsigned long long>(k), converter.reason());
    }
    for (std::size_t f = 0; f < 2; ++f)
      offsets_before[f] = modification.foot_offset(static_cast<int>(f)).position;
    while (planner.next_extension() && *planner.next_extension() <= static_cast<planner::Tick>(k + lead)) {
      if (planner.replan(*planner.next_extension()).result != planner::PlanOutcome::Result::kNewPlan) break;
      publish();
    }
    plans.advance(k + 1);
    const pattern::WalkingPattern& plan = plans.active();
    plan.evaluate(plan.time_of(k + 1), sample);
    if (stabilizing && k % static_cast<uint64_t>(mpc_config.period_ticks) == 0 && k > 0) {
      mpc_input.tick = k;
      mpc_input.inclination = input.inclination;
      mpc_input.inclination_rate = input.inclination_rate;
      mpc_input.z = {NAN, NAN};
      mpc_input.zd = {0.0, 0.0};
      mpc_input.disturbance.setZero();
      if (estimate && mpc_config.estimate_states == "all") {
        mpc_input.z = {estimate->state[0][0], estimate->state[1][0]};
        mpc_input.zd = {estimate->state[0][2], estimate->state[1][2]};
        mpc_input.disturbance = model::inclination_of_lean(
            estimate->state[0][4], estimate->state[1][4], estimate->frame.yaw);
      }
      mpc_input.com_offset = modification.com_offset();
      mpc_input.com_velocity_offset = modification.com_velocity_offset();
      for (int f = 0; f < 2; ++f) mpc_input.foot_offsets[static_cast<std::size_t>(f)] = modification.foot_offset(f).position;
      pattern::PlanFollower at_apply = plans;  // the plan in force at the apply tick
      at_apply.advance(k + static_cast<uint64_t>(mpc_config.algorithm.apply_delay_ticks));
      const auto begin = std::chrono::steady_clock::now();
      const mpc_stabilizer::StabilizerResult& r = predictive.solve(mpc_input, at_apply.active());
      const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
      solve_ms_max = std::max(solve_ms_max, ms);
      solve_ms_sum += ms;
      ++solves;
      to_command(r, mpc_command);
      if (modification.offer(mpc_command) == local_stabilizer_ik::StabilizerModification::Offer::kRejected)
        std::fprintf(stderr, "tick %llu: stabilizer command refused: %s\n", static_cast<unsigned long long>(k), modification.problem());
      if (std::getenv("LOLA_CL_MPC"))
        std::fprintf(stderr, "mpc %llu: phi %.4f %.4f dL %.4f %.4f u0 %.3f %.3f cost %.3g->%.3g %.3g->%.3g it %d %d com %.4f %.4f\n",
                     static_cast<unsigned long long>(k), input.inclination.x(), input.inclination.y(), r.step_offset.x(), r.step_offset.y(),
                     r.u[0][0], r.u[1][0], r.stats[0].initial_cost, r.stats[0].final_cost, r.stats[1].initial_cost, r.stats[1].final_cost,
                     r.stats[0].iterations, r.stats[1].iterations, modification.com_offset().x(), modification.com_offset().y());
      if (std::getenv("LOLA_CL_MPC_PRED")) {
        for (int d = 0; d < 2; ++d) {
          const auto& pr = predictive.prediction(d == 0 ? mpc_stabilizer::Direction::kSagittal : mpc_stabilizer::Direction::kLateral);
          const auto& hz = predictive.horizon(d == 0 ? mpc_stabilizer::Direction::kSagittal : mpc_stabilizer::Direction::kLateral);
          std::fprintf(stderr, "  pred %d foot %d td %d:", d, hz.modified_foot, hz.touchdown_step);
          for (std::size_t i = 0; i < pr.size(); i += 30)
            std::fprintf(stderr, " [z %.4f phi %.4f dx %.3f | b %.3f f0 %.3f/%.3f f1 %.3f/%.3f]", pr[i][0], pr[i][1], pr[i][4], hz.motion[i].body.x,
                         hz.motion[i].feet[0].x, hz.motion[i].feet[0].zeta, hz.motion[i].feet[1].x, hz.motion[i].feet[1].zeta);
          std::fprintf(stderr, "\n");
        }
      }
    }
    // --u-probes: a CoM acceleration modification of known size (T frame) from a tick on,
    // through the local_stabilizer_ik's modification, with a prediction window at it: the
    // model's response to u against the simulator's. Commands go every 20 ms from the start
    // (u = 0 outside the probes), as the mpc_stabilizer sends them, so the modification is
    // faded in and stays fresh.
    if (!probes.empty() && !stabilizing && k % 20 == 0) {
      local_stabilizer_ik::StabilizerCommand c;
      c.tick = k;
      c.apply_tick = k + 4;
      c.plan_revision = plan.revision;
      c.mode = local_stabilizer_ik::StabilizerMode::kMpc;
      c.u_step_s = 0.003;
      c.u_x_count = c.u_y_count = 300;
      for (int i = 0; i < 300; ++i) {
        const auto t = static_cast<double>(c.apply_tick) * pattern::kTickPeriodS + i * c.u_step_s;
        Eigen::Vector2d u = Eigen::Vector2d::Zero();
        for (const Probe& pr : probes) {
          const double begin = static_cast<double>(pr.tick) * pattern::kTickPeriodS;
          if (t >= begin && t < begin + pr.duration_s) u += pr.u;
        }
        c.u_x[static_cast<std::size_t>(i)] = u.x();
        c.u_y[static_cast<std::size_t>(i)] = u.y();
      }
      if (modification.offer(c) == local_stabilizer_ik::StabilizerModification::Offer::kRejected)
        throw std::runtime_error(std::string("u probe refused: ") + modification.problem());
    }
    if (next_probe < probes.size() && k + 4 == probes[next_probe].tick && !stabilizing) {
      const Probe& pr = probes[next_probe++];
      window_ticks.insert(window_ticks.begin() + static_cast<std::ptrdiff_t>(next_window), k);
      window_push.insert(window_push.begin() + static_cast<std::ptrdiff_t>(next_window), pr.u);
      bump_u = pr.u;
      bump_duration = pr.duration_s;
    }
    if (next_window < window_ticks.size() && k == window_ticks[next_window]) {
      ++next_window;
      // One window per tick (a probe and a planned window may coincide: the first wins).
      while (next_window < window_ticks.size() && window_ticks[next_window] <= k) {
        window_ticks.erase(window_ticks.begin() + static_cast<std::ptrdiff_t>(next_window));
        window_push.erase(window_push.begin() + static_cast<std::ptrdiff_t>(next_window));
      }
      mpc_stabilizer::StabilizerInput truth_input;
      truth_input.tick = k;
      truth_input.inclination = sim.truth().inclination;
      truth_input.inclination_rate = sim.truth().inclination_rate;
      truth_input.z = {NAN, NAN};
      truth_input.com_offset = modification.com_offset();
      truth_input.com_velocity_offset = modification.com_velocity_offset();
      for (int f = 0; f < 2; ++f) truth_input.foot_offsets[static_cast<std::size_t>(f)] = modification.foot_offset(f).position;
      pattern::PlanFollower at_apply = plans;
      at_apply.advance(k + static_cast<uint64_t>(mpc_config.algorithm.apply_delay_ticks));
      predictive.predict(truth_input, at_apply.active());
      tools::PredictionWindow w;
      w.start_tick = predictive.result().apply_tick;
      w.frame_yaw = predictive.result().frame_yaw;
      w.horizons = {predictive.horizon(mpc_stabilizer::Direction::kSagittal), predictive.horizon(mpc_stabilizer::Direction::kLateral)};
      mpc_stabilizer::TFrame frame;
      frame.yaw = w.frame_yaw;
      const Eigen::Vector2d force = frame.to_frame(window_push[next_window - 1]);
      w.nominal = force.norm() == 0.0;
      for (int d = 0; d < 2; ++d) w.pushed[static_cast<std::size_t>(d)] = !w.nominal && std::abs(force[d]) > 0.3 * force.norm();
      if (bump_duration > 0.0) {
        for (int d = 0; d < 2; ++d) {
          const int n = w.horizons[static_cast<std::size_t>(d)].steps;
          w.u[static_cast<std::size_t>(d)].assign(static_cast<std::size_t>(n), 0.0);
          for (int i = 0; i < n && i * 0.003 < bump_duration; ++i) w.u[static_cast<std::size_t>(d)][static_cast<std::size_t>(i)] = bump_u[d];
        }
        bump_duration = 0.0;
      }
      identification.add_window(std::move(w));
    }
    local_stabilizer_ik::to_task_targets(sample, targets);
    modification.apply(k + 1, plan, sample, targets);
    if (k == 0) {
      controller.resynchronize(input, targets);
      touchdowns.reset(targets);
    }
    const local_stabilizer_ik::JointSetpoint& setpoint = controller.step(targets, input);
    if (touchdowns.update(sample, plan, controller.executed_targets(), input, k + 1)) {
      const local_stabilizer_ik::TouchdownEvent& td = touchdowns.last();
      // LOLA_CL_DEBUG=1: each touchdown as reported (leg odometry), commanded and true.
      if (std::getenv("LOLA_CL_DEBUG"))
        std::fprintf(stderr, "touchdown %u side %d at %llu: odometry (%.4f, %.4f, %.4f rad), executed (%.4f, %.4f), truth (%.4f, %.4f)\n",
                     td.step_index, td.side, static_cast<unsigned long long>(td.tick), td.position.x(), td.position.y(), td.yaw,
                     controller.executed_targets().feet[td.side].position.x(), controller.executed_targets().feet[td.side].position.y(),
                     sim.truth().sole_position[td.side].x(), sim.truth().sole_position[td.side].y());
      planner::Touchdown t;
      t.step_index = td.step_index;
      t.side = td.side == 0 ? pattern::Foot::kLeft : pattern::Foot::kRight;
      t.pose = {td.position.x(), td.position.y(), td.yaw};
      t.com_offset = modification.com_offset();
      t.com_velocity_offset = modification.com_velocity_offset();
      t.com_offset_tick = static_cast<planner::Tick>(k + 1);
      if (planner.touchdown(t, td.tick + lead).result == planner::PlanOutcome::Result::kNewPlan) {
        ++reanchors;
        publish();
      }
    }
    sim.set_targets(sim::DriveMode::kPosition, setpoint.position, setpoint.velocity);
    sim.step();
    const sim::TruthState& truth = sim.truth();
    scenario::TruthSample ts;
    ts.tick = truth.tick;
    ts.inclination = truth.inclination;
    ts.com = truth.com;
    const Eigen::Vector3d heading = truth.base_pose.rotation().col(0);
    ts.base_yaw = std::atan2(heading.y(), heading.x());
    ts.fallen = truth.fallen;
    metrics.add(ts);
    if (!window_ticks.empty()) identification.add_truth(truth.tick, truth.inclination);
    planned_touchdowns.at_tick(plan, truth.tick, [&](const pattern::Footstep& step) {
      const int f = pattern::foot_index(step.side);
      metrics.add_touchdown((truth.sole_position[f].head<2>() - step.position.head<2>()).norm());
      metrics.add_step_placement(step_placement.at_touchdown(plan, step, truth.sole_position[f].head<2>()));
    });
    while (next_change < scenario.gait.changes.size() &&
           truth.tick >= static_cast<uint64_t>(std::llround(scenario.gait.changes[next_change].at_s / pattern::kTickPeriodS))) {
      const auto& g = scenario.gait.changes[next_change];
      planner::Command c;
      c.sequence = static_cast<uint32_t>(next_change + 2);
      c.mode = gait_mode(g.mode);
      if (g.mode == "walk") c.velocity = {g.velocity[0], g.velocity[1], g.velocity[2]};
      const planner::PlanOutcome o = planner.command(c, static_cast<planner::Tick>(truth.tick + lead));
      if (o.result == planner::PlanOutcome::Result::kRejected)
        std::fprintf(stderr, "gait change %zu rejected: %s\n", next_change, o.reason.c_str());
      if (o.result == planner::PlanOutcome::Result::kNewPlan) publish();
      ++next_change;
    }
    if (truth.fallen && !fall_time) fall_time = static_cast<double>(k + 1) * pattern::kTickPeriodS;
    if (csv.is_open()) {
      const auto& st = controller.stabilizer().state();
      const auto& ex = controller.executed_targets();
      // Measured centre of pressure of both feet (world, the soles level): each foot's CoP
      // (x, y) = (-tau_y, tau_x) / f_z about its sole centre, weighted by f_z.
      Eigen::Vector2d cop = Eigen::Vector2d::Zero();
      double fz = 0.0;
      for (int f = 0; f < 2; ++f) {
        const double n = input.sole_wrench[f].force.z();
        if (n < 20.0) continue;
        const Eigen::Vector2d local(-input.sole_wrench[f].torque.y() / n, input.sole_wrench[f].torque.x() / n);
        const Eigen::Vector2d world = ex.feet[f].orientation.toRotationMatrix().topLeftCorner<2, 2>() * local +
                                      ex.feet[f].position.head<2>();
        cop += n * world;
        fz += n;
      }
      if (fz > 0.0) cop /= fz;
      // The observer's states (NaN with --no-observer or without a valid estimate):
      // [direction][state].
      const auto est = [&](int d, int i) {
        return estimate ? estimate->state[static_cast<std::size_t>(d)][i] : NAN;
      };
      std::snprintf(line, sizeof line,
                    "%llu,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
                    "%.5f,%.5f,%.5f,%.5f,%.1f,%.1f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.4f,%.4f,%.4f,%.4f,"
                    "%.4f,%.4f,%.5f,%d,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
                    "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.6f,%.6f,%.5f,%.5f,%.3f,%.3f\n",
                    static_cast<unsigned long long>(k + 1), input.inclination.x(), input.inclination.y(),
                    truth.inclination.x(), truth.inclination.y(), truth.com.x(), truth.com.y(),
                    truth.com.z(), sample.com_position.x(), sample.com_position.y(), ex.com_position.x(),
                    ex.com_position.y(), truth.sole_position[0].x(),
                    truth.sole_position[0].y(), truth.sole_position[0].z(),
                    truth.sole_position[1].x(), truth.sole_position[1].y(),
                    truth.sole_position[1].z(), sample.feet[0].position.z(),
                    sample.feet[1].position.z(), input.sole_wrench[0].force.z(),
                    input.sole_wrench[1].force.z(), input.sole_wrench[0].torque.x(),
                    input.sole_wrench[0].torque.y(), input.sole_wrench[1].torque.x(),
                    input.sole_wrench[1].torque.y(), st.torque_modification.x(),
                    st.torque_modification.y(), st.desired_cop.x(), st.desired_cop.y(),
                    st.feet[0].rotation.x(), st.feet[0].rotation.y(), st.feet[1].rotation.x(),
                    st.feet[1].rotation.y(), st.feet[0].height - st.feet[1].height,
                    truth.fallen ? 1 : 0, st.ideal_zmp.x(), st.ideal_zmp.y(), cop.x(), cop.y(),
                    st.feet[0].placement.x(), st.feet[0].placement.y(), st.feet[0].placement.z(),
                    st.feet[1].placement.x(), st.feet[1].placement.y(), st.feet[1].placement.z(),
                    ex.feet[0].position.x(), ex.feet[0].position.y(), ex.feet[0].position.z(),
                    ex.feet[1].position.x(), ex.feet[1].position.y(), ex.feet[1].position.z(),
                    est(0, 0), est(1, 0), est(0, 2), est(1, 2), est(0, 4), est(1, 4));
      csv << line;
    }
    if (fall_time && static_cast<double>(k) * pattern::kTickPeriodS > *fall_time + 0.5) break;
  }
  scenario::TimingMetrics no_timing;  // in-process: there is no bus latency to report
  std::string json = metrics.to_json(no_timing, 0);
  // The tool's own figures, next to the scenario's.
  json.insert(json.find("  \"success\""), "  \"touchdowns_executed\": " + std::to_string(touchdowns.count()) +
                                              ",\n  \"reanchors\": " + std::to_string(reanchors) +
                                              ",\n  \"samples_rejected\": " + std::to_string(rejected) +
                                              ",\n  \"stabilizer\": {\"mode\": \"" + scenario.stabilizer.mode + "\", \"solves\": " + std::to_string(solves) + "}" +
                                              ",\n  \"solve_ms_mean\": " + std::to_string(solves ? solve_ms_sum / solves : 0.0) +
                                              ",\n  \"solve_ms_max\": " + std::to_string(solve_ms_max) + ",\n");
  std::printf("%s", json.c_str());
  bool ok = metrics.failure().empty();
  if (!ok) std::fprintf(stderr, "scenario FAILED: %s\n", metrics.failure().c_str());
  if (!files.identify.empty() || files.validate) {
    const auto report = [&](const char* what, const mpc_stabilizer::ModelParameters& sag,
                            const mpc_stabilizer::ModelParameters& lat) {
      const auto scores = identification.score(sag, lat);
      std::fprintf(stderr, "prediction (%s), %zu windows of %.2f s: worst RMS error / excursion %.3f\n",
                   what, scores.size(), mpc_config.algorithm.horizon_s, tools::ModelIdentification::worst_ratio(scores));
      for (const auto& sc : scores)
        std::fprintf(stderr, "  %s window at tick %llu: sagittal %.4f / %.4f rad, lateral %.4f / %.4f rad\n",
                     sc.nominal ? "undisturbed" : "push", static_cast<unsigned long long>(sc.start_tick), sc.rms_error[0], sc.excursion[0], sc.rms_error[1], sc.excursion[1]);
      return scores.empty() ? 1e9 : tools::ModelIdentification::worst_ratio(scores);
    };
    const mpc_stabilizer::ModelParameters& sag = predictive.config().sagittal;
    const mpc_stabilizer::ModelParameters& lat = predictive.config().lateral;
    const double worst = report("config", sag, lat);
    if (!files.identify.empty()) {
      mpc_stabilizer::NodeConfig fitted = mpc_config;
      fitted.algorithm.mode = file_mode;
      fitted.algorithm.sagittal = identification.fit(0, sag);
      fitted.algorithm.lateral = identification.fit(1, lat);
      report("fitted", fitted.algorithm.sagittal, fitted.algorithm.lateral);
      std::ofstream out(files.identify);
      out << "# lola_closed_loop --identify: config/mpc_stabilizer.yaml with the prediction model "
             "fitted\n"
          << "# against the simulator on " << files.scenario
          << " (body_mass, foot_mass, body_inertia: the robot's, for reference)\n"
          << config::to_yaml(fitted);
      if (!out) throw std::runtime_error("cannot write " + files.identify);
      std::fprintf(stderr, "wrote %s\n", files.identify.c_str());
    }
    if (files.validate && !(worst < 0.25)) {
      std::fprintf(stderr, "prediction validation FAILED: worst RMS error %.3f of the excursion (limit 0.25)\n", worst);
      ok = false;
    }
  }
  return ok ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) {
  Files files;
  lola::bus::CommandLine cli("lola_closed_loop",
                             "The controllers and the simulated robot in one process, without the bus.");
  cli.add("--scenario", "FILE", "scenario (config/scenarios/*.yaml)", &files.scenario);
  cli.add("--out", "FILE", "per-tick CSV", &files.out);
  cli.add("--sim-config", "FILE", "simulator config (physics section)", &files.sim);
  cli.add("--hal-config", "FILE", "hal config (sensors section)", &files.hal);
  cli.add("--planner-config", "FILE", "planner config (planner section)", &files.planner);
  cli.add("--lsik-config", "FILE", "local_stabilizer_ik config", &files.lsik);
  cli.add("--mpc-config", "FILE", "mpc_stabilizer config", &files.mpc);
  cli.add_switch("--observer",
                 "run the observer (the default): its estimate replaces phi_m for the local "
                 "stabilizer and the MPC (z, zdot, d too), as in the process graph",
                 &files.observer_flag);
  cli.add_switch("--no-observer",
                 "no observer: the hal's phi_m for the local stabilizer and the MPC, the model's "
                 "static z (the identification's runs)",
                 &files.no_observer);
  cli.add("--observer-config", "FILE", "observer config", &files.observer_config);
  cli.add("--identify", "FILE", "fit the MPC's prediction model to the run (pushes, stabilizer off); write the mpc config", &files.identify);
  cli.add("--u-probes", "LIST", "T_S:UX:UY:DURATION_S;... known CoM acceleration modifications [m/s^2] (T frame) with a prediction window each", &files.u_probes);
  cli.add_switch("--validate", "check the MPC's prediction against the truth after each push (exit 4 if above 25 % of the excursion)", &files.validate);
  cli.add("--robot", "FILE", "robot description YAML", &files.robot);
  cli.add("--urdf", "FILE", "robot URDF", &files.urdf);
  std::string error;
  switch (cli.parse(argc, argv, error)) {
    case lola::bus::CommandLine::Status::kHelp:
      std::printf("%s", cli.usage().c_str());
      return 0;
    case lola::bus::CommandLine::Status::kUsageError:
      std::fprintf(stderr, "lola_closed_loop: %s\n%s", error.c_str(), cli.usage().c_str());
      return 2;
    case lola::bus::CommandLine::Status::kOk:
      break;
  }
  cli.apply();
  if (files.observer_flag && files.no_observer) {
    std::fprintf(stderr, "lola_closed_loop: --observer and --no-observer together\n");
    return 2;
  }
  if (files.no_observer && files.observer_config != Files{}.observer_config) {
    std::fprintf(stderr, "lola_closed_loop: --observer-config with --no-observer\n");
    return 2;
  }
  if (files.scenario.empty()) {
    std::fprintf(stderr, "lola_closed_loop: --scenario FILE is required\n");
    return 2;
  }
  try {
    return run(files);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lola_closed_loop: %s\n", e.what());
    return 1;
  }
}
