# The simulation graph that `deploy/compose run --scenario F` plays a scenario on:
# simulator -> hal -> local_stabilizer_ik -> hal -> simulator, the planner feeding the plan,
# lola_record, which writes the per-tick record.csv of the main signals, and lola_scenario,
# which publishes the scenario's commands and pushes, measures it and ends the graph; the
# observer and the mpc_stabilizer (the scenario's stabilizer.mode, off publishes a zero
# modification) feed the local_stabilizer_ik.
name: sim
description: "simulator, hal, planner, observer, mpc_stabilizer, local_stabilizer_ik, recorder and the scenario player"
vars:                                    # paths relative to the repository root (the components' cwd)
  mode: --lockstep                       # or --realtime
  rt_priority: "0"                       # SCHED_FIFO priority of the 1 kHz loop (compose run --realtime: 20)
  rt_priority_estimation: "0"            # SCHED_FIFO priority of observer and mpc_stabilizer (compose run --realtime: 10, below the loop's)
  sim_config: config/lola_sim.yaml     # compose run: the scenario's (seed, terrain, start_paused)
  scenario: config/scenarios/stand.yaml
  out: runs/sim-graph                    # compose run puts its own output directory here
  stabilizer_mode: "off"                 # compose run: the scenario's stabilizer.mode (off | heuristic | mpc)
  stabilizer_horizon_s: "0.8"            # compose run: the scenario's stabilizer.horizon_s [s]
components:
  sim:
    executable: lola_sim
    args: [--config, "${sim_config}", "${mode}", "--rt-priority=${rt_priority}"]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: never}
    required: true
  hal:
    executable: lola_hal
    args: [--config, "${root}/config/hal.yaml", "${mode}", "--rt-priority=${rt_priority}"]
    depends_on: [sim]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}
    required: true
  planner:
    executable: lola_planner
    args: [--config, "${root}/config/planner.yaml"]
    depends_on: [hal]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}
    required: true
  observer:
    executable: lola_observer
    args: [--config, "${root}/config/observer.yaml", "${mode}", "--rt-priority=${rt_priority_estimation}"]
    depends_on: [planner]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}
    required: false                      # without it: the hal's phi_m
  mpc:
    executable: lola_mpc_stabilizer
    args: [--config, "${root}/config/mpc_stabilizer.yaml", "${mode}", --mode, "${stabilizer_mode}", --horizon-s, "${stabilizer_horizon_s}", "--rt-priority=${rt_priority_estimation}"]
    depends_on: [observer]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}
    required: false                      # without it: w_mod fades back to w_id
  lsik:
    executable: lola_local_stabilizer_ik
    args: [--config, "${root}/config/local_stabilizer_ik.yaml", "${mode}", "--rt-priority=${rt_priority}"]
    depends_on: [planner]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: on-failure, backoff_s: 0.1, max_retries: 3}
    required: true
  record:
    executable: lola_record
    # A recorder behind the simulator on a loaded machine works off the backlog at the stop
    # (components/record/README.md): up to 10 s, within the 12 s compose gives it before SIGTERM.
    args: [--out, "${out}", --drain-max-s, "10"]
    stop_timeout_s: 12
    depends_on: [sim]
    ready: {line: READY, timeout_s: 30}
    restart: {policy: never}
    required: false
  scenario:
    executable: lola_scenario
    args: [--scenario, "${scenario}", --out, "${out}", --sim-paused]
    depends_on: [lsik, record, mpc]
    ready: {line: READY, timeout_s: 60}
    restart: {policy: never}
    required: true
    exits_graph: true
