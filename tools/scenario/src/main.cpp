// lola_scenario: plays a scenario file on the bus and measures it.
//
//   lola_scenario --scenario F --check [--sim-config BASE --sim-config-out OUT]
//       validates F (errors name file, line, key); writes the simulator config of the run:
//       BASE (config/lola_sim.yaml) with the scenario's seed and terrain, starting paused.
//   lola_scenario --scenario F --out DIR [--sim-paused]
//       (--sim-paused: the simulator waits at tick 0; the scenario starts it once it is set up,
//       so that every run starts from the same tick) publishes the gait as a user/command and the pushes on sim/push, follows sim/truth
//       until duration_s of sim time, writes DIR/metrics.json and DIR/log.csv (one row per
//       tick), prints a summary. Exit 0 iff the scenario's success criteria hold, 4 if not.
//
// Ports: out rt/lola/user/command, rt/lola/sim/push; in rt/lola/sim/truth, and
// rt/lola/device/state + rt/lola/device/command (only to time the control loop).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <vector>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/node.hpp"
#include "lola/bus/periodic.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "lola_msgs/msg/GroundTruthPubSubTypes.h"
#include "lola_msgs/msg/StabilizerOutputPubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"
#include "lola_msgs/msg/PushCommandPubSubTypes.h"
#include "lola_msgs/msg/SimControlPubSubTypes.h"
#include "lola/pattern/plan_follower.hpp"
#include "lola_msgs/msg/UserCommandPubSubTypes.h"
#include "lola_msgs/msg/WalkingPlanPubSubTypes.h"
#include "planned_touchdowns.hpp"
#include "scenario_config.hpp"
#include "scenario_metrics.hpp"

namespace {

using namespace std::chrono_literals;
using lola::scenario::ScenarioConfig;
constexpr double kTickS = 0.001;
constexpr int kExitCriteriaFailed = 4;

/// The time from one topic's sample of tick k to another topic's sample of tick k + `offset`:
/// device/state k -> device/command k+1 (the loop latency, offset 1: both as this process
/// receives them, a consumer's view up to its own delivery), device/state k -> stabilizer k
/// (the MPC cycle over the bus, offset 0: from the device's write of state k to the
/// mpc_stabilizer's write of its output for k, both DDS source timestamps of one host's clock:
/// the hal's hop and conversion, the hop to the mpc_stabilizer, its wake-up, the solve and the
/// write. In realtime the solve starts from sensors k with the newest estimate, not waiting
/// for estimate k, so this bounds estimate -> stabilizer from above; this process's own
/// receipt of the samples lags on a loaded machine and hid the solve). Each pair in one clock.
class ArrivalLatency {
 public:
  explicit ArrivalLatency(uint64_t offset, std::size_t capacity) : offset_(offset) {
    samples_.reserve(capacity);
    arrivals_.fill({kNone, 0});
  }
  void first(uint64_t tick, int64_t t_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    arrivals_[tick % arrivals_.size()] = {tick, t_ns};
  }
  void second(uint64_t tick, int64_t t_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    // Tick 0 is the paused start: its answers wait for the graph (the first plan), not a cycle.
    if (tick < offset_ || tick - offset_ == 0) return;
    auto& a = arrivals_[(tick - offset_) % arrivals_.size()];
    if (a.first != tick - offset_) return;
    // The first answer only: a paused device repeats its tick every 100 ms, and so do the
    // answers to it (a 100 ms "latency" per run before).
    a.first = kNone;
    if (t_ns < a.second) return;  // a clock step (CLOCK_REALTIME pairs): not a latency
    if (samples_.size() < samples_.capacity()) samples_.push_back(t_ns - a.second);
  }
  lola::scenario::Percentiles summary_us() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lola::scenario::percentiles(samples_, 1e-3);
  }

 private:
  static constexpr uint64_t kNone = ~uint64_t{0};  // no sample in this slot yet
  uint64_t offset_;
  std::mutex mutex_;
  std::array<std::pair<uint64_t, int64_t>, 4096> arrivals_{};
  std::vector<int64_t> samples_;
};

