#!/usr/bin/python3
"""The paper's Figs. 5 and 6: the CoM modification, executed and predicted, and the feet's.

usage: tools/plot_modification.py RUN [--out fig5_6.png] [--every N] [--from S] [--to S]

RUN is a run directory of deploy/compose run (record.csv and stabilizer.csv of lola_record).
Top row (Fig. 5), x and y: the executed CoM modification Delta x_b ("total", record.csv
com_offset) and the single optimizations' predicted Delta x_b trajectories ("single"), one
thin line per stabilizer output (every N-th with --every).
Bottom row (Fig. 6): the executed modification of the left and right sole (record.csv
foot_offset_l/r, the offset of each sole from w_id) and the CoM's, x and y.

The predictions are an approximation: stabilizer.csv has the solve's u grid (CoM acceleration
modification, the T frame, step u_step_s), not its predicted states. Each row's u is
integrated twice with explicit Euler (the MPC's own integrator) from the *executed* offset and
velocity offset (record.csv com_offset, com_velocity_offset) at the row's apply_tick -- not from
the state the solver predicted for that tick -- and rotated into the world frame by the row's
frame_yaw. A prediction therefore starts exactly on the executed line; where it leaves it, the
next solves changed the plan.
"""
import argparse
import csv
import math
import os
import sys

import plot_common as pc

TOOL = "plot_modification"
RECORD_COLUMNS = (["tick", "time_s", "modification_tick"]
                  + [f"com_offset_{a}" for a in "xy"] + [f"com_velocity_offset_{a}" for a in "xy"]
                  + [f"foot_offset_{s}_{a}" for s in "lr" for a in "xy"])


def read_stabilizer(path):
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path, newline="", encoding="utf-8") as stream:
        for line, r in enumerate(csv.DictReader(stream), start=2):
            try:
                rows.append({"apply_tick": int(r["apply_tick"]), "mode": int(r["mode"]),
                             "frame_yaw": float(r["frame_yaw"]), "h": float(r["u_step_s"]),
                             "u_x": [float(v) for v in r["u_x"].split(";") if v],
                             "u_y": [float(v) for v in r["u_y"].split(";") if v]})
            except (KeyError, TypeError, ValueError):
                pc.fail(TOOL, f"{path}:{line}: not a stabilizer.csv row")
    return rows


def predict(row, x0, v0):
    """[(t offset [s], dx, dy)]: u integrated twice (explicit Euler) from x0, v0 (world)."""
    c, s = math.cos(row["frame_yaw"]), math.sin(row["frame_yaw"])
    h = row["h"]
    x, v = list(x0), list(v0)
    out = [(0.0, x[0], x[1])]
    for i, (ux, uy) in enumerate(zip(row["u_x"], row["u_y"])):
        a = (c * ux - s * uy, s * ux + c * uy)
        x = [x[k] + h * v[k] for k in (0, 1)]
        v = [v[k] + h * a[k] for k in (0, 1)]
        out.append(((i + 1) * h, x[0], x[1]))
    return out


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("run", metavar="RUN")
    parser.add_argument("--out", default="fig5_6.png")
    parser.add_argument("--every", type=int, default=0, help="plot every N-th prediction (default: at most 80)")
    parser.add_argument("--from", dest="t_from", type=float, help="time window start [s] (default: push - 0.5 s)")
    parser.add_argument("--to", dest="t_to", type=float, help="time window end [s] (default: push end + 3 s)")
    args = parser.parse_args(argv)
    record = pc.read_csv(os.path.join(args.run, "record.csv"), TOOL, RECORD_COLUMNS)
    t = record["time_s"]
    if not t:
        pc.fail(TOOL, f"{args.run}/record.csv: no rows")
    index = {int(k): i for i, k in enumerate(record["tick"])}
    window = pc.push_window([args.run], TOOL)
    t_from = args.t_from if args.t_from is not None else (window[0] - 0.5 if window else t[0])
    t_to = args.t_to if args.t_to is not None else (window[1] + 3.0 if window else t[-1])
    stabilizer = [r for r in read_stabilizer(os.path.join(args.run, "stabilizer.csv"))
                  if r["apply_tick"] in index and t_from <= t[index[r["apply_tick"]]] <= t_to]
    active = [r for r in stabilizer if r["mode"] != 0 and (any(r["u_x"]) or any(r["u_y"]))]
    every = args.every or max(1, math.ceil(len(active) / 80))
    plt = pc.plt
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharex=True)
    inside = [i for i, ti in enumerate(t) if t_from <= ti <= t_to]
    tw = [t[i] for i in inside]
    for col, axis in enumerate("xy"):
        ax = axes[0][col]
        for n, r in enumerate(active[::every]):
            i = index[r["apply_tick"]]
            path = predict(r, (record["com_offset_x"][i], record["com_offset_y"][i]),
                           (record["com_velocity_offset_x"][i], record["com_velocity_offset_y"][i]))
            ax.plot([t[i] + p[0] for p in path], [1000 * p[1 + col] for p in path], color="tab:gray",
                    linewidth=0.6, alpha=0.7, label="single (predicted)" if n == 0 else None)
        ax.plot(tw, [1000 * record[f"com_offset_{axis}"][i] for i in inside], color="tab:blue", linewidth=2,
                label="total (executed)")
        ax.set_ylabel(f"CoM modification {axis} [mm]")
        ax.set_title(f"CoM modification {axis}" + ("" if active else " (no stabilizer output recorded)"))
        ax.legend(loc="best")
        ax = axes[1][col]
        for side, name, color in (("l", "left foot", "tab:green"), ("r", "right foot", "tab:red")):
            ax.plot(tw, [1000 * record[f"foot_offset_{side}_{axis}"][i] for i in inside], color=color, label=name)
        ax.plot(tw, [1000 * record[f"com_offset_{axis}"][i] for i in inside], color="tab:blue", linewidth=1.2,
                label="CoM")
        ax.set_ylabel(f"modification {axis} [mm]")
        ax.set_title(f"legs and CoM, {axis} (world frame)")
        ax.legend(loc="best")
        ax.set_xlabel("time t [s]")
    for ax in (a for row in axes for a in row):
        ax.grid(True, alpha=0.3)
        ax.set_xlim(t_from, t_to)
        if window:
            ax.axvspan(*window, color="0.85", alpha=0.5, linewidth=0)
    pc.save(fig, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
