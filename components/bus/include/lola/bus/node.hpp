// The skeleton every process of the graph uses: common flags, config loading, signals,
// the participant, the READY line and the Health report.
//
//   int main(int argc, char** argv) {
//     lola::bus::NodeMain node("lola_thing", "What the thing does.");
//     ThingConfig config;                       // defaults; --config FILE overrides them
//     node.cli().add("--rate", "HZ", "send rate", &config.rate_hz);   // overrides the file
//     if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
//     return node.run([&](lola::bus::NodeContext& ctx) { ...; ctx.announce_ready(); ...; return 0;
//     });
//   }
//
// Exit codes: 0 done, 1 bad config or a failure while running (message on stderr), 2 bad
// command line (usage on stderr). Config errors name file, line and key, and happen before
// any DDS entity exists. SIGINT/SIGTERM request shutdown through ShutdownSignal (handled by
// a dedicated thread with sigtimedwait, so nothing runs in a signal handler); the body
// returns, and its entities and the participant are deleted cleanly.
#pragma once

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lola/bus/command_line.hpp"
#include "lola/bus/log.hpp"
#include "lola/bus/participant.hpp"
#include "lola/bus/status.hpp"
#include "lola/config/config.hpp"

namespace lola::bus {

/// Flags every node has.
struct CommonOptions {
  std::string config_file;  // --config FILE: the node's YAML parameters (defaults if absent)
  int domain_id = -1;       // --domain N, else LOLA_DOMAIN, else 0
  std::string
      qos_file;  // --qos FILE, else LOLA_QOS_FILE, else config/qos/lola_qos.xml of the source tree
  std::string participant_profile = "lola.participant";
  int participant_id = -1;  // LOLA_PARTICIPANT_ID (the launcher's), else -1: Fast DDS picks
  std::string log_level = "info";  // --log-level error|warn|info|debug
  // --rt-priority N: SCHED_FIFO priority of the process's threads (the middleware's too, as
  // they are created after it is set); 0: normal scheduling. Refused rights are a warning.
  int rt_priority = 0;
};

/// The Health.state values (lola_msgs Health_Constants, checked at compile time).
enum class HealthState : uint8_t {
  kStarting = 0,  // up, inputs not yet there
  kOk = 1,
  kDegraded = 2,  // working with a fallback
  kHold = 3,      // safety: holding position
  kDamp = 4,      // safety: damping
  kStale = 5,     // inputs too old to act on
  kFault = 6,     // stopped acting; see the reason
  kStopping = 7,  // shutting down cleanly
};
const char* health_state_name(HealthState state);

/// Publishes the node's Health (keyed by its name) at ~10 Hz from its own thread.
class HealthReporter {
 public:
  HealthReporter(Participant& participant, std::string component);
  ~HealthReporter();  // publishes a final STOPPING report

  /// The component's state and the reason for it (empty when OK); logged when it changes.
  void set_state(HealthState state, std::string reason = "");
  /// The latest device tick the component handled.
  void set_tick(uint64_t tick) { tick_.store(tick, std::memory_order_relaxed); }
  /// Reports the endpoint's non-zero counters as "<label>.<counter>".
  void watch(const std::string& label, const EndpointCounters& counters);
  /// A component counter reported as `name`; the reference stays valid for the node's life.
  std::atomic<int64_t>& counter(const std::string& name);

 private:
  void run();
  void publish(const HealthState* state_override);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<uint64_t> tick_{0};
};

class NodeContext {
 public:
  NodeContext(std::string name, const CommonOptions& options, ShutdownSignal& shutdown);
  ~NodeContext();

  const std::string& name() const { return name_; }
  Participant& participant() { return *participant_; }
  ShutdownSignal& shutdown() { return shutdown_; }
  HealthReporter& health() { return *health_; }
  /// Prints the READY line on stdout (once): the node's required endpoints are there.
  void announce_ready();

 private:
  std::string name_;
  ShutdownSignal& shutdown_;
  std::unique_ptr<Participant> participant_;
  std::unique_ptr<HealthReporter> health_;
  bool ready_announced_ = false;
};

class NodeMain {
 public:
  /// Blocks SIGINT/SIGTERM in every thread from here on: construct it first in main().
  NodeMain(std::string name, std::string summary);
  ~NodeMain();

  CommandLine& cli() { return cli_; }
  const CommonOptions& options() const { return options_; }
  /// Participant profile of the QoS file to use (default "lola.participant").
  void set_participant_profile(std::string profile) {
    options_.participant_profile = std::move(profile);
  }

  /// Parses the command line and loads `config` from --config. Returns the exit code to
  /// leave main() with (0 after --help, 1 for a bad config, 2 for a bad command line), or
  /// -1 to go on.
  template <class Config>
  int parse(int argc, char** argv, Config& config) {
    if (const int rc = parse_command_line(argc, argv); rc >= 0) return rc;
    try {
      if (!options_.config_file.empty()) lola::config::load_file(options_.config_file, config);
    } catch (const lola::config::ConfigError& e) {
      log::error(e.what());
      return 1;
    }
    cli_.apply();  // flags override the file
    return apply_time_mode();
  }
  /// For nodes without a config file.
  int parse(int argc, char** argv);

  /// Adds --lockstep and --realtime (DESIGN.md section 4): after parse() they set
  /// `*time_mode` to "lockstep" or "realtime" over the config file's value; both at once is a
  /// usage error (parse() returns 2). Call before parse().
  void add_time_mode_flags(std::string* time_mode, const std::string& lockstep_help,
                           const std::string& realtime_help);

  /// Creates the participant and runs `body`; returns its exit code, or 1 if it threw.
  int run(const std::function<int(NodeContext&)>& body);

 private:
  std::string transport_ = "udp";  // --transport udp|shm (config/qos/lola_qos.xml says why)
  std::string* time_mode_ = nullptr;  // add_time_mode_flags()
  bool lockstep_ = false, realtime_ = false;
  int parse_command_line(int argc, char** argv);
  int apply_time_mode();  // -1, or 2 for both flags
  void watch_signals();

  std::string name_;
  CommandLine cli_;
  CommonOptions options_;
  ShutdownSignal shutdown_;
  std::atomic<bool> stop_signal_thread_{false};
  std::thread signal_thread_;
};

}  // namespace lola::bus