/// The solve times the mpc_stabilizer reports in its outputs (StabilizerOutput.solve_time_ms).
class SolveTimes {
 public:
  SolveTimes() { samples_.reserve(1 << 16); }
  void add(double ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (std::isfinite(ms) && samples_.size() < samples_.capacity()) samples_.push_back(ms);
  }
  lola::scenario::Percentiles summary_ms() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lola::scenario::percentiles(samples_, 1.0);
  }

 private:
  std::mutex mutex_;
  std::vector<double> samples_;
};

uint8_t gait_mode(const std::string& mode) {
  namespace c = lola_msgs::msg::UserCommand_Constants;
  if (mode == "step_in_place") return c::STEP_IN_PLACE;
  if (mode == "walk") return c::WALK;
  if (mode == "footsteps") return c::FOOTSTEPS;
  return c::STAND;
}

/// BASE with the scenario's seed and terrain: the simulator config of this run.
int write_sim_config(const ScenarioConfig& s, const std::string& base, const std::string& out) {
  YAML::Node root;
  try {
    root = lola::config::read_yaml_file(base);
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  YAML::Node physics = root["physics"];
  physics["seed"] = s.seed;
  root["device"]["start_paused"] = true;  // lola_scenario starts the clock: runs start identically
  YAML::Node terrain = physics["terrain"];
  terrain["type"] = s.terrain.kind;
  terrain["step_distance"] = s.terrain.step_distance_m;
  terrain["step_height"] = s.terrain.step_height_m;
  terrain["soft_begin"] = s.terrain.soft_begin_m;
  terrain["soft_end"] = s.terrain.soft_end_m;
  terrain["soft_stiffness_scale"] = s.terrain.soft_stiffness_scale;
  std::ofstream file(out);
  file << "# " << base << " with the seed and terrain of the scenario (written by lola_scenario)\n"
       << YAML::Dump(root) << "\n";
  if (!file) {
    lola::log::error(out, ": cannot write the simulator config");
    return 1;
  }
  return 0;
}

class ScenarioPlayer {
 public:
  ScenarioPlayer(lola::bus::NodeContext& ctx, const ScenarioConfig& s, const std::string& out_dir,
                 bool sim_paused)
      : ctx_(ctx),
        s_(s),
        out_dir_(out_dir),
        sim_paused_(sim_paused),
        metrics_(s, kTickS),
        user_(ctx.participant(), lola::bus::topics::kUserCommand),
        control_(ctx.participant(), lola::bus::topics::kSimControl),
        push_(ctx.participant(), lola::bus::topics::kPush),
        truth_(ctx.participant(), lola::bus::topics::kTruth, ctx.shutdown()),
        plans_in_(ctx.participant(), lola::bus::topics::kPlan,
                  [this](const lola_msgs::msg::WalkingPlan& m) {
                    std::lock_guard<std::mutex> lock(plans_mutex_);
                    plans_.offer(m);
                  }),
        state_(ctx.participant(), lola::bus::topics::kDeviceState,
               [this](const lola_msgs::msg::DeviceState& m) {
                 latency_.first(m.tick(), lola::bus::monotonic_ns());
                 mpc_cycle_.first(m.tick(), state_.source_timestamp_ns());
                 commands_missed_.store(m.commands_missed());
               }),
        command_(ctx.participant(), lola::bus::topics::kDeviceCommand,
                 [this](const lola_msgs::msg::JointCommand& m) { latency_.second(m.tick(), lola::bus::monotonic_ns()); }),
        stabilizer_(ctx.participant(), lola::bus::topics::kStabilizer,
                    [this](const lola_msgs::msg::StabilizerOutput& m) {
                      mpc_cycle_.second(m.tick(), stabilizer_.source_timestamp_ns());
                      solve_times_.add(m.solve_time_ms());
                    }) {
    ctx.health().watch("truth", truth_.counters());
  }

  int run() {
    lola_msgs::msg::GroundTruth t{};
    uint64_t t0 = 0;
    if (sim_paused_) {
      // The simulator waits at tick 0: set everything up, then start its clock.
      if (!lola::bus::wait_until([&] { return control_.matched() > 0 && truth_.matched() > 0; }, 60s,
                                 ctx_.shutdown())) {
        lola::log::error("no simulator on domain ", ctx_.participant().domain_id(), " within 60 s");
        return 1;
      }
      // A truth sample, not only a match: this reader matched does not mean the simulator's
      // writer matched it, and the ticks it sends before that are lost. The paused simulator
      // republishes tick 0 every 100 ms.
      if (truth_.wait_for_tick(0, 30s, t) != lola::bus::WaitResult::kSample) {
        lola::log::error("no sim/truth from the paused simulator within 30 s");
        return 1;
      }
    } else {
      // A running simulator: its next truth sample anchors the scenario's time.
      if (truth_.wait_for_tick(0, 60s, t) != lola::bus::WaitResult::kSample) {
        lola::log::error("no sim/truth within 60 s: is the simulator running on domain ",
                         ctx_.participant().domain_id(), "?");
        return 1;
      }
      t0 = t.tick();
    }
    if (!s_.pushes.empty() && !lola::bus::wait_until([&] { return push_.matched() > 0; }, 10s, ctx_.shutdown())) {
      lola::log::error("the simulator does not read sim/push");
      return 1;
    }
    // The planner must have the gait command before the clock starts: matched from this side
    // and acknowledged, not only published (a command delivered late, after a match the
    // planner saw later, is answered from a later tick: the run would differ).
    const bool planner_reads = lola::bus::wait_until([&] { return user_.matched() > 0; }, 10s, ctx_.shutdown());
    if (!planner_reads) lola::log::warn("nobody reads user/command (no planner in the graph?)");
    publish_gait(t0);
    publish_pushes(t0);
    if (planner_reads && !user_.dds()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)))
      lola::log::warn("user/command not acknowledged within 10 s: the plan may start late");
    if (!s_.pushes.empty() && !push_.dds()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)))
      lola::log::warn("sim/push not acknowledged within 10 s");
    if (sim_paused_) {
      lola_msgs::msg::SimControl run{};
      run.sequence_number(1);
      run.command(lola_msgs::msg::SimControl_Constants::RUN);
      control_.publish(run);
    }
    ctx_.announce_ready();
    std::ofstream log(out_dir_ + "/log.csv");
    log << "t_s,incl_x,incl_y,incl_rate_x,incl_rate_y,com_x,com_y,com_z,base_z,left_x,left_y,left_z,right_x,right_y,"
           "right_z,left_fz,right_fz,push_fx,push_fy,push_fz,fallen\n";
    const uint64_t end = t0 + static_cast<uint64_t>(std::llround(s_.duration_s / kTickS));
    const int64_t wall_start = lola::bus::monotonic_ns();
    uint64_t stop_after_fall = UINT64_MAX;
    uint64_t next_progress = t0;
    uint64_t tick = t0;
    int64_t last_progress_ns = wall_start;
    while (tick < end && tick < stop_after_fall) {
      const auto r = truth_.wait_for_tick(tick + 1, 30s, t);
      if (r == lola::bus::WaitResult::kShutdown) {
        lola::log::error("interrupted at t = ", static_cast<double>(tick - t0) * kTickS, " s: no metrics");
        return 1;
      }
      if (r == lola::bus::WaitResult::kTimeout) {
        lola::log::error("sim/truth stopped at tick ", tick);
        break;
      }
      uint64_t newest = t.tick();
      const uint64_t before = tick;
      consume(t, t0, end, log, tick);
      truth_.take_each([&](const lola_msgs::msg::GroundTruth& m) {
        newest = std::max(newest, static_cast<uint64_t>(m.tick()));
        consume(m, t0, end, log, tick);
      });
      if (tick != before || newest <= end) {
        last_progress_ns = lola::bus::monotonic_ns();
      } else if (lola::bus::monotonic_ns() - last_progress_ns > 2'000'000'000) {
        // Only samples past the end for 2 s: the truth went past it while this player lagged
        // and its history dropped the rest, so nothing up to the end will come (waiting again
        // returned the same samples forever). One stray future sample (a second writer) is
        // not that: the simulator's own samples keep the count moving. The metrics cover the
        // ticks that came (`ticks`, `samples_missed`).
        lola::log::warn("sim/truth is at tick ", newest, ", past the end (", end, "), the player at ",
                        tick, ": ", end - tick, " ticks never received");
        break;
      }
      if (metrics_.fell() && stop_after_fall == UINT64_MAX) stop_after_fall = tick + 500;  // 0.5 s more, then stop
      if (tick >= next_progress) {
        const double sim_s = static_cast<double>(tick - t0) * kTickS;
        const double wall_s = static_cast<double>(lola::bus::monotonic_ns() - wall_start) * 1e-9;
        std::printf("t %6.2f s  rtf %5.2f  inclination x %6.2f y %6.2f deg%s\n", sim_s, wall_s > 0 ? sim_s / wall_s : 0.0,
                    t.inclination()[0] * 180 / M_PI, t.inclination()[1] * 180 / M_PI, t.fallen() ? "  FALLEN" : "");
        std::fflush(stdout);
        next_progress += 1000;
      }
    }
    const double wall_s = static_cast<double>(lola::bus::monotonic_ns() - wall_start) * 1e-9;
    lola::scenario::TimingMetrics timing;
    timing.loop_latency_us = latency_.summary_us();
    timing.mpc_cycle_us = mpc_cycle_.summary_us();
    timing.mpc_solve_ms = solve_times_.summary_ms();
    timing.real_time_factor = wall_s > 0 ? metrics_.elapsed_s() / wall_s : 0.0;
    std::ofstream(out_dir_ + "/metrics.json") << metrics_.to_json(timing, commands_missed_.load());
    const std::string why = metrics_.failure();
    std::printf("scenario %s: %s (fell: %s, distance %.3f m, %llu ticks) -> %s/metrics.json\n",
                why.empty() ? "PASSED" : "FAILED", why.empty() ? "success criteria hold" : why.c_str(),
                metrics_.fell() ? "yes" : "no", metrics_.distance_m(), static_cast<unsigned long long>(metrics_.ticks()),
                out_dir_.c_str());
    std::fflush(stdout);
    return why.empty() ? 0 : kExitCriteriaFailed;
  }

 private:
  /// One truth sample of the scenario's window (t0, end]; `tick` is the newest consumed.
  void consume(const lola_msgs::msg::GroundTruth& m, uint64_t t0, uint64_t end, std::ofstream& log,
               uint64_t& tick) {
    // Already seen (tick starts at t0), or after the end (a burst taken at once).
    if (m.tick() <= tick || m.tick() > end) return;
    tick = m.tick();
    lola::scenario::TruthSample s;
    s.tick = m.tick();
    s.inclination = {m.inclination()[0], m.inclination()[1]};
    s.com = {m.com_position()[0], m.com_position()[1], m.com_position()[2]};
    const auto& q = m.base_orientation();  // w x y z
    s.base_yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
    s.fallen = m.fallen();
    metrics_.add(s);
    {
      std::lock_guard<std::mutex> lock(plans_mutex_);
      plans_.advance(m.tick());
      if (plans_.has_plan())
        touchdowns_.at_tick(plans_.active(), m.tick(), [&](const lola::pattern::Footstep& step) {
          const int f = lola::pattern::foot_index(step.side);
          const Eigen::Vector2d actual(m.foot_position()[3 * f], m.foot_position()[3 * f + 1]);
          metrics_.add_touchdown((actual - step.position.head<2>()).norm());
          metrics_.add_step_placement(step_placement_.at_touchdown(plans_.active(), step, actual));
        });
    }
    while (next_change_ < s_.gait.changes.size() &&
           m.tick() >= t0 + static_cast<uint64_t>(std::llround(s_.gait.changes[next_change_].at_s / kTickS))) {
      publish_change(s_.gait.changes[next_change_], static_cast<uint32_t>(next_change_ + 2), m.tick());
      ++next_change_;
    }
    char row[512];
    std::snprintf(row, sizeof row,
                  "%.3f,%.6f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.2f,%.2f,%.2f,%.2f,%.2f,%d\n",
                  static_cast<double>(m.tick() - t0) * kTickS, m.inclination()[0], m.inclination()[1],
                  m.inclination_rate()[0], m.inclination_rate()[1], m.com_position()[0], m.com_position()[1],
                  m.com_position()[2], m.base_position()[2], m.foot_position()[0], m.foot_position()[1],
                  m.foot_position()[2], m.foot_position()[3], m.foot_position()[4], m.foot_position()[5],
                  m.contact_force()[2], m.contact_force()[5], m.push_force()[0], m.push_force()[1], m.push_force()[2],
                  m.fallen() ? 1 : 0);
    log << row;
  }

  void publish_gait(uint64_t t0) {
    lola_msgs::msg::UserCommand c{};
    // Stamped with the first tick of the run (0 means "unknown" to the planner, which would
    // then answer from whatever tick it reads the command at: not deterministic).
    c.tick(t0 + 1);
    c.sequence_number(1);
    c.mode(gait_mode(s_.gait.mode));
    for (int i = 0; i < 3 && i < static_cast<int>(s_.gait.velocity.size()); ++i) c.velocity()[i] = s_.gait.velocity[i];
    for (std::size_t i = 0; i < s_.gait.footsteps.size(); ++i) {
      const auto& f = s_.gait.footsteps[i];
      lola_msgs::msg::Footstep step;
      step.index(static_cast<uint32_t>(i));
      step.side(f.side == "left" ? lola_msgs::msg::Footstep_Constants::LEFT : lola_msgs::msg::Footstep_Constants::RIGHT);
      for (int k = 0; k < 3; ++k) step.position()[k] = f.position[k];
      step.yaw(f.yaw);
      c.footsteps().push_back(step);
    }
    user_.publish(c);
    lola::log::info("user/command: ", s_.gait.mode, " at tick ", t0);
  }

  /// A later command of the scenario, stamped with the tick it is due at (the planner
  /// answers it from that tick + its lead, whenever within the lead it arrives).
  void publish_change(const lola::scenario::GaitChangeConfig& g, uint32_t sequence, uint64_t tick) {
    lola_msgs::msg::UserCommand c{};
    c.tick(tick);
    c.sequence_number(sequence);
    c.mode(gait_mode(g.mode));
    for (int i = 0; i < 3 && i < static_cast<int>(g.velocity.size()); ++i) c.velocity()[i] = g.velocity[i];
    user_.publish(c);
    lola::log::info("user/command: ", g.mode, " at tick ", tick);
  }

  void publish_pushes(uint64_t t0) {
    for (std::size_t i = 0; i < s_.pushes.size(); ++i) {
      const auto& p = s_.pushes[i];
      lola_msgs::msg::PushCommand m{};
      m.tick(t0);
      m.id(static_cast<uint32_t>(i + 1));
      m.link(p.link);
      for (int k = 0; k < 3; ++k) {
        m.point()[k] = p.offset_m[k];
        m.force()[k] = p.force_N[k];
      }
      m.start_tick(t0 + static_cast<uint64_t>(std::llround(p.start_s / kTickS)));
      m.duration_s(p.duration_s);
      push_.publish(m);
    }
  }

  lola::bus::NodeContext& ctx_;
  const ScenarioConfig& s_;
  std::string out_dir_;
  const bool sim_paused_;
  lola::scenario::ScenarioMetrics metrics_;
  ArrivalLatency latency_{1, 1 << 22};    // device/state k -> device/command k+1
  ArrivalLatency mpc_cycle_{0, 1 << 16};  // device/state k -> stabilizer k (source timestamps)
  SolveTimes solve_times_;
  std::atomic<uint32_t> commands_missed_{0};
  lola::bus::Writer<lola_msgs::msg::UserCommandPubSubType> user_;
  lola::bus::Writer<lola_msgs::msg::SimControlPubSubType> control_;
  lola::bus::Writer<lola_msgs::msg::PushCommandPubSubType> push_;
  lola::bus::Reader<lola_msgs::msg::GroundTruthPubSubType> truth_;
  // The plan being followed, for the foot placement metric (filled on the receive thread).
  std::mutex plans_mutex_;
  lola::pattern::PlanFollower plans_;
  lola::scenario::PlannedTouchdowns touchdowns_;
  lola::scenario::StepPlacement step_placement_;
  std::size_t next_change_ = 0;  // gait.changes[next_change_] is published next
  lola::bus::CallbackReader<lola_msgs::msg::WalkingPlanPubSubType> plans_in_;
  lola::bus::CallbackReader<lola_msgs::msg::DeviceStatePubSubType> state_;
  lola::bus::CallbackReader<lola_msgs::msg::JointCommandPubSubType> command_;
  lola::bus::CallbackReader<lola_msgs::msg::StabilizerOutputPubSubType> stabilizer_;
};

}  // namespace

