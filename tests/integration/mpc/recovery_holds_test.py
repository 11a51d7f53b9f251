#!/usr/bin/python3
"""A recovered push stays recovered: config/scenarios/push_in_place.yaml with its forward push
only (80 N at 4.331 s; the lateral one removed) and stabilizer.mode mpc, 14 s, on three seeds
(lola_closed_loop, deterministic): no fall, and the executed CoM back within 1 cm of the plan
laterally over the last second. Before engage.return_omega the CoM modification the engagement
left kept its rate once the mpc disengaged (7 mm/s), drifted 4.7 cm off the plan and the robot
fell at 11.8 s; the demo's lateral push engaged the mpc again and hid it.

usage: recovery_holds_test.py LOLA_CLOSED_LOOP SCENARIO
"""
import csv
import os
import sys
import tempfile

import closed_loop_run

SEEDS = (1, 2, 3)
LAST_TICKS = 1000
MAX_OFFSET_M = 0.01


def main(argv):
    closed_loop, scenario = argv
    failures = []
    with tempfile.TemporaryDirectory() as d:
        for seed in SEEDS:
            def edit(s):
                s["seed"] = seed
                s["stabilizer"] = {"mode": "mpc"}
                s["pushes"] = [p for p in s["pushes"] if p["force_N"][1] == 0]
                s["success"] = {"no_fall": True}

            out = os.path.join(d, f"forward_{seed}.csv")
            s, m = closed_loop_run.run(closed_loop, scenario, edit, d, f"forward_{seed}", ["--out", out])
            if len(s["pushes"]) != 1:
                failures.append(f"the scenario has {len(s['pushes'])} forward pushes, not 1")
            with open(out) as f:
                rows = list(csv.DictReader(f))[-LAST_TICKS:]
            offset = max(abs(float(r["exec_com_y"]) - float(r["plan_com_y"])) for r in rows)
            print(f"[ figures ] seed {seed}: fell {m['fell']} (at {m.get('fall_time_s')} s), "
                  f"max |executed - planned CoM y| over the last second {offset * 1000:.1f} mm")
            if m["fell"]:
                failures.append(f"seed {seed}: fell at {m['fall_time_s']} s")
            elif offset > MAX_OFFSET_M:
                failures.append(f"seed {seed}: the executed CoM is {offset * 1000:.1f} mm off the plan")
    return closed_loop_run.verdict(failures, "the recovery holds on every seed")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
