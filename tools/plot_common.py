"""Reading run directories for the figure scripts (plot_push.py, plot_horizon.py,
plot_modification.py). A run directory is what `deploy/compose run --out DIR` writes
(metrics.json, record.csv, stabilizer.csv, scenario.yaml) or an envelope run of the
closed_loop backend (metrics.json, closed_loop.csv, envelope_scenario.yaml).
"""
import csv
import io
import json
import math
import os

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported for the scripts)

DEG = 180.0 / math.pi
TICK_S = 0.001


def fail(tool, message):
    raise SystemExit(f"{tool}: {message}")


def read_csv(path, tool, columns=None):
    """{column: [float]} (all columns, or `columns`, which must exist). A last line without its
    newline (record.csv of a recorder killed while writing: lola_record writes whole rows) is
    left out."""
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            text = stream.read()
        with io.StringIO(text[:text.rfind("\n") + 1], newline="") as stream:
            reader = csv.DictReader(stream)
            names = reader.fieldnames or []
            wanted = columns or names
            missing = [c for c in wanted if c not in names]
            if missing:
                fail(tool, f"{path}: missing columns {', '.join(missing)}")
            data = {c: [] for c in wanted}
            for line, row in enumerate(reader, start=2):
                try:
                    for c in wanted:
                        data[c].append(float(row[c]))
                except (TypeError, ValueError):
                    fail(tool, f"{path}:{line}: not a number (a truncated row?)")
    except OSError as error:
        fail(tool, f"{path}: {error.strerror}")
    return data


def read_metrics(run, tool):
    path = os.path.join(run, "metrics.json")
    try:
        with open(path, encoding="utf-8") as stream:
            return json.load(stream)
    except OSError:
        return {}
    except json.JSONDecodeError as error:
        fail(tool, f"{path}: {error}")


def read_scenario(run):
    """The scenario the run played (scenario.yaml of compose run, envelope_scenario.yaml), or {}.
    YAML 1.2 booleans (only true/false): `mode: off` stays the string "off"."""
    import re

    import yaml  # only here: the plots need it for labels alone

    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    Loader.add_implicit_resolver("tag:yaml.org,2002:bool",
                                 re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))
    for name in ("scenario.yaml", "envelope_scenario.yaml"):
        path = os.path.join(run, name)
        if os.path.exists(path):
            with open(path, encoding="utf-8") as stream:
                return yaml.load(stream, Loader=Loader) or {}
    return {}


def inclination(run, tool):
    """(t [s], incl x [deg], incl y [deg], source) of the true inclination of a run."""
    record = os.path.join(run, "record.csv")
    if os.path.exists(record):
        d = read_csv(record, tool, ["time_s", "incl_true_x", "incl_true_y"])
        return d["time_s"], [v * DEG for v in d["incl_true_x"]], [v * DEG for v in d["incl_true_y"]], "record.csv"
    closed = os.path.join(run, "closed_loop.csv")
    if os.path.exists(closed):
        d = read_csv(closed, tool, ["tick", "true_phi_x", "true_phi_y"])
        return ([k * TICK_S for k in d["tick"]], [v * DEG for v in d["true_phi_x"]],
                [v * DEG for v in d["true_phi_y"]], "closed_loop.csv")
    fail(tool, f"{run}: neither record.csv nor closed_loop.csv")


def push_force(run, tool):
    """(t [s], fx [N], fy [N]) of the disturbance: record.csv's push columns (what the
    simulator applied), else the scenario pushes of metrics.json as steps."""
    record = os.path.join(run, "record.csv")
    if os.path.exists(record):
        d = read_csv(record, tool, ["time_s", "push_x", "push_y"])
        if any(d["push_x"]) or any(d["push_y"]):
            return d["time_s"], d["push_x"], d["push_y"]
    pushes = read_metrics(run, tool).get("pushes") or read_scenario(run).get("pushes") or []
    t, fx, fy = [0.0], [0.0], [0.0]
    for p in sorted(pushes, key=lambda p: p["start_s"]):
        start, end = p["start_s"], p["start_s"] + p.get("duration_s", 0.1)
        f = p["force_N"]
        t += [start, start, end, end]
        fx += [0.0, f[0], f[0], 0.0]
        fy += [0.0, f[1], f[1], 0.0]
    return t, fx, fy


def fall_label(run, tool):
    m = read_metrics(run, tool)
    return f", fell at {m['fall_time_s']:.2f} s" if m.get("fell") and m.get("fall_time_s") is not None else ""


def labels(arg, runs, default):
    if arg:
        names = [s.strip() for s in arg.split(",")]
        if len(names) != len(runs):
            raise SystemExit(f"--labels: {len(names)} labels for {len(runs)} runs")
        return names
    return [default(r) for r in runs]


def push_windows(runs, tool):
    """[(start, end)] of every push of the first run that has any, in time order ([] if none)."""
    for run in runs:
        pushes = read_metrics(run, tool).get("pushes") or read_scenario(run).get("pushes") or []
        if pushes:
            return sorted((p["start_s"], p["start_s"] + p.get("duration_s", 0.1)) for p in pushes)
    return []


def push_window(runs, tool):
    """(start, end) of the first push of the first run that has one, or None."""
    windows = push_windows(runs, tool)
    return windows[0] if windows else None


def inclination_limits(series, fell):
    """y limits that keep the runs that did not fall readable (a fallen run's 90 deg would
    flatten them); None (automatic) when all fell."""
    kept = [v for values, f in zip(series, fell) if not f for v in values]
    if not kept or len(kept) == sum(len(v) for v in series):
        return None
    span = max(abs(min(kept)), abs(max(kept)), 0.5)
    return -3.0 * span, 3.0 * span


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(path)
