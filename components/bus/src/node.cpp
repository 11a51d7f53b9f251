#include "lola/bus/node.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <iostream>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/topics.hpp"
#include "lola_msgs/msg/HealthPubSubTypes.h"

#ifndef LOLA_DEFAULT_QOS_FILE
#error "LOLA_DEFAULT_QOS_FILE must name config/qos/lola_qos.xml of the source tree"
#endif

namespace lola::bus {

using HealthMsg = lola_msgs::msg::Health;
namespace health_state = lola_msgs::msg::Health_Constants;

static_assert(static_cast<uint8_t>(HealthState::kStarting) == health_state::STARTING);
static_assert(static_cast<uint8_t>(HealthState::kOk) == health_state::OK);
static_assert(static_cast<uint8_t>(HealthState::kDegraded) == health_state::DEGRADED);
static_assert(static_cast<uint8_t>(HealthState::kHold) == health_state::HOLD);
static_assert(static_cast<uint8_t>(HealthState::kDamp) == health_state::DAMP);
static_assert(static_cast<uint8_t>(HealthState::kStale) == health_state::STALE);
static_assert(static_cast<uint8_t>(HealthState::kFault) == health_state::FAULT);
static_assert(static_cast<uint8_t>(HealthState::kStopping) == health_state::STOPPING);

const char* health_state_name(HealthState state) {
  switch (state) {
    case HealthState::kStarting:
      return "starting";
    case HealthState::kOk:
      return "ok";
    case HealthState::kDegraded:
      return "degraded";
    case HealthState::kHold:
      return "hold";
    case HealthState::kDamp:
      return "damp";
    case HealthState::kStale:
      return "stale";
    case HealthState::kFault:
      return "fault";
    case HealthState::kStopping:
      return "stopping";
  }
  return "?";
}

namespace {
constexpr auto kHealthPeriod = std::chrono::milliseconds(100);
constexpr std::size_t kMaxHealthCounters = 32;  // bound of Health.counters in the IDL

int64_t wall_clock_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

sigset_t shutdown_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

// ---------------------------------------------------------------------------------------
struct HealthReporter::Impl {
  struct Watched {
    std::string label;
    const EndpointCounters* counters;
  };
  Impl(Participant& participant, std::string component_name)
      : writer(participant, topics::kHealth), component(std::move(component_name)) {}

  Writer<lola_msgs::msg::HealthPubSubType> writer;
  std::string component;
  std::mutex mutex;  // guards everything below
  HealthState state = HealthState::kStarting;
  std::string reason;
  std::vector<Watched> watched;
  std::deque<std::pair<std::string, std::atomic<int64_t>>> counters;
  uint32_t sequence = 0;
  HealthMsg message;
  std::atomic<bool> stop{false};
  std::thread thread;
};

HealthReporter::HealthReporter(Participant& participant, std::string component)
    : impl_(std::make_unique<Impl>(participant, std::move(component))) {
  impl_->thread = std::thread([this] { run(); });
}

HealthReporter::~HealthReporter() {
  impl_->stop.store(true);
  impl_->thread.join();
  const HealthState stopping = HealthState::kStopping;
  publish(&stopping);
}

void HealthReporter::set_state(HealthState state, std::string reason) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (state != impl_->state || reason != impl_->reason) {
    log::info("health: ", health_state_name(state), reason.empty() ? "" : " (", reason,
              reason.empty() ? "" : ")");
  }
  impl_->state = state;
  impl_->reason = std::move(reason);
}

void HealthReporter::watch(const std::string& label, const EndpointCounters& counters) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->watched.push_back({label, &counters});
}

std::atomic<int64_t>& HealthReporter::counter(const std::string& name) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  for (auto& entry : impl_->counters) {
    if (entry.first == name) return entry.second;
  }
  impl_->counters.emplace_back(std::piecewise_construct, std::forward_as_tuple(name),
                               std::forward_as_tuple(0));
  return impl_->counters.back().second;
}

