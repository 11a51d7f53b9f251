"""The `demo` verb: the simulation graph steps in place for 20 s (config/scenarios/
step_in_place.yaml, lockstep), then a summary a person can read and the plots; and the
`probe` verb: the bus probe graph over each transport and QoS path, a table and a plot."""

import argparse
import json
import os
import subprocess
import time

import graph
import scenario
import supervisor

DEMO_SCENARIO = "step_in_place"


def run_walking(*, root, bin_dir, runs_dir, domain=None):
    """Plays the demo scenario through `compose run` and summarises its metrics."""
    out = os.path.join(runs_dir, f"demo-{time.strftime('%Y%m%d-%H%M%S')}")
    args = argparse.Namespace(scenario=DEMO_SCENARIO, out=out, realtime=False, set=[])
    code = scenario.run(args, root=root, bin_dir=bin_dir, runs_dir=runs_dir, domain=domain)
    metrics_file = os.path.join(out, "metrics.json")
    if not os.path.exists(metrics_file):
        print("[demo] no metrics: the run did not get as far as measuring")
        return 1
    with open(metrics_file, encoding="utf-8") as stream:
        m = json.load(stream)
    print()
    print(_walking_summary(m))
    plots = [os.path.join(out, n) for n in ("scenario.png", "inclination.png", "com.png", "feet.png")
             if os.path.exists(os.path.join(out, n))]
    if plots:
        print("Plots: " + ", ".join(_display(p) for p in plots))
    return code


def _walking_summary(m):
    placement = m.get("foot_placement_error_m", {})
    timing = m.get("timing", {})
    latency = timing.get("loop_latency_us", {})
    rows = [
        ("result", "PASSED" if m.get("success") else f"FAILED: {m.get('failure')}"),
        ("fell", "yes, at %.2f s" % m["fall_time_s"] if m.get("fell") else "no"),
        ("simulated time", "%.1f s (%d ticks of 1 ms, %d missed)" % (
            m.get("duration_s", 0), m.get("ticks", 0), m.get("missed_ticks", 0))),
        ("max |inclination|", "%.2f deg lateral, %.2f deg sagittal" % (
            m["max_abs_inclination_deg"]["x"], m["max_abs_inclination_deg"]["y"])),
        ("rms inclination", "%.2f deg lateral, %.2f deg sagittal" % (
            m["rms_inclination_deg"]["x"], m["rms_inclination_deg"]["y"])),
        ("touchdowns", "%d, placed %.1f mm from the plan at most (mean %.1f mm)" % (
            placement.get("touchdowns", 0), 1000 * placement.get("max", 0), 1000 * placement.get("mean", 0))),
        ("CoM travelled", "%.3f m" % m.get("distance_m", 0)),
        ("loop latency", "p50 %.0f us, p99 %.0f us (device/state k -> device/command k+1, wall clock)" % (
            latency.get("p50", 0), latency.get("p99", 0))),
        ("real-time factor", "%.2f (lockstep: as fast as the machine allows)" % timing.get("real_time_factor", 0)),
    ]
    width = max(len(k) for k, _ in rows)
    lines = [f"Stepping in place, {DEMO_SCENARIO}.yaml (simulator, hal, planner, local_stabilizer_ik over DDS):"]
    lines += [f"  {k:<{width}}  {v}" for k, v in rows]
    return "\n".join(lines)

# (transport, qos) runs: the realtime controller path over SHM and UDP, then the reliable
# lockstep path and the plain best-effort reference over SHM, to compare against.
RUNS = (("shm", "realtime"), ("udp", "realtime"), ("shm", "lockstep"), ("shm", "best_effort"))
RESULT_FILE = "probe_result.json"  # written by the ping component (--out in probe.yaml)
SAMPLES_FILE = "probe_samples.csv"  # every measured round trip (--samples in probe.yaml)
PLOT_FILE = "latency.png"


