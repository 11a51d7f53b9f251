# Two bus probes: ping starts only once pong has printed READY. pong is restarted when it dies.
name: two-probes
description: "compose tests: READY gating, respawn, shutdown"
vars:
  transport: shm
  count: "0"   # 0: ping runs until compose stops it
components:
  pong:
    executable: lola_bus_probe
    args: [--role, pong, --transport, "${transport}"]
    ready: {line: READY, timeout_s: 20}
    restart: {policy: on-failure, backoff_s: 0.1, backoff_max_s: 1.0}
    required: true
  ping:
    executable: lola_bus_probe
    args: [--role, ping, --transport, "${transport}", --count, "${count}",
           --out, "${run_dir}/probe_result.json"]
    depends_on: [pong]
    ready: {line: READY, timeout_s: 20}
    required: true
    exits_graph: true
