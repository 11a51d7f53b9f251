#!/usr/bin/python3
"""The paper's Fig. 7 ordering: for one push (config/scenarios/fig7_push.yaml), the max
inclination in the pushed direction with a 0.96 s horizon <= with 0.8 s <= with 0.72 s, and no
fall, on each of three seeds (the sensor noise). lola_closed_loop (the controllers and the
simulator in one process, deterministic).

usage: fig7_order_test.py LOLA_CLOSED_LOOP SCENARIO
"""
import sys
import tempfile

import closed_loop_run

HORIZONS = (0.72, 0.8, 0.96)
SEEDS = (1, 2, 3)


def max_inclination(closed_loop, scenario, horizon, seed, workdir):
    def edit(s):
        s["stabilizer"]["horizon_s"] = horizon
        s["seed"] = seed

    s, m = closed_loop_run.run(closed_loop, scenario, edit, workdir, f"fig7_{horizon}_{seed}")
    force = s["pushes"][0]["force_N"]
    # A push along x tilts about y (the metrics' "y"), one along y about x.
    key = "y" if abs(force[0]) >= abs(force[1]) else "x"
    return m["fell"], m["max_abs_inclination_deg"][key]


def main(argv):
    closed_loop, scenario = argv
    failures = []
    with tempfile.TemporaryDirectory() as d:
        for seed in SEEDS:
            results = {h: max_inclination(closed_loop, scenario, h, seed, d) for h in HORIZONS}
            for h in HORIZONS:
                print(f"[ figures ] seed {seed}, horizon {h} s: fell {results[h][0]}, "
                      f"max inclination {results[h][1]:.3f} deg")
            failures += [f"seed {seed}, horizon {h} s: the robot fell" for h in HORIZONS if results[h][0]]
            a, b, c = (results[h][1] for h in HORIZONS)
            if not c <= b <= a:
                failures.append(f"seed {seed}: not ordered: 0.96 s {c:.3f} <= 0.8 s {b:.3f} <= 0.72 s {a:.3f} deg fails")
    return closed_loop_run.verdict(failures, "Fig. 7 ordering holds on every seed")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
