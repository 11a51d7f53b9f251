#!/usr/bin/python3
"""The paper's Fig. 7: the inclination error for three MPC horizons.

usage: tools/plot_horizon.py RUN_072 RUN_080 RUN_096 [--labels ...] [--out fig7.png]

RUN_* are run directories of the same push scenario with different stabilizer.horizon_s
(deploy/compose run --set stabilizer.horizon_s=0.72 --out RUN_072, ...). Plotted: the true
upper body inclination about x and about y of each run (the pattern's inclination is 0, so
this is the inclination error), one line per run, labelled with the run's horizon from its
scenario.yaml unless --labels is given. The push is shaded.
"""
import argparse
import os
import sys

import plot_common as pc

TOOL = "plot_horizon"


def default_label(run):
    s = pc.read_scenario(run).get("stabilizer") or {}
    if "horizon_s" in s:
        return f"T_opt = {float(s['horizon_s']):g} s ({s.get('mode', '?')})"
    return os.path.basename(os.path.normpath(run))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="RUN")
    parser.add_argument("--labels", help="comma-separated, one per run")
    parser.add_argument("--out", default="fig7.png")
    args = parser.parse_args(argv)
    labels = pc.labels(args.labels, args.runs, default_label)
    plt = pc.plt
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    series = {"x": [], "y": []}
    fell = []
    for run, label in zip(args.runs, labels):
        t, ix, iy, _ = pc.inclination(run, TOOL)
        fell.append(bool(pc.read_metrics(run, TOOL).get("fell")))
        name = label + pc.fall_label(run, TOOL)
        axes[0].plot(t, ix, label=name)
        axes[1].plot(t, iy, label=name)
        series["x"].append(ix)
        series["y"].append(iy)
    window = pc.push_window(args.runs, TOOL)
    for ax, axis, what in ((axes[0], "x", "about x (lateral)"), (axes[1], "y", "about y (sagittal)")):
        limits = pc.inclination_limits(series[axis], fell)
        if limits:
            ax.set_ylim(*limits)
        ax.set_ylabel(f"inclination error {axis} [deg]")
        ax.set_title(f"upper body inclination error {what}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        if window:
            ax.axvspan(*window, color="0.85", alpha=0.5, linewidth=0, label="push")
    axes[-1].set_xlabel("time t [s]")
    pc.save(fig, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
