#!/usr/bin/python3
"""Walking with the predictive stabilizer: config/scenarios/walk_forward.yaml (0.3 m/s, 20 s)
with stabilizer.mode mpc on three seeds (lola_closed_loop, deterministic): no fall, |inclination|
below 5 deg, at least 4.5 m. Without u_gate (components/mpc_stabilizer/README.md, "Walking with the
stabilizer") every seed fell after 5-8 s.

usage: walk_mpc_test.py LOLA_CLOSED_LOOP SCENARIO
"""
import sys
import tempfile

import closed_loop_run

SEEDS = (1, 2, 3)
MAX_INCLINATION_DEG = 5.0
MIN_DISTANCE_M = 4.5


def walk(closed_loop, scenario, seed, workdir):
    def edit(s):
        s["seed"] = seed
        s["stabilizer"] = {"mode": "mpc"}
        # The scenario's 5 m is the off mode's; mpc's steps come out ~4 % shorter (4.7-4.9 m).
        s["success"] = {"no_fall": True, "max_inclination_deg": MAX_INCLINATION_DEG,
                        "min_distance_m": MIN_DISTANCE_M}

    return closed_loop_run.run(closed_loop, scenario, edit, workdir, f"walk_mpc_{seed}")[1]


def main(argv):
    closed_loop, scenario = argv
    failures = []
    with tempfile.TemporaryDirectory() as d:
        for seed in SEEDS:
            m = walk(closed_loop, scenario, seed, d)
            incl = m["max_abs_inclination_deg"]
            print(f"[ figures ] seed {seed}: fell {m['fell']}, distance {m['distance_m']:.2f} m, "
                  f"max inclination x {incl['x']:.2f} / y {incl['y']:.2f} deg")
            if not m["success"]:
                failures.append(f"seed {seed}: {m['failure']}")
    return closed_loop_run.verdict(failures, "mpc walks on every seed")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
