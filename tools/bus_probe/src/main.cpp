// lola_bus_probe: round-trip latency of the bus with the project's own QoS profiles and
// generated types. `--role pong` echoes every sample of rt/lola/probe/ping on
// rt/lola/probe/pong; `--role ping` sends DeviceState-sized samples at a fixed rate
// (absolute-time sleep), stamps them with CLOCK_MONOTONIC and measures when the echo is
// back. Both roles run on one machine, so the clock is shared.
//
// stdout: READY once matched, STAT progress lines, a result block at the end.
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "latency_stats.hpp"
#include "lola/bus/endpoints.hpp"
#include "lola/bus/node.hpp"
#include "lola/bus/periodic.hpp"
#include "lola_msgs/msg/DeviceStatePubSubTypes.h"
#include "probe_config.hpp"

namespace {

using lola::bus::NodeContext;
using lola::bus::WaitResult;
using lola::probe::ProbeConfig;
using ProbeType = lola_msgs::msg::DeviceStatePubSubType;
using ProbeSample = lola_msgs::msg::DeviceState;

const char* writer_profile(const ProbeConfig& c) {
  return c.qos == "best_effort" ? lola::bus::profiles::kBestEffort : lola::bus::profiles::kStream;
}
const char* reader_profile(const ProbeConfig& c) {
  if (c.qos == "best_effort") return lola::bus::profiles::kBestEffort;
  return c.qos == "lockstep" ? lola::bus::profiles::kStream : lola::bus::profiles::kStreamLatest;
}

int run_pong(NodeContext& ctx, const ProbeConfig& config) {
  lola::bus::Writer<ProbeType> echo(ctx.participant(), lola::bus::topics::kProbePong,
                                    writer_profile(config));
  auto& echoed = ctx.health().counter("echoed");
  // Echo from the middleware's receive thread: the probe measures the bus, not a wake-up.
  lola::bus::CallbackReader<ProbeType> ping(
      ctx.participant(), lola::bus::topics::kProbePing,
      [&](const ProbeSample& sample) {
        echo.publish(sample);
        echoed.fetch_add(1, std::memory_order_relaxed);
        ctx.health().set_tick(sample.tick());
      },
      reader_profile(config));
  ctx.health().watch("ping", ping.counters());
  ctx.health().watch("pong", echo.counters());
  ctx.health().set_state(lola::bus::HealthState::kOk);
  ctx.announce_ready();  // a server: ready once its endpoints exist
  while (!ctx.shutdown().wait_for(std::chrono::seconds(1))) {
  }
  return 0;
}

/// Round-trip times indexed by sample tick; the receiver thread writes, the sender reads.
class RttLog {
 public:
  explicit RttLog(std::size_t capacity) : rtt_ns_(capacity, -1) {}
  void record(uint64_t tick, int64_t rtt_ns) {
    std::lock_guard<std::mutex> lock(mutex_);
    int64_t& slot = rtt_ns_[tick % rtt_ns_.size()];
    if (slot < 0) ++received_;
    slot = rtt_ns;
  }
  uint64_t received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  /// RTTs of ticks [first, last) in tick order; lost samples are absent.
  std::vector<std::pair<uint64_t, int64_t>> window(uint64_t first, uint64_t last) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::pair<uint64_t, int64_t>> out;
    out.reserve(last - first);
    for (uint64_t t = first; t < last; ++t) {
      const int64_t v = rtt_ns_[t % rtt_ns_.size()];
      if (v >= 0) out.emplace_back(t, v);
    }
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<int64_t> rtt_ns_;
  uint64_t received_ = 0;
};

void write_result(const ProbeConfig& c, uint64_t sent, uint64_t received,
                  const lola::probe::LatencySummary& s, uint64_t late_sends) {
  std::printf(
      "bus probe result: transport %s, qos %s, %.0f Hz, %llu samples (first %ld left out)\n"
      "  sent %llu  received %llu  lost %llu  late sends %llu\n"
      "  round trip [us]: p50 %.1f  p90 %.1f  p99 %.1f  max %.1f  (mean %.1f, %zu samples)\n",
      c.transport.c_str(), c.qos.c_str(), c.rate_hz, static_cast<unsigned long long>(sent),
      c.warmup, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(received),
      static_cast<unsigned long long>(sent - received), static_cast<unsigned long long>(late_sends),
      s.p50_us, s.p90_us, s.p99_us, s.max_us, s.mean_us, s.samples);
  std::fflush(stdout);
  if (c.out.empty()) return;
  std::ofstream out(c.out);
  out << "{\"transport\": \"" << c.transport << "\", \"qos\": \"" << c.qos
      << "\", \"rate_hz\": " << c.rate_hz << ", \"sent\": " << sent
      << ", \"received\": " << received << ", \"lost\": " << (sent - received)
      << ", \"late_sends\": " << late_sends << ", \"warmup\": " << c.warmup
      << ", \"rtt_us\": {\"p50\": " << s.p50_us << ", \"p90\": " << s.p90_us
      << ", \"p99\": " << s.p99_us << ", \"max\": " << s.max_us << ", \"mean\": " << s.mean_us
      << ", \"samples\": " << s.samples << "}}\n";
  if (!out) throw std::runtime_error(c.out + ": cannot write the result file");
}

int run_ping(NodeContext& ctx, const ProbeConfig& config) {
  const bool forever = config.count == 0;
  RttLog log(forever ? (1u << 16) : static_cast<std::size_t>(config.count));
  lola::bus::Writer<ProbeType> ping(ctx.participant(), lola::bus::topics::kProbePing,
                                    writer_profile(config));
  // Timestamp echoes on the receive thread, as the pong echoes: no extra wake-up measured.
  lola::bus::CallbackReader<ProbeType> echo(
      ctx.participant(), lola::bus::topics::kProbePong,
      [&](const ProbeSample& s) { log.record(s.tick(), lola::bus::monotonic_ns() - s.stamp_ns()); },
      reader_profile(config));
  ctx.health().watch("ping", ping.counters());
  ctx.health().watch("pong", echo.counters());

  const bool matched =
      lola::bus::wait_until([&] { return ping.matched() > 0 && echo.matched() > 0; },
                            std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::duration<double>(config.match_timeout_s)),
                            ctx.shutdown());
  if (ctx.shutdown().requested()) return 0;
  if (!matched) {
    lola::log::error("no pong matched within ", config.match_timeout_s, " s on domain ",
                     ctx.participant().domain_id());
    return 1;
  }
  ctx.health().set_state(lola::bus::HealthState::kOk);
  ctx.announce_ready();

