"""The `demo` verb: the paper's push recovery (Fig. 4) on the simulation graph. The robot steps
in place and is pushed at the torso (config/scenarios/push_in_place.yaml: 80 N forward, then
60 N to the left, 0.2 s each; lockstep), once without predictive stabilization and once with
the MPC; then a side-by-side summary a person can read and the plots. And the `probe` verb:
the bus probe graph over each transport and QoS path, a table and a plot."""

import argparse
import json
import os
import subprocess
import time

import graph
import scenario
import supervisor

DEMO_SCENARIO = "push_in_place"
DEMO_MODES = ("off", "mpc")  # the comparison: no predictive stabilization, then the paper's


def run_push_recovery(*, root, bin_dir, runs_dir, domain=None):
    """Plays the demo scenario once per mode through `compose run` and compares the metrics.
    Exit code 0 iff the mpc run passed its scenario (no fall)."""
    top = os.path.join(runs_dir, f"demo-{time.strftime('%Y%m%d-%H%M%S')}")
    runs = []  # (mode, out directory, exit code, metrics or None)
    for mode in DEMO_MODES:
        out = os.path.join(top, mode)
        print(f"[demo] {DEMO_SCENARIO} with stabilizer.mode={mode}", flush=True)
        args = argparse.Namespace(scenario=DEMO_SCENARIO, out=out, realtime=False,
                                  set=[("stabilizer.mode", mode)])
        code = scenario.run(args, root=root, bin_dir=bin_dir, runs_dir=runs_dir, domain=domain)
        runs.append((mode, out, code, _read_metrics(out)))
    print()
    print(_comparison(runs))
    plots = []
    fig4 = _fig4_plot(root, top, runs)
    if fig4:
        plots.append(fig4)
    for mode, out, _, _ in runs:
        plots += [os.path.join(out, n) for n in ("scenario.png", "inclination.png")
                  if os.path.exists(os.path.join(out, n))]
    if plots:
        print("Plots: " + ", ".join(_display(p) for p in plots))
    print(f"Run directories (metrics.json, record.csv, per-component logs): {_display(top)}/{{{','.join(DEMO_MODES)}}}")
    mpc = [r for r in runs if r[0] == "mpc"]
    return 0 if mpc and mpc[0][2] == 0 and mpc[0][3] is not None else 1


def _read_metrics(out):
    try:
        with open(os.path.join(out, "metrics.json"), encoding="utf-8") as stream:
            return json.load(stream)
    except (OSError, ValueError):
        return None


def _fig4_plot(root, top, runs):
    """tools/plot_push.py over the runs that measured something: pushes and inclinations."""
    # The longest run first: its record gives the push panel (an early fall cuts the other's).
    done_runs = sorted([(mode, out, m.get("ticks", 0)) for mode, out, _, m in runs if m is not None],
                       key=lambda r: -r[2])
    done_runs = [(mode, out) for mode, out, _ in done_runs]
    if not done_runs:
        return None
    out = os.path.join(top, "fig4.png")
    tool = os.path.join(root, "tools", "plot_push.py")
    done = subprocess.run(["/usr/bin/python3", tool, *[o for _, o in done_runs],
                           "--labels", ",".join(mode for mode, _ in done_runs), "--out", out],
                          capture_output=True, text=True)
    if done.returncode != 0 or not os.path.exists(out):
        print(f"[demo] no Fig. 4 plot: {done.stderr.strip() or done.stdout.strip()}")
        return None
    return out


def _comparison(runs):
    def cell(m, what):
        if m is None:
            return "no metrics (the run did not get as far as measuring)"
        if what == "result":
            return "recovered (no fall)" if not m.get("fell") else "FELL at %.2f s" % m["fall_time_s"]
        if what == "max":
            return "%.1f deg lateral, %.1f deg sagittal" % (
                m["max_abs_inclination_deg"]["x"], m["max_abs_inclination_deg"]["y"])
        if what == "rms":
            return "%.2f deg lateral, %.2f deg sagittal" % (
                m["rms_inclination_deg"]["x"], m["rms_inclination_deg"]["y"])
        if what == "time":
            return "%.1f s (%d ticks, %d missed)" % (m.get("duration_s", 0), m.get("ticks", 0),
                                                     m.get("missed_ticks", 0))
        if what == "steps":
            p = m.get("foot_placement_error_m", {})
            return "%d touchdowns, up to %.0f mm from the ideal plan (step modification)" % (
                p.get("touchdowns", 0), 1000 * p.get("max", 0))
        return ""
    pushes = []
    for _, _, _, m in runs:
        if m is not None:
            pushes = m.get("pushes", [])
            break
    rows = [("result", "result"), ("max |inclination|", "max"), ("rms inclination", "rms"),
            ("simulated", "time"), ("steps", "steps")]
    width = max(len(label) for label, _ in rows)
    lines = [f"Push recovery while stepping in place, {DEMO_SCENARIO}.yaml (the whole graph over DDS, lockstep):"]
    for p in pushes:
        lines.append("  push: %s N at the %s for %.1f s from t = %.3f s (%.0f N s)" % (
            p["force_N"][:2], p["link"], p["duration_s"], p["start_s"], p.get("impulse_Ns", 0)))
    for mode, _, _, m in runs:
        title = {"off": "stabilizer off (local stabilization only)", "mpc": "predictive stabilizer (MPC)",
                 "heuristic": "capture-point heuristic"}.get(mode, mode)
        lines.append(f"  {title}:")
        lines += [f"    {label:<{width}}  {cell(m, what)}" for label, what in rows]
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
