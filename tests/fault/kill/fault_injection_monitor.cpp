// lola_fault_monitor: what the fault-injection suite (deploy/launcher/faults.py) measures on
// the bus of a running graph, as CSV files in --out DIR:
//   joint_command.csv   every rt/lola/control/joint_command sample (local_stabilizer_ik's
//                       output, before the hal's checks and clamps): the wall-clock receive
//                       time, tick, state_tick, sequence number, mode and the 24 positions
//   device_command.csv  the same for rt/lola/device/command (what the hal forwarded, or its
//                       own extrapolate / hold / damp commands)
//   health.csv          every rt/lola/health sample: component, pid, sequence number, state,
//                       tick, reason and its counters as name=value;...
// Readers are RELIABLE (each topic's default profile), so a gap in a file is a gap on the
// bus, not a sample this process dropped. The files are flushed every 100 ms, so a monitor
// killed with SIGKILL loses at most that much. SIGINT/SIGTERM: flush, close, exit 0.
#include <time.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include "lola/bus/endpoints.hpp"
#include "lola/bus/node.hpp"
#include "lola/bus/topics.hpp"
#include "lola_msgs/msg/HealthPubSubTypes.h"
#include "lola_msgs/msg/JointCommandPubSubTypes.h"

namespace {

using namespace std::chrono_literals;

int64_t wall_ns() {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<int64_t>(now.tv_sec) * 1000000000LL + now.tv_nsec;
}

class CsvFile {
 public:
  CsvFile(const std::filesystem::path& path, const std::string& header) : path_(path.string()) {
    stream_.open(path_, std::ios::out | std::ios::trunc | std::ios::binary);
    stream_ << header << '\n';
  }
  bool ok() const { return static_cast<bool>(stream_); }
  const std::string& path() const { return path_; }
  std::ofstream& stream() { return stream_; }

 private:
  std::string path_;
  std::ofstream stream_;
};

std::string joint_command_header() {
  std::string header = "recv_ns,tick,state_tick,sequence,mode";
  for (int j = 0; j < 24; ++j)
    header += ",q" + std::to_string(j);
  return header;
}

// Reasons are free text: keep the CSV one line per sample and one field per reason.
std::string csv_text(const std::string& text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (const char c : text) {
    if (c == '"') {
      out += "\"\"";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

class Monitor {
 public:
  Monitor(lola::bus::NodeContext& ctx, const std::filesystem::path& out)
      : ctx_(ctx),
        joint_command_(out / "joint_command.csv", joint_command_header()),
        device_command_(out / "device_command.csv", joint_command_header()),
        health_(out / "health.csv", "recv_ns,component,pid,sequence,state,tick,reason,counters") {}

  bool files_ok() const { return joint_command_.ok() && device_command_.ok() && health_.ok(); }

  int run() {
    using namespace lola_msgs::msg;
    namespace topics = lola::bus::topics;
    health_in_ = std::make_unique<lola::bus::CallbackReader<HealthPubSubType>>(
        ctx_.participant(), topics::kHealth, [this](const Health& m) { on_health(m); });
    joint_command_in_ = std::make_unique<lola::bus::CallbackReader<JointCommandPubSubType>>(
        ctx_.participant(), topics::kJointCommand,
        [this](const JointCommand& m) { on_command(m, joint_command_); });
    device_command_in_ = std::make_unique<lola::bus::CallbackReader<JointCommandPubSubType>>(
        ctx_.participant(), topics::kDeviceCommand,
        [this](const JointCommand& m) { on_command(m, device_command_); });
    ctx_.health().watch("joint_command", joint_command_in_->counters());
    ctx_.health().watch("device_command", device_command_in_->counters());
    ctx_.health().watch("health", health_in_->counters());
    ctx_.health().set_state(lola::bus::HealthState::kOk);
    ctx_.announce_ready();
    while (!ctx_.shutdown().wait_for(100ms))
      flush();
    // No callback after this.
    device_command_in_.reset();
    joint_command_in_.reset();
    health_in_.reset();
    flush();
    if (!files_ok()) {
      lola::log::error("writing the monitor's files failed");
      return 1;
    }
    return 0;
  }

 private:
  void on_command(const lola_msgs::msg::JointCommand& m, CsvFile& file) {
    const int64_t received = wall_ns();
    std::lock_guard<std::mutex> lock(mutex_);
    std::ofstream& s = file.stream();
    s << received << ',' << m.tick() << ',' << m.state_tick() << ',' << m.sequence_number() << ','
      << static_cast<unsigned>(m.mode());
    char number[32];
    for (const double q : m.position()) {
      std::snprintf(number, sizeof number, ",%.9g", q);
      s << number;
    }
    s << '\n';
  }

  void on_health(const lola_msgs::msg::Health& m) {
    const int64_t received = wall_ns();
    std::string counters;
    for (const auto& c : m.counters()) {
      if (!counters.empty()) counters += ';';
      counters += std::string(c.name().c_str()) + "=" + std::to_string(c.value());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    health_.stream() << received << ',' << m.component_name().c_str() << ',' << m.pid() << ','
                     << m.sequence_number() << ',' << static_cast<unsigned>(m.state()) << ','
                     << m.tick() << ',' << csv_text(m.reason().c_str()) << ',' << csv_text(counters)
                     << '\n';
  }

  void flush() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (CsvFile* file : {&joint_command_, &device_command_, &health_})
      file->stream().flush();
  }

  lola::bus::NodeContext& ctx_;
  std::mutex mutex_;  // guards the files (three receive callbacks and the flush loop)
  CsvFile joint_command_;
  CsvFile device_command_;
  CsvFile health_;
  std::unique_ptr<lola::bus::CallbackReader<lola_msgs::msg::HealthPubSubType>> health_in_;
  std::unique_ptr<lola::bus::CallbackReader<lola_msgs::msg::JointCommandPubSubType>>
      joint_command_in_;
  std::unique_ptr<lola::bus::CallbackReader<lola_msgs::msg::JointCommandPubSubType>>
      device_command_in_;
};

}  // namespace

int main(int argc, char** argv) {
  lola::bus::NodeMain node(
      "lola_fault_monitor",
      "Writes every rt/lola/control/joint_command, rt/lola/device/command and rt/lola/health\n"
      "sample with its wall-clock receive time to DIR/joint_command.csv, device_command.csv and\n"
      "health.csv (the fault-injection suite's measurements, tests/fault/README.md).");
  std::string out_dir;
  node.cli().add("--out", "DIR", "output directory (created if missing); required", &out_dir);
  if (const int rc = node.parse(argc, argv); rc >= 0) return rc;
  if (out_dir.empty()) {
    lola::log::error("--out DIR is required");
    return 2;
  }
  std::error_code error;
  std::filesystem::create_directories(out_dir, error);
  if (error) {
    lola::log::error(out_dir, ": cannot create the directory (", error.message(), ")");
    return 1;
  }
  return node.run([&](lola::bus::NodeContext& ctx) {
    Monitor monitor(ctx, out_dir);
    if (!monitor.files_ok()) {
      lola::log::error(out_dir, ": cannot write the monitor's files");
      return 1;
    }
    return monitor.run();
  });
}