  ProbeSample sample{};
  lola::bus::PeriodicTimer timer(
      std::chrono::nanoseconds(static_cast<int64_t>(1e9 / config.rate_hz)));
  const auto stats_every =
      static_cast<uint64_t>(std::max(1.0, config.stats_period_s * config.rate_hz));
  uint64_t sent = 0;
  while (!ctx.shutdown().requested() && (forever || sent < static_cast<uint64_t>(config.count))) {
    timer.wait_next();
    sample.tick(sent);
    sample.stamp_ns(lola::bus::monotonic_ns());
    ping.publish(sample);
    ctx.health().set_tick(sent);
    ++sent;
    if (sent % stats_every == 0) {
      std::printf("STAT sent=%llu received=%llu\n", static_cast<unsigned long long>(sent),
                  static_cast<unsigned long long>(log.received()));
      std::fflush(stdout);
    }
  }
  // The last echoes are still on their way.
  lola::bus::wait_until([&] { return log.received() >= sent; },
                        std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::duration<double>(config.drain_s)),
                        ctx.shutdown());
  const uint64_t received = log.received();
  const uint64_t window = forever ? std::min<uint64_t>(sent, 1u << 16) : sent;
  const uint64_t first = std::min<uint64_t>(sent, std::max<uint64_t>(sent - window, config.warmup));
  const auto measured = log.window(first, sent);
  std::vector<int64_t> rtt_ns;
  rtt_ns.reserve(measured.size());
  for (const auto& m : measured)
    rtt_ns.push_back(m.second);
  write_result(config, sent, received, lola::probe::summarize(std::move(rtt_ns)), timer.overruns());
  if (!config.samples.empty()) {
    std::ofstream csv(config.samples);
    csv << "tick,rtt_us\n";
    for (const auto& [tick, ns] : measured)
      csv << tick << "," << static_cast<double>(ns) / 1000.0 << "\n";
    if (!csv) throw std::runtime_error(config.samples + ": cannot write the samples file");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lola::bus::NodeMain node("lola_bus_probe",
                           "Measures the bus round-trip latency with the project's QoS and types.\n"
                           "Run one --role pong and one --role ping on the same domain.");
  ProbeConfig config;
  node.cli().add("--role", "ping|pong", "probe side", &config.role);
  node.cli().add("--transport", "shm|udp", "shm: builtin transports, udp: UDPv4 only",
                 &config.transport);
  node.cli().add("--qos-profile", "realtime|lockstep|best_effort", "QoS of the probe topics",
                 &config.qos);
  node.cli().add("--rate", "HZ", "send rate (default 1000)", &config.rate_hz);
  node.cli().add("--count", "N", "samples to send, 0 = until SIGINT (default 5000)", &config.count);
  node.cli().add("--warmup", "N", "samples left out of the statistics (default 100)",
                 &config.warmup);
  node.cli().add("--out", "FILE", "write the result as JSON", &config.out);
  node.cli().add("--samples", "FILE", "write every measured round trip as CSV", &config.samples);
  if (const int rc = node.parse(argc, argv, config); rc >= 0) return rc;
  // Flags bypass the file's checks: validate the merged result the same way.
  try {
    lola::config::load_node(lola::config::parse_yaml(lola::config::to_yaml(config), "command line"),
                            "command line", config);
  } catch (const lola::config::ConfigError& e) {
    lola::log::error(e.what());
    return 2;
  }
  node.set_participant_profile(config.transport == "shm" ? lola::bus::profiles::kParticipantShm
                                                         : lola::bus::profiles::kParticipant);
  return node.run([&](NodeContext& ctx) {
    return config.role == "pong" ? run_pong(ctx, config) : run_ping(ctx, config);
  });
}
