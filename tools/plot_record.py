#!/usr/bin/python3
"""Plots a recorder log (lola_record's DIR/record.csv) against the plan.

usage: tools/plot_record.py DIR

Writes into DIR:
  inclination.png  true vs. measured upper body inclination, about x and about y
  com.png          planned vs. actual CoM, x and y
  feet.png         planned vs. actual sole centre x, y, z of both feet
  forces.png       vertical foot forces: simulator contact force and measured (FTS)
Exit code 1 (with a message) when DIR/record.csv is missing, unreadable or has no rows. A last
line without its newline (a recorder killed while writing) is ignored.
"""
import csv
import io
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

DEG = 180.0 / math.pi
COLUMNS = (["time_s", "plan_revision", "incl_true_x", "incl_true_y", "incl_meas_x", "incl_meas_y",
            "sensors_tick", "fts_force_l_z", "fts_force_r_z", "force_l_true_z", "force_r_true_z"]
           + [f"com_{src}_{a}" for src in ("plan", "true") for a in "xy"]
           + [f"foot_{side}_{src}_{a}" for side in "lr" for src in ("plan", "true") for a in "xyz"])


def complete_lines(path):
    """The file as a text stream of its complete lines: a last line without its '\\n' is a write
    cut by a killed recorder (lola_record writes whole rows; components/record/README.md) and is
    left out, with a note on stderr."""
    with open(path, newline="") as f:
        text = f.read()
    cut = text.rfind("\n") + 1
    if cut < len(text):
        print(f"plot_record: {path}: ignoring a partial last line ({len(text) - cut} bytes: "
              "the recorder was killed while writing)", file=sys.stderr)
    return io.StringIO(text[:cut], newline="")


def read_record(path):
    """The columns of COLUMNS as lists of floats; SystemExit with a message on a problem."""
    if not os.path.isfile(path):
        raise SystemExit(f"plot_record: {path}: no such file (run lola_record --out DIR first)")
    try:
        with complete_lines(path) as f:
            reader = csv.DictReader(f)
            missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise SystemExit(f"plot_record: {path}: not a record.csv, missing columns "
                                 f"{', '.join(missing)}")
            data = {c: [] for c in COLUMNS}
            for line, row in enumerate(reader, start=2):
                try:
                    for c in COLUMNS:
                        data[c].append(float(row[c]))
                except (TypeError, ValueError):
                    raise SystemExit(f"plot_record: {path}:{line}: not a number (a truncated row?)")
    except OSError as error:
        raise SystemExit(f"plot_record: {path}: {error.strerror}")
    if not data["time_s"]:
        raise SystemExit(f"plot_record: {path}: no rows (did the simulator run while it recorded?)")
    return data


def masked(values, valid):
    """values where valid, NaN elsewhere (a gap in the line instead of a drop to 0)."""
    return [v if ok else math.nan for v, ok in zip(values, valid)]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(path)


def plot_inclination(d, out):
    t = d["time_s"]
    have_sensors = [k >= 0 for k in d["sensors_tick"]]
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for ax, axis, name in ((axes[0], "x", "about x (lateral, roll)"),
                           (axes[1], "y", "about y (sagittal, pitch)")):
        # measured first, thin: sensor noise would hide the true line
        ax.plot(t, masked([v * DEG for v in d[f"incl_meas_{axis}"]], have_sensors),
                color="tab:orange", linewidth=0.6, alpha=0.6, label="measured (hal)")
        ax.plot(t, [v * DEG for v in d[f"incl_true_{axis}"]], color="tab:blue", linewidth=1.4,
                label="true (simulator)")
        ax.set_ylabel(f"inclination {axis} [deg]")
        ax.set_title(f"upper body inclination {name}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
    axes[-1].set_xlabel("sim time t [s]")
    save(fig, os.path.join(out, "inclination.png"))


def plot_com(d, out):
    t = d["time_s"]
    have_plan = [r >= 0 for r in d["plan_revision"]]
    fig, axes = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
    for ax, axis, name in ((axes[0], "x", "forward"), (axes[1], "y", "left")):
        ax.plot(t, masked(d[f"com_plan_{axis}"], have_plan), "--", label="planned (w_id)")
        ax.plot(t, d[f"com_true_{axis}"], label="actual (simulator)")
        ax.set_ylabel(f"CoM {axis} [m]")
        ax.set_title(f"centre of mass {axis} ({name}), world frame")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
    axes[-1].set_xlabel("sim time t [s]")
    save(fig, os.path.join(out, "com.png"))


def plot_feet(d, out):
    t = d["time_s"]
    have_plan = [r >= 0 for r in d["plan_revision"]]
    fig, axes = plt.subplots(3, 1, figsize=(11, 9), sharex=True)
    for ax, axis in zip(axes, "xyz"):
        for side, name, color in (("l", "left", "tab:blue"), ("r", "right", "tab:red")):
            ax.plot(t, masked(d[f"foot_{side}_plan_{axis}"], have_plan), "--", color=color,
                    label=f"{name} planned")
            ax.plot(t, d[f"foot_{side}_true_{axis}"], color=color, alpha=0.7,
                    label=f"{name} actual")
        ax.set_ylabel(f"sole centre {axis} [m]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", ncol=2)
    axes[0].set_title("sole centres, planned vs. actual, world frame")
    axes[-1].set_xlabel("sim time t [s]")
    save(fig, os.path.join(out, "feet.png"))


def plot_forces(d, out):
    t = d["time_s"]
    have_sensors = [k >= 0 for k in d["sensors_tick"]]
    fig, ax = plt.subplots(1, 1, figsize=(11, 4.5))
    for side, name, color in (("l", "left", "tab:blue"), ("r", "right", "tab:red")):
        ax.plot(t, masked(d[f"fts_force_{side}_z"], have_sensors), "--", color=color,
                linewidth=0.7, alpha=0.6, label=f"{name} measured (FTS, sole frame)")
        ax.plot(t, d[f"force_{side}_true_z"], color=color, label=f"{name} contact (simulator)")
    ax.set_ylabel("vertical foot force [N]")
    ax.set_xlabel("sim time t [s]")
    ax.set_title("vertical foot forces")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", ncol=2)
    save(fig, os.path.join(out, "forces.png"))


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 0 if len(argv) == 2 else 2
    out = argv[1]
    d = read_record(os.path.join(out, "record.csv"))
    plot_inclination(d, out)
    plot_com(d, out)
    plot_feet(d, out)
    plot_forces(d, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
