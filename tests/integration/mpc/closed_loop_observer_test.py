#!/usr/bin/python3
"""lola_closed_loop runs the observer in the one-process loop, as the graph runs it (the
default; --no-observer leaves it out). config/scenarios/push_in_place.yaml with mpc, once as
it is and once with --no-observer (deterministic): with the observer the robot does not fall,
every row after the first 0.5 s carries a finite estimate (z, zdot, d of both directions), and
the inclination the controllers used is closer to the truth than the hal's phi_m of the run
without it (RMS over the run, per axis). With --no-observer the estimate columns stay empty
(NaN). --observer with --no-observer, or --observer-config with --no-observer, is refused
(exit 2, naming the flags).

usage: closed_loop_observer_test.py LOLA_CLOSED_LOOP SCENARIO
"""
import csv
import math
import os
import subprocess
import sys
import tempfile

import closed_loop_run

EST = ("est_z_sag", "est_z_lat", "est_zd_sag", "est_zd_lat", "est_d_sag", "est_d_lat")
SETTLE_TICKS = 500


def run(closed_loop, scenario, workdir, observer):
    """The scenario as it is, with the observer (the default) or --no-observer: (metrics, CSV rows)."""
    name = "observer" if observer else "raw"
    out = os.path.join(workdir, f"{name}.csv")
    _, metrics = closed_loop_run.run(closed_loop, scenario, lambda s: None, workdir, name,
                                     ["--out", out] + ([] if observer else ["--no-observer"]))
    with open(out) as f:
        return metrics, list(csv.DictReader(f))


def rms_error(rows, axis):
    e = [(float(r[f"phi_{axis}"]) - float(r[f"true_phi_{axis}"])) ** 2 for r in rows[SETTLE_TICKS:]]
    return math.sqrt(sum(e) / len(e))


def main(argv):
    closed_loop, scenario = argv
    failures = []
    with tempfile.TemporaryDirectory() as d:
        m_obs, with_obs = run(closed_loop, scenario, d, True)
        m_raw, without = run(closed_loop, scenario, d, False)
    incl = m_obs["max_abs_inclination_deg"]
    print(f"[ figures ] with the observer: fell {m_obs['fell']}, max inclination x {incl['x']:.2f} / "
          f"y {incl['y']:.2f} deg; without: fell {m_raw['fell']}")
    if m_obs["fell"]:
        failures.append(f"with the observer the robot fell at {m_obs['fall_time_s']} s")
    missing = [r["tick"] for r in with_obs[SETTLE_TICKS:] if not all(math.isfinite(float(r[c])) for c in EST)]
    if missing:
        failures.append(f"with the observer {len(missing)} rows without a finite estimate, the first at tick {missing[0]}")
    if any(math.isfinite(float(r[c])) for r in without for c in EST):
        failures.append("with --no-observer a row carries an estimate")
    for flags, named in ((["--observer", "--no-observer"], "--observer and --no-observer"),
                         (["--no-observer", "--observer-config", scenario], "--observer-config with --no-observer")):
        done = subprocess.run([closed_loop, "--scenario", scenario] + flags, capture_output=True, text=True)
        if done.returncode != 2 or named not in done.stderr:
            failures.append(f"{' '.join(flags)}: exit {done.returncode}, stderr {done.stderr[-300:]!r}")
    for axis in ("x", "y"):
        used, raw = rms_error(with_obs, axis), rms_error(without, axis)
        print(f"[ figures ] inclination about {axis}: RMS error {math.degrees(used):.4f} deg used with the "
              f"observer, {math.degrees(raw):.4f} deg phi_m without it")
        if not used < raw:
            failures.append(f"about {axis}: the estimate's RMS error {used:.6f} rad is not below phi_m's {raw:.6f}")
    if failures:
        print("\n".join(failures))
        return 1
    print("the observer runs in the closed loop and its estimate is what the controllers use")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