int main(int argc, char** argv) {
  lola::bus::NodeMain node("lola_scenario", "Plays a scenario file on the bus and measures it (see the file header).");
  std::string scenario_file, out_dir, sim_config, sim_config_out;
  bool check = false;
  bool sim_paused = false;
  node.cli().add("--scenario", "FILE", "scenario YAML (config/scenarios/)", &scenario_file);
  node.cli().add("--out", "DIR", "where metrics.json and log.csv go", &out_dir);
  node.cli().add_switch("--check", "only validate the scenario (and write --sim-config-out)", &check);
  node.cli().add("--sim-config", "FILE", "--check: the simulator config to start from", &sim_config);
  node.cli().add("--sim-config-out", "FILE", "--check: write the run's simulator config here", &sim_config_out);
  node.cli().add_switch("--sim-paused", "the simulator waits at tick 0 (device.start_paused): start it", &sim_paused);
  if (const int rc = node.parse(argc, argv); rc >= 0) return rc;
  if (scenario_file.empty()) {
    std::fprintf(stderr, "lola_scenario: --scenario FILE is required\n%s", node.cli().usage().c_str());
    return 2;
  }
  ScenarioConfig scenario;
  try {
    lola::config::load_file(scenario_file, scenario);
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 1;
  }
  for (std::size_t i = 0; i < scenario.pushes.size(); ++i) {
    const auto& p = scenario.pushes[i];
    if (p.force_N.size() != 3 || p.offset_m.size() != 3) {
      lola::log::error(scenario_file, ": pushes[", i, "]: force_N and offset_m need 3 values");
      return 1;
    }
  }
  if (scenario.gait.velocity.size() != 3) {
    lola::log::error(scenario_file, ": gait.velocity needs 3 values [vx, vy, yaw_rate]");
    return 1;
  }
  for (std::size_t i = 0; i < scenario.gait.changes.size(); ++i) {
    const auto& c = scenario.gait.changes[i];
    if (c.velocity.size() != 3) {
      lola::log::error(scenario_file, ": gait.changes[", i, "].velocity needs 3 values [vx, vy, yaw_rate]");
      return 1;
    }
    if (i > 0 && c.at_s < scenario.gait.changes[i - 1].at_s) {
      lola::log::error(scenario_file, ": gait.changes[", i, "].at_s is before the change above it");
      return 1;
    }
  }
  if (check) {
    if (!sim_config_out.empty()) {
      if (sim_config.empty()) sim_config = LOLA_SOURCE_DIR "/config/lola_sim.yaml";
      return write_sim_config(scenario, sim_config, sim_config_out);
    }
    return 0;
  }
  if (out_dir.empty()) {
    std::fprintf(stderr, "lola_scenario: --out DIR is required to run\n%s", node.cli().usage().c_str());
    return 2;
  }
  return node.run([&](lola::bus::NodeContext& ctx) { return ScenarioPlayer(ctx, scenario, out_dir, sim_paused).run(); });
}
