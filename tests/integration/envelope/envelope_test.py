#!/usr/bin/python3
"""The quick form of `deploy/compose envelope`: two directions, stabilizer off, a coarse
tolerance. Checks envelope.json's structure, the bisection's monotonicity (a force above the
reported limit fell, the limit itself (or the baseline's 0 N) did not, every run at or below
the limit survived, at each push step), the tolerance, the LIPM bound (positive, finite), that
the output says which stabilizer ran, and that only the runs at a limit keep their per-tick log.

usage: envelope_test.py --backend graph|closed_loop [--push-steps N] [--domain N] [--keep DIR]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DIRECTIONS = [0.0, 90.0]
TOLERANCE_NS = 10.0
DURATION_S = 0.2
SEED = 2  # --seed: each run's scenario has it (the gait scenarios have 1)


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def finite(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def main(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("--backend", required=True, choices=("graph", "closed_loop"))
    parser.add_argument("--push-steps", type=int, default=2)
    parser.add_argument("--domain", type=int)
    parser.add_argument("--keep", help="write the envelope here and keep it")
    args = parser.parse_args(argv)
    out = args.keep or tempfile.mkdtemp(prefix="lola-envelope-")
    command = [os.path.join(ROOT, "deploy", "compose"), "envelope", "--directions-deg",
               ",".join(f"{d:g}" for d in DIRECTIONS), "--stabilizer", "off", "--duration-s", str(DURATION_S),
               "--tolerance-Ns", str(TOLERANCE_NS), "--check-below", "1", "--backend", args.backend, "--push-steps", str(args.push_steps),
               "--seed", str(SEED), "--out", out]
    if args.domain is not None:
        command += ["--domain", str(args.domain)]
    env = dict(os.environ, LOLA_COMPOSE_NO_BUILD="1")
    # The graph always runs its observer: --no-observer there is refused before any run.
    refused = subprocess.run([os.path.join(ROOT, "deploy", "compose"), "envelope", "--backend", "graph",
                              "--no-observer", "--out", os.path.join(out, "refused")],
                             env=env, capture_output=True, text=True, timeout=60)
    check(refused.returncode != 0 and "--no-observer" in refused.stderr,
          f"--backend graph --no-observer: exit {refused.returncode}, {refused.stderr[-300:]!r}")
    started = time.monotonic()
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
    print(done.stdout)
    print(done.stderr, file=sys.stderr)
    print(f"envelope: {time.monotonic() - started:.1f} s wall")
    check(done.returncode == 0, f"compose envelope exited with {done.returncode}")
    check("LIPM bound" in done.stdout and "stabilizer that ran" in done.stdout, "no table on stdout")
    with open(os.path.join(out, "envelope.json"), encoding="utf-8") as stream:
        d = json.load(stream)
    for key in ("gait", "backend", "stabilizer_modes", "directions_deg", "push", "tolerance_Ns", "recovered_deg",
                "timing", "lipm", "results"):
        check(key in d, f"envelope.json has no '{key}'")
    check(d["backend"] == args.backend and d["stabilizer_modes"] == ["off"], "backend or modes")
    check(d.get("seed") == SEED, f"seed {d.get('seed')}")
    check(d.get("closed_loop", {}).get("observer") is True, f"closed_loop {d.get('closed_loop')}: the observer runs by default")
    check(d["directions_deg"] == DIRECTIONS, f"directions {d['directions_deg']}")
    check(d["push"]["duration_s"] == DURATION_S and d["tolerance_Ns"] == TOLERANCE_NS, "push or tolerance")
    t = d["timing"]
    check(t["swing_side"] in ("left", "right"), f"swing side {t['swing_side']}")
    check(t["push_start_s"] >= 3.0 and finite(t["run_duration_s"]), f"timing {t}")
    starts = t["push_starts_s"]
    check(len(starts) == args.push_steps and starts[0] == t["push_start_s"], f"push starts {starts}")
    check(all(abs(b - a - 2 * t["step_time_s"]) < 1e-9 for a, b in zip(starts, starts[1:])), "two steps apart")
    check(d["push"]["starts_s"] == starts and d["push"]["steps"] == args.push_steps, "push steps")
    check(t["run_duration_s"] <= starts[-1] + DURATION_S + 8.5, "runs longer than the last push + 8 s")
    check(os.path.exists(os.path.join(out, "envelope.png")), "no envelope.png")
    check(len(d["results"]) == len(DIRECTIONS), f"{len(d['results'])} results")
    for r in d["results"]:
        name = f"{r.get('stabilizer_mode')} {r.get('direction_deg')} deg"
        for key in ("max_impulse_Ns", "max_force_N", "lowest_fall_force_N", "lipm_bound_Ns", "fraction_of_bound",
                    "monotone", "stabilizer_ran", "runs"):
            check(key in r, f"{name}: no '{key}'")
        check(r["stabilizer_mode"] == "off", name)
        bound = r["lipm_bound_Ns"]
        check(finite(bound) and bound > 0, f"{name}: LIPM bound {bound}")
        check(finite(r["max_impulse_Ns"]) and r["max_impulse_Ns"] >= 0, f"{name}: {r['max_impulse_Ns']}")
        check(abs(r["max_impulse_Ns"] - r["max_force_N"] * DURATION_S) < 1e-9, f"{name}: impulse != force x duration")
        check(abs(r["fraction_of_bound"] - r["max_impulse_Ns"] / bound) < 1e-9, f"{name}: fraction")
        check(isinstance(r["stabilizer_ran"], str) and r["stabilizer_ran"], f"{name}: which stabilizer ran")
        if args.backend == "closed_loop":
            check("no stabilizer output" in r["stabilizer_ran"], f"{name}: {r['stabilizer_ran']}")
        runs = r["runs"]
        check(runs, f"{name}: no runs")
        scenario_file = os.path.join(out, runs[0].get("dir", ""), "envelope_scenario.yaml")  # dir: relative to out
        if os.path.exists(scenario_file):
            with open(scenario_file, encoding="utf-8") as stream:
                check(yaml.safe_load(stream).get("seed") == SEED, f"{scenario_file}: not seed {SEED}")
        else:
            check(False, f"no {scenario_file}")
        for run in runs:
            # the per-tick logs only of the runs at the limit (--keep-logs: all)
            at_limit = run["force_N"] in (r["max_force_N"], r["lowest_fall_force_N"])
            run_dir = os.path.join(out, run.get("dir", ""))
            logs = [f for f in os.listdir(run_dir) if f.endswith(".csv")] if os.path.isdir(run_dir) else []
            check(run.get("log_kept") == at_limit and bool(logs) == at_limit,
                  f"{name}: {run_dir}: log kept {run.get('log_kept')}, logs {logs}, at the limit {at_limit}")
            for key in ("force_N", "impulse_Ns", "fell", "final_inclination_deg", "survived",
                        "max_abs_inclination_deg", "stabilizer"):
                check(key in run, f"{name}: a run without '{key}'")
            check(isinstance(run["fell"], bool) and isinstance(run["survived"], bool), f"{name}: not bools")
            incl = run["max_abs_inclination_deg"]
            check(finite(incl["x"]) and finite(incl["y"]), f"{name}: inclination {incl}")
            # survived: no fall, and upright again at the end of the run
            final = run["final_inclination_deg"]
            check(run["survived"] == (not run["fell"] and final is not None and final < d["recovered_deg"]),
                  f"{name}: survived {run['survived']} with fell {run['fell']}, final {final} deg")
            if not run["fell"]:
                check(finite(final) and final <= max(incl["x"], incl["y"]) + 1e-6, f"{name}: final {final} deg")
        limit = r["max_force_N"]
        above = [run for run in runs if run["force_N"] > limit]
        check(any(not run["survived"] for run in above), f"{name}: every run above {limit} N survived")
        check(all(run["survived"] for run in runs if run["force_N"] <= limit), f"{name}: a failure at or below the limit")
        check(all(run["push_start_s"] in [round(x, 3) for x in starts] for run in runs), f"{name}: push start")
        for force in {run["force_N"] for run in runs if run["force_N"] <= limit}:
            check(sorted(run["push_start_s"] for run in runs if run["force_N"] == force) == [round(x, 3) for x in starts],
                  f"{name}: {force} N survived without a run at each push step")
        if limit > 0:
            check(any(run["force_N"] == limit and run["survived"] for run in runs), f"{name}: the limit was not run")
        else:
            check(t["baseline"]["max_abs_inclination_deg"] is not None, f"{name}: no baseline")
        check((r["lowest_fall_force_N"] - limit) * DURATION_S <= TOLERANCE_NS + 1e-9, f"{name}: not to the tolerance")
        check(r["lowest_fall_force_N"] == min(run["force_N"] for run in runs if not run["survived"]),
              f"{name}: lowest failure")
        check(r["monotone"] is True, f"{name}: not monotone")
        print(f"{name}: {r['max_impulse_Ns']:.1f} N s of a {bound:.1f} N s bound, {len(runs)} runs, "
              f"{r['stabilizer_ran']}")
    if not args.keep:
        shutil.rmtree(out, ignore_errors=True)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
