// Parameters of lola_bus_probe (config/bus_probe.yaml; flags override them).
#pragma once

#include <string>

#include "lola/config/config.hpp"

namespace lola::probe {

struct ProbeConfig {
  std::string role = "ping";  // ping: sends and measures; pong: echoes
  std::string transport =
      "shm";  // shm: builtin transports (SHM between local processes); udp: UDPv4 only
  // realtime: 1 kHz stream writer + newest-sample reader (a realtime controller's path);
  // lockstep: stream writer + reliable reader (lockstep mode, recorders);
  // best_effort: plain best-effort pair, the reference a minimal ping-pong measures.
  std::string qos = "realtime";
  double rate_hz = 1000.0;        // ping send rate [Hz]
  long count = 5000;              // samples to send; 0 = until SIGINT
  long warmup = 100;              // first samples left out of the statistics (discovery, caches)
  double match_timeout_s = 20.0;  // ping: how long to wait for a pong [s]
  double drain_s = 0.5;           // ping: how long to wait for the last echoes after sending [s]
  double stats_period_s = 0.5;    // ping: period of the STAT progress lines [s]
  std::string out;                // ping: JSON result file (empty: none)
  std::string samples;            // ping: CSV of every measured round trip (empty: none)

  template <class V>
  void visit(V& v) {
    v.choice("role", role, {"ping", "pong"}, "ping sends and measures, pong echoes");
    v.choice("transport", transport, {"shm", "udp"}, "shm: builtin (SHM locally), udp: UDPv4 only");
    v.choice("qos", qos, {"realtime", "lockstep", "best_effort"}, "QoS of the probe topics");
    v.field("rate_hz", rate_hz, "send rate [Hz]", config::Range{1.0, 20000.0});
    v.field("count", count, "samples to send, 0 = until SIGINT", config::Range{0, 10000000});
    v.field("warmup", warmup, "samples left out of the statistics", config::Range{0, 1000000});
    v.field("match_timeout_s", match_timeout_s, "wait for a pong [s]", config::Range{0.1, 600.0});
    v.field("drain_s", drain_s, "wait for the last echoes [s]", config::Range{0.0, 60.0});
    v.field("stats_period_s", stats_period_s, "period of STAT lines [s]",
            config::Range{0.05, 60.0});
    v.field("out", out, "JSON result file");
    v.field("samples", samples, "CSV file of the measured round trips (tick, rtt_us)");
  }
};

}  // namespace lola::probe