void HealthReporter::run() {
  auto next = std::chrono::steady_clock::now();
  while (!impl_->stop.load()) {
    publish(nullptr);
    next += kHealthPeriod;
    std::this_thread::sleep_until(next);
  }
}

void HealthReporter::publish(const HealthState* state_override) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  HealthMsg& m = impl_->message;
  m.component_name(impl_->component);
  m.tick(tick_.load(std::memory_order_relaxed));
  m.stamp_ns(wall_clock_ns());
  m.sequence_number(++impl_->sequence);
  m.pid(static_cast<int32_t>(getpid()));
  m.state(static_cast<uint8_t>(state_override ? *state_override : impl_->state));
  m.reason(impl_->reason.substr(0, 255));
  auto& out = m.counters();
  out.clear();
  auto add = [&out](const std::string& name, int64_t value) {
    if (value == 0 || out.size() >= kMaxHealthCounters) return;
    lola_msgs::msg::HealthCounter c;
    c.name(name.substr(0, 47));
    c.value(value);
    out.push_back(c);
  };
  for (const auto& entry : impl_->counters)
    add(entry.first, entry.second.load());
  for (const auto& w : impl_->watched) {
    add(w.label + ".deadline_missed", static_cast<int64_t>(w.counters->deadline_missed.load()));
    add(w.label + ".samples_lost", static_cast<int64_t>(w.counters->samples_lost.load()));
    add(w.label + ".liveliness_lost", static_cast<int64_t>(w.counters->liveliness_lost.load()));
    add(w.label + ".incompatible_qos", static_cast<int64_t>(w.counters->incompatible_qos.load()));
    add(w.label + ".write_failures", static_cast<int64_t>(w.counters->write_failures.load()));
  }
  impl_->writer.publish(m);
}

// ---------------------------------------------------------------------------------------
NodeContext::NodeContext(std::string name, const CommonOptions& options, ShutdownSignal& shutdown)
    : name_(std::move(name)), shutdown_(shutdown) {
  ParticipantOptions p;
  p.domain_id = options.domain_id;
  p.qos_file = options.qos_file;
  p.profile = options.participant_profile;
  p.participant_id = options.participant_id;
  p.name = name_;
  p.security = security_from_environment(name_);  // LOLA_SECURITY_DIR (compose --secure)
  participant_ = std::make_unique<Participant>(p);
  health_ = std::make_unique<HealthReporter>(*participant_, name_);
}

NodeContext::~NodeContext() {
  health_.reset();  // its final report needs the participant
  participant_.reset();
}

void NodeContext::announce_ready() {
  if (ready_announced_) return;
  ready_announced_ = true;
  std::fputs("READY\n", stdout);
  std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------
NodeMain::NodeMain(std::string name, std::string summary)
    : name_(std::move(name)), cli_(name_, std::move(summary)) {
  // Block the shutdown signals before any thread exists, so every thread (the middleware's
  // too) inherits the mask and only watch_signals() receives them.
  const sigset_t set = shutdown_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);  // a closed stdout (launcher gone) must not kill us mid-write
  log::set_component(name_);
  cli_.add("--config", "FILE", "YAML parameters of this node", &options_.config_file);
  cli_.add("--domain", "N", "DDS domain id (default: $LOLA_DOMAIN, else 0)", &options_.domain_id);
  cli_.add("--qos", "FILE",
           "Fast DDS QoS profile XML (default: $LOLA_QOS_FILE, else config/qos/lola_qos.xml)",
           &options_.qos_file);
  cli_.add("--log-level", "LEVEL", "error, warn, info or debug (default info)",
           &options_.log_level);
  cli_.add("--transport", "udp|shm",
           "udp: UDP only (default); shm: shared memory between local processes, UDP otherwise",
           &transport_);
  cli_.add("--rt-priority", "N",
           "SCHED_FIFO priority 1-99 for the realtime loop (default 0: normal scheduling)",
           &options_.rt_priority);
}

NodeMain::~NodeMain() {
  stop_signal_thread_.store(true);
  if (signal_thread_.joinable()) signal_thread_.join();
}

