# The bus probe (lola_bus_probe): pong echoes every sample that ping sends, ping measures the
# round trip and writes its figures to probe_result.json (and every sample to probe_samples.csv)
# in the run directory.
#   ./deploy/compose up --graph probe --var transport=udp --var count=20000
name: probe
description: "Round-trip latency of the Fast DDS bus: ping -> pong -> ping, DeviceState-sized"
vars:
  transport: shm   # shm or udp
  qos: realtime    # realtime, lockstep or best_effort (tools/bus_probe/README.md)
  rate: "1000"     # samples per second
  count: "5000"    # round trips; 0 = until Ctrl-C
components:
  pong:
    executable: lola_bus_probe
    args: [--role, pong, --transport, "${transport}", --qos-profile, "${qos}"]
    ready: {line: READY, timeout_s: 15}
    restart: {policy: on-failure, backoff_s: 0.1, backoff_max_s: 2.0, max_retries: 3}
    required: true
  ping:
    executable: lola_bus_probe
    args: [--role, ping, --transport, "${transport}", --qos-profile, "${qos}", --rate, "${rate}",
           --count, "${count}", --out, "${run_dir}/probe_result.json",
           --samples, "${run_dir}/probe_samples.csv"]
    depends_on: [pong]
    ready: {line: READY, timeout_s: 15}   # READY once it is matched with the pong
    required: true
    exits_graph: true   # the graph ends when ping has sent its samples