def run_probe(*, root, bin_dir, runs_dir):
    probe_graph = os.path.join(root, "deploy", "graphs", "probe.yaml")
    results = []  # (label, run directory, Outcome, result dict or None)
    for transport, qos in RUNS:
        label = f"{transport}/{qos}"
        loaded = graph.load(probe_graph, {"transport": transport, "qos": qos})
        print(f"[demo] bus probe {label}: {loaded.vars.get('count', '?')} round trips "
              f"at {loaded.vars.get('rate', '?')} Hz", flush=True)
        outcome, run_dir = supervisor.run_graph(loaded, root=root, bin_dir=bin_dir,
                                                runs_dir=runs_dir)
        results.append((label, run_dir, outcome, _read_result(run_dir)))
        if outcome.by_user:  # Ctrl-C stops the whole demo, not just this run
            break
    print()
    print(_table(results))
    print()
    print("Run directories (graph.yaml, compose.log, one log per component, state.json):")
    for label, run_dir, _, _ in results:
        print(f"  {label:<16} {_display(run_dir)}")
    plot = _plot(root, results)
    if plot:
        print(f"Plot of every round trip (over time, and the distribution): {_display(plot)}")
    failed = [r for r in results if r[2].exit_code != 0 or r[3] is None]
    return 1 if failed or len(results) < len(RUNS) else 0


def _plot(root, results):
    """tools/plot_latency.py over the runs that produced samples, into the last run's directory."""
    specs = [f"{label}={os.path.join(run_dir, SAMPLES_FILE)}" for label, run_dir, _, _ in results
             if os.path.exists(os.path.join(run_dir, SAMPLES_FILE))]
    if not specs:
        return None
    out = os.path.join(results[-1][1], PLOT_FILE)
    tool = os.path.join(root, "tools", "plot_latency.py")
    done = subprocess.run(["/usr/bin/python3", tool, out, *specs], capture_output=True, text=True)
    if done.returncode != 0:
        print(f"[demo] no plot: {done.stderr.strip() or done.stdout.strip()}")
        return None
    return out


def _read_result(run_dir):
    try:
        with open(os.path.join(run_dir, RESULT_FILE), encoding="utf-8") as stream:
            return json.load(stream)
    except (OSError, ValueError):
        return None


def _table(results):
    header = ("transport/qos", "rate [Hz]", "sent", "received", "lost",
              "p50 [us]", "p90 [us]", "p99 [us]", "max [us]")
    rows = []
    for transport, run_dir, outcome, result in results:
        if outcome.exit_code != 0 or result is None:
            why = outcome.reason if outcome.exit_code != 0 else f"no {RESULT_FILE}"
            rows.append((transport, f"FAILED: {why} (see {_display(run_dir)})"))
            continue
        rtt = result.get("rtt_us", {})
        rows.append((transport, str(result.get("rate_hz", "?")), str(result.get("sent", "?")),
                     str(result.get("received", "?")), str(result.get("lost", "?")),
                     *(_microseconds(rtt.get(key)) for key in ("p50", "p90", "p99", "max"))))
    widths = [max([len(header[i])] + [len(row[i]) for row in rows if len(row) == len(header)])
              for i in range(len(header))]
    lines = ["Bus probe: round trip ping -> pong -> ping",
             "  ".join(title.rjust(width) if i else title.ljust(width)
                       for i, (title, width) in enumerate(zip(header, widths)))]
    for row in rows:
        if len(row) != len(header):
            lines.append(f"{row[0].ljust(widths[0])}  {row[1]}")
        else:
            lines.append("  ".join(cell.rjust(width) if i else cell.ljust(width)
                                   for i, (cell, width) in enumerate(zip(row, widths))))
    return "\n".join(lines)


def _display(path):
    """Relative to the working directory when below it, else absolute."""
    relative = os.path.relpath(path)
    return path if relative.startswith("..") else relative


def _microseconds(value):
    return f"{value:.1f}" if isinstance(value, (int, float)) else "?"
