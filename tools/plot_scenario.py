#!/usr/bin/python3
"""Plots a scenario's per-tick log (lola_scenario's log.csv): inclination, CoM, feet, forces.

usage: tools/plot_scenario.py LOG.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

COLUMNS = ("t_s", "incl_x", "incl_y", "com_x", "com_y", "com_z", "left_x", "left_y", "left_z",
           "right_x", "right_y", "right_z", "left_fz", "right_fz", "push_fx", "push_fy", "fallen")


def read_log(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit(f"{path}: missing columns {missing}")
        data = {c: [] for c in COLUMNS}
        for line, row in enumerate(reader, start=2):
            try:
                for c in COLUMNS:
                    data[c].append(float(row[c]))
            except ValueError:
                raise SystemExit(f"{path}:{line}: not a number")
    if not data["t_s"]:
        raise SystemExit(f"{path}: no rows")
    return data


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    d = read_log(argv[1])
    t = d["t_s"]
    deg = 180.0 / 3.141592653589793
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharex=True)
    ax = axes[0][0]
    ax.plot(t, [v * deg for v in d["incl_x"]], label="about x (lateral)")
    ax.plot(t, [v * deg for v in d["incl_y"]], label="about y (sagittal)")
    ax.set_ylabel("upper body inclination [deg]")
    ax.set_title("inclination (true)")
    ax = axes[0][1]
    ax.plot(t, d["com_x"], label="CoM x")
    ax.plot(t, d["com_y"], label="CoM y")
    ax.plot(t, d["left_y"], "--", label="left sole y")
    ax.plot(t, d["right_y"], "--", label="right sole y")
    ax.set_ylabel("[m]")
    ax.set_title("CoM and feet in the plane")
    ax = axes[1][0]
    ax.plot(t, d["left_fz"], label="left")
    ax.plot(t, d["right_fz"], label="right")
    ax.set_ylabel("vertical contact force [N]")
    ax.set_xlabel("t [s]")
    ax.set_title("contact forces")
    ax = axes[1][1]
    ax.plot(t, d["push_fx"], label="push x")
    ax.plot(t, d["push_fy"], label="push y")
    ax.plot(t, [100 * v for v in d["fallen"]], ":", label="fallen (x100)")
    ax.set_ylabel("[N]")
    ax.set_xlabel("t [s]")
    ax.set_title("disturbance")
    for row in axes:
        for a in row:
            a.grid(True, alpha=0.3)
            a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