int NodeMain::parse_command_line(int argc, char** argv) {
  std::string error;
  switch (cli_.parse(argc, argv, error)) {
    case CommandLine::Status::kHelp:
      std::cout << cli_.usage();
      return 0;
    case CommandLine::Status::kUsageError:
      std::cerr << name_ << ": " << error << "\n" << cli_.usage();
      return 2;
    case CommandLine::Status::kOk:
      break;
  }
  cli_.apply();
  const auto level = log::parse_level(options_.log_level);
  if (!level) {
    std::cerr << name_ << ": --log-level: '" << options_.log_level
              << "' is not one of error, warn, info, debug\n"
              << cli_.usage();
    return 2;
  }
  log::set_level(*level);
  try {
    if (options_.domain_id < 0) options_.domain_id = domain_from_environment();
    options_.participant_id = participant_id_from_environment();
  } catch (const BusError& e) {
    log::error(e.what());
    return 1;
  }
  if (options_.domain_id < 0) options_.domain_id = 0;
  if (options_.domain_id > 232) {
    std::cerr << name_ << ": --domain: " << options_.domain_id << " is not in [0, 232]\n";
    return 2;
  }
  if (transport_ == "shm") {
    options_.participant_profile = topics::kParticipantShm;
  } else if (transport_ != "udp") {
    std::cerr << name_ << ": --transport: '" << transport_ << "' is not one of udp, shm\n";
    return 2;
  }
  if (options_.rt_priority < 0 || options_.rt_priority > 99) {
    std::cerr << name_ << ": --rt-priority: " << options_.rt_priority << " is not in [0, 99]\n";
    return 2;
  }
  if (options_.qos_file.empty()) {
    const char* env = std::getenv("LOLA_QOS_FILE");
    options_.qos_file = (env && *env) ? env : LOLA_DEFAULT_QOS_FILE;
  }
  return -1;
}

int NodeMain::parse(int argc, char** argv) {
  if (const int rc = parse_command_line(argc, argv); rc >= 0) return rc;
  if (!options_.config_file.empty()) {
    log::error(options_.config_file, ": this node takes no config file");
    return 1;
  }
  return apply_time_mode();
}

void NodeMain::add_time_mode_flags(std::string* time_mode, const std::string& lockstep_help,
                                   const std::string& realtime_help) {
  time_mode_ = time_mode;
  cli_.add_switch("--lockstep", lockstep_help, &lockstep_);
  cli_.add_switch("--realtime", realtime_help, &realtime_);
}

int NodeMain::apply_time_mode() {
  if (!time_mode_) return -1;
  if (lockstep_ && realtime_) {
    std::cerr << name_ << ": --lockstep and --realtime exclude each other\n" << cli_.usage();
    return 2;
  }
  if (lockstep_) *time_mode_ = "lockstep";
  if (realtime_) *time_mode_ = "realtime";
  return -1;
}

void NodeMain::watch_signals() {
  const sigset_t set = shutdown_signals();
  const timespec poll{0, 100000000};
  while (!stop_signal_thread_.load()) {
    const int sig = sigtimedwait(&set, nullptr, &poll);
    if ((sig == SIGINT || sig == SIGTERM) && !shutdown_.requested()) {
      log::info(sig == SIGINT ? "SIGINT" : "SIGTERM", ": shutting down");
      shutdown_.request();
    }
  }
}

int NodeMain::run(const std::function<int(NodeContext&)>& body) {
  signal_thread_ = std::thread([this] { watch_signals(); });  // normal priority
  if (options_.rt_priority > 0) {
    // Before the participant exists: the middleware's threads inherit the policy.
    sched_param param{};
    param.sched_priority = options_.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0)
      log::warn("--rt-priority ", options_.rt_priority, ": no realtime scheduling (",
                std::strerror(errno), "); running at normal priority");
    else
      log::info("realtime scheduling: SCHED_FIFO priority ", options_.rt_priority);
  }
  try {
    NodeContext context(name_, options_, shutdown_);
    const int rc = body(context);
    context.health().set_state(HealthState::kStopping);
    return rc;
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
}

}  // namespace lola::bus
