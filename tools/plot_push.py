#!/usr/bin/python3
"""The paper's Fig. 4: the disturbance force and the inclination of runs side by side.

usage: tools/plot_push.py RUN_A [RUN_B ...] [--labels mpc,off] [--out fig4.png]

RUN_* are run directories (deploy/compose run --out DIR; or an envelope run). Top: the push
force x and y over time (record.csv's push columns of the first run, i.e. what the simulator
applied; without a record, the scenario pushes of metrics.json). Below: the true upper body
inclination about x (lateral) and about y (sagittal) of each run, one line per run; a run that
fell says so in the legend, and the y axis is scaled to the runs that did not fall.
Labels default to each run's stabilizer mode (scenario.yaml) or directory name.
"""
import argparse
import os
import sys

import plot_common as pc

TOOL = "plot_push"


def default_label(run):
    s = pc.read_scenario(run).get("stabilizer") or {}
    return s.get("mode") or os.path.basename(os.path.normpath(run))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="RUN")
    parser.add_argument("--labels", help="comma-separated, one per run")
    parser.add_argument("--out", default="fig4.png")
    args = parser.parse_args(argv)
    labels = pc.labels(args.labels, args.runs, default_label)
    plt = pc.plt
    fig, axes = plt.subplots(3, 1, figsize=(10, 8.5), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1.4, 1.4]})
    forced = next((r for r in args.runs if any(pc.push_force(r, TOOL)[1]) or any(pc.push_force(r, TOOL)[2])),
                  args.runs[0])
    t, fx, fy = pc.push_force(forced, TOOL)
    axes[0].plot(t, fx, label="F_x", color="tab:blue")
    axes[0].plot(t, fy, label="F_y", color="tab:red")
    axes[0].set_ylabel("disturbance force [N]")
    axes[0].set_title("disturbance at the upper body (world frame)")
    axes[0].legend(loc="best")
    series = {"x": [], "y": []}
    fell = []
    for run, label in zip(args.runs, labels):
        tr, ix, iy, _ = pc.inclination(run, TOOL)
        m = pc.read_metrics(run, TOOL)
        fell.append(bool(m.get("fell")))
        name = label + pc.fall_label(run, TOOL)
        axes[1].plot(tr, ix, label=name)
        axes[2].plot(tr, iy, label=name)
        series["x"].append(ix)
        series["y"].append(iy)
    for ax, axis, what in ((axes[1], "x", "about x (lateral)"), (axes[2], "y", "about y (sagittal)")):
        limits = pc.inclination_limits(series[axis], fell)
        if limits:
            ax.set_ylim(*limits)
        ax.set_ylabel(f"inclination {axis} [deg]")
        ax.set_title(f"true upper body inclination {what}")
        ax.legend(loc="best")
    windows = pc.push_windows(args.runs, TOOL)  # every push shaded (Fig. 4 has one in x, one in y)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for window in windows:
            ax.axvspan(*window, color="0.85", alpha=0.5, linewidth=0)
    if t:
        axes[-1].set_xlim(min(t), max(t))
    axes[-1].set_xlabel("time t [s]")
    pc.save(fig, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
