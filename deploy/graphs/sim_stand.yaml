# The simulator alone: the drives hold the nominal posture (standby until a first command)
# and the robot stands. Watch it with the sim/truth topic, or stop with Ctrl-C.
#   ./deploy/compose up --graph sim_stand
name: sim_stand
description: "lola_sim alone, realtime, drives holding the nominal posture"
vars:
  mode: --realtime   # --lockstep waits for a controller (a device/command writer) to start
components:
  sim:
    executable: lola_sim
    args: [--config, "${root}/config/lola_sim.yaml", "${mode}"]
    ready: {line: READY, timeout_s: 20}
    restart: {policy: on-failure, backoff_s: 0.2, backoff_max_s: 2.0, max_retries: 3}
    required: true
