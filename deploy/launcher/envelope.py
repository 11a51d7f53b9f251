"""The `envelope` verb: the largest push each stabilizer mode survives, per direction.

For every direction and stabilizer mode a bisection over the push force finds the largest
impulse (force x duration) the robot survived, to a tolerance. Survived: it did not fall
(metrics.json `fell`) and it stood up again: its true |inclination| over the run's last
RECOVERED_WINDOW_S stays below --recovered-deg. A robot still leaning 30 deg and falling when the
run ends (3 s after the push) is not a survival (measured: runs at the limit of mpc and of the
heuristic that counted as survived before). The push acts horizontally at the torso,
`direction` degrees from +x towards +y, and starts `phase` step times after a liftoff in steady
state (the first liftoff at least 3 s after the first one). Beside each result: the LIPM capturability bound for the same robot,
timing and step limits (tools/envelope/lipm_bound.py; deploy/README.md derives it).

Step timing (deploy/README.md, "compose envelope"): predicted from the configs -- the scenario
player stamps its gait command with tick t0 + 1, the planner starts the plan replan_lead_s
later, the first liftoff comes start_weight_shift_s after that, then one every step time --
and checked on a baseline run without a push (graph: the planned contacts of record.csv;
closed_loop: the planned swing height leaving 0), which also gives the swing foot's side.

Backends: `graph` plays each run with `compose run` (lockstep over the bus, the stabilizer
process when the graph has one), `closed_loop` with build/bin/lola_closed_loop (one process,
no bus, no stabilizer process: much faster, for tuning). Which stabilizer actually ran is read
from each run's output (stabilizer.csv; metrics.json) and reported, never assumed.
"""

import collections
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import yaml

import scenario

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "envelope"))
import lipm_bound  # noqa: E402

TICK_S = 0.001
GAITS = {"step_in_place": "step_in_place.yaml", "walk": "walk_forward.yaml"}
MODES = ("off", "heuristic", "mpc")
MODE_NAMES = {0: "off", 1: "heuristic", 2: "mpc"}
STEADY_AFTER_S = 3.0      # the push comes after at least this much stepping
MAX_FORCE_N = 5000.0      # the scenario schema's limit
LIFTOFF_CHECK_TICKS = {"graph": 2, "closed_loop": 20}  # planned contacts vs swing height onset
RECOVERED_WINDOW_S = 0.2  # the end of a run whose inclination tells whether it stood up again
CHECK_ROUNDS = 4          # re-bisections after a failure below the limit (--check-below)


class EnvelopeError(Exception):
    pass


# --- configuration --------------------------------------------------------------------------

def _load_yaml(path):
    with open(path, encoding="utf-8") as stream:
        return yaml.load(stream, Loader=scenario._Yaml12Loader) or {}


def robot_and_gait(root, bin_dir, gait_name):
    """(lipm_bound.Robot, lipm_bound.Gait, planner timing, base scenario) from the files the
    runs use: lola_model (mass, nominal CoM height), config/robot/lola.yaml (sole),
    config/planner.yaml (timing, limits, LIPM height), the gait's scenario (step time, speed)."""
    model = subprocess.run([os.path.join(bin_dir, "lola_model"), "--json"], capture_output=True, text=True)
    if model.returncode != 0:
        raise EnvelopeError(f"lola_model --json failed: {(model.stderr or model.stdout).strip()}")
    model = json.loads(model.stdout)
    robot_yaml = _load_yaml(os.path.join(root, "config", "robot", "lola.yaml"))
    planner_yaml = _load_yaml(os.path.join(root, "config", "planner.yaml"))
    planner = planner_yaml.get("planner", {})
    timing, limits, lipm = planner.get("timing", {}), planner.get("limits", {}), planner.get("lipm", {})
    base = _load_yaml(os.path.join(root, "config", "scenarios", GAITS[gait_name]))
    gait = base.get("gait", {})
    step_time = float(gait.get("step_time_s", timing.get("step_time_s", 0.8)))
    height = float(lipm.get("com_height_m", 0.0)) or float(model["nominal"]["com"][2])
    robot = lipm_bound.Robot(mass_kg=float(model["total_mass"]), com_height_m=height,
                             gravity=float(lipm.get("gravity", 9.81)),
                             sole_length_m=float(robot_yaml["sole"]["length"]),
                             sole_width_m=float(robot_yaml["sole"]["width"]))
    velocity = gait.get("velocity", [0, 0, 0]) if gait.get("mode") == "walk" else [0, 0, 0]
    g = lipm_bound.Gait(step_time_s=step_time,
                        double_support_ratio=float(timing.get("double_support_ratio", 0.2)),
                        nominal_step_x_m=float(velocity[0]) * step_time,
                        lateral_distance_m=float(limits.get("lateral_distance_m", 0.18)),
                        max_step_forward_m=float(limits.get("max_step_forward_m", 0.45)),
                        max_step_backward_m=float(limits.get("max_step_backward_m", 0.20)),
                        min_lateral_distance_m=float(limits.get("min_lateral_distance_m", 0.14)),
                        max_lateral_distance_m=float(limits.get("max_lateral_distance_m", 0.32)))
    plan = {"replan_lead_s": float(planner_yaml.get("replan_lead_s", 0.25)),
            "start_weight_shift_s": float(timing.get("start_weight_shift_s", 0.8))}
    return robot, g, plan, base


def predicted_liftoff_tick(plan, step_time_s):
    """The liftoff the push phase counts from, ticks after the scenario start t0: the gait
    command is stamped t0 + 1, the plan starts replan_lead_s later, the first liftoff follows
    start_weight_shift_s after that, then one per step; the first one >= STEADY_AFTER_S after
    the first liftoff."""
    first = 1 + round(plan["replan_lead_s"] / TICK_S) + round(plan["start_weight_shift_s"] / TICK_S)
    step = round(step_time_s / TICK_S)
    n = math.ceil(STEADY_AFTER_S / step_time_s - 1e-9)
    return first, first + n * step


# --- one run --------------------------------------------------------------------------------

def _scenario_document(base, args, seed, mode, duration_s, push):
    doc = {"description": f"compose envelope: {args.gait}, stabilizer {mode}"
                          + (f", push {push['force_N']} N" if push else ", baseline"),
           "duration_s": round(duration_s, 3),
           "seed": seed,
           "gait": base["gait"],
           "terrain": {"kind": "flat"},
           "stabilizer": {"mode": mode, "horizon_s": args.horizon_s},
           "success": {"no_fall": True}}
    if push:
        doc["pushes"] = [push]
    return doc


def _run(ctx, name, mode, push):
    """Plays one scenario; returns its metrics plus what the stabilizer did."""
    out = os.path.join(ctx["out"], "runs", name)
    shutil.rmtree(out, ignore_errors=True)  # nothing of an earlier envelope in the same --out
    os.makedirs(out)
    scenario_file = os.path.join(out, "envelope_scenario.yaml")
    with open(scenario_file, "w", encoding="utf-8") as stream:
        # a run ends after_push_s after its push's end (the baseline: after the last push step's)
        duration_s = (push["start_s"] + push["duration_s"] + ctx["args"].after_push_s) if push else ctx["duration_s"]
        yaml.safe_dump(_scenario_document(ctx["base"], ctx["args"], ctx["seed"], mode, duration_s, push), stream,
                       sort_keys=False, default_flow_style=None)
    started = time.monotonic()
    if ctx["args"].backend == "closed_loop":
        log = os.path.join(out, "closed_loop.csv")
        command = [os.path.join(ctx["bin_dir"], "lola_closed_loop"), "--scenario", scenario_file, "--out", log]
        if getattr(ctx["args"], "mpc_config", None):
            command += ["--mpc-config", ctx["args"].mpc_config]
        if getattr(ctx["args"], "lsik_config", None):
            command += ["--lsik-config", ctx["args"].lsik_config]
        if not getattr(ctx["args"], "observer", True):
            command += ["--no-observer"]
        if getattr(ctx["args"], "observer_config", None):
            command += ["--observer-config", ctx["args"].observer_config]
        done = subprocess.run(command, capture_output=True, text=True)
        with open(os.path.join(out, "closed_loop.err"), "w", encoding="utf-8") as stream:
            stream.write(done.stderr)
        try:
            metrics = json.loads(done.stdout)
        except json.JSONDecodeError:
            raise EnvelopeError(f"{name}: lola_closed_loop exited with {done.returncode} and no metrics; "
                                f"see {out}/closed_loop.err") from None
        with open(os.path.join(out, "metrics.json"), "w", encoding="utf-8") as stream:
            stream.write(done.stdout)
    else:
        command = ["/usr/bin/python3", os.path.join(ctx["root"], "deploy", "launcher", "compose.py"), "run",
                   "--scenario", scenario_file, "--out", out, "--no-plots",
                   "--runs-dir", os.path.join(ctx["out"], "graph-runs")]
        if ctx["domain"] is not None:
            command += ["--domain", str(ctx["domain"])]
        path = os.path.join(out, "metrics.json")
        for attempt in (1, 2):  # once more if the graph did not get as far as measuring
            with open(os.path.join(out, "compose.out"), "a", encoding="utf-8") as stream:
                subprocess.run(command, stdout=stream, stderr=subprocess.STDOUT, env=ctx["env"])
            if os.path.exists(path):
                break
            print(f"[envelope] {name}: no metrics.json (attempt {attempt}); see {out}/compose.out", flush=True)
        else:
            raise EnvelopeError(f"{name}: the run wrote no metrics.json twice; see {out}/compose.out")
        with open(path, encoding="utf-8") as stream:
            metrics = json.load(stream)
    return {"metrics": metrics, "stabilizer": stabilizer_ran(out, metrics, ctx["args"].backend),
            "dir": out, "wall_s": time.monotonic() - started}


def stabilizer_ran(run_dir, metrics, backend):
    """What the run's output says the stabilizer did: 'mpc (41 outputs)', 'no stabilizer
    output', ... (stabilizer.csv of lola_record; a `stabilizer` object in metrics.json)."""
    reported = metrics.get("stabilizer") if isinstance(metrics, dict) else None
    if isinstance(reported, dict):
        count = next((reported[k] for k in ("outputs", "solves", "calls", "count") if reported.get(k)), 0)
        if count:
            return f"{reported.get('mode', '?')} ({count} outputs)"
    path = os.path.join(run_dir, "stabilizer.csv")
    if os.path.exists(path):
        with open(path, newline="", encoding="utf-8") as stream:
            modes = {}
            for row in csv.DictReader(stream):
                name = MODE_NAMES.get(int(row["mode"]), row["mode"])
                modes[name] = modes.get(name, 0) + 1
        if modes:
            return ", ".join(f"{m} ({n} outputs)" for m, n in sorted(modes.items()))
    if backend == "closed_loop":
        return "no stabilizer output (none reported in lola_closed_loop's metrics)"
    return "no stabilizer output"


def final_inclination_deg(run_dir, backend):
    """The largest true |inclination| (either axis) over the run's last RECOVERED_WINDOW_S [deg]
    (closed_loop.csv true_phi_x/y, log.csv incl_x/y: radians); None without a log."""
    name, columns = (("closed_loop.csv", ("true_phi_x", "true_phi_y")) if backend == "closed_loop"
                     else ("log.csv", ("incl_x", "incl_y")))
    path = os.path.join(run_dir, name)
    if not os.path.exists(path):
        return None
    last = collections.deque(maxlen=int(round(RECOVERED_WINDOW_S / TICK_S)))
    with open(path, newline="", encoding="utf-8") as stream:
        for row in csv.DictReader(stream):
            last.append(max(abs(float(row[c])) for c in columns))
    return math.degrees(max(last)) if last else None


def _liftoffs(run_dir, backend):
    """[(tick, side)] of the planned liftoffs of a baseline run."""
    found = []
    if backend == "graph":
        with open(os.path.join(run_dir, "record.csv"), newline="", encoding="utf-8") as stream:
            previous = None
            for row in csv.DictReader(stream):
                contact = (row["contact_plan_l"] == "1", row["contact_plan_r"] == "1")
                if previous:
                    for f, side in enumerate(("left", "right")):
                        if previous[f] and not contact[f] and int(row["plan_revision"]) >= 0:
                            found.append((int(row["tick"]), side))
                previous = contact
    else:
        with open(os.path.join(run_dir, "closed_loop.csv"), newline="", encoding="utf-8") as stream:
            previous = None
            for row in csv.DictReader(stream):
                up = (float(row["plan_left_z"]) > 0.0, float(row["plan_right_z"]) > 0.0)
                if previous:
                    for f, side in enumerate(("left", "right")):
                        if up[f] and not previous[f]:
                            found.append((int(row["tick"]), side))
                previous = up
    return found


# --- the verb -------------------------------------------------------------------------------

def run(args, *, root, bin_dir, runs_dir, domain):
    directions = _numbers(args.directions_deg, "--directions-deg")
    modes = [m.strip() for m in args.stabilizer.split(",") if m.strip()]
    bad = [m for m in modes if m not in MODES]
    if bad or not modes:
        raise EnvelopeError(f"--stabilizer: {','.join(bad) or 'nothing'} is not one of {', '.join(MODES)}")
    if not 0.0 <= args.phase < 1.0:
        raise EnvelopeError("--phase: must be in [0, 1) (a share of the step time)")
    if not 0.001 <= args.duration_s <= 1.0:
        raise EnvelopeError("--duration-s: must be in [0.001, 1] s")
    if args.tolerance_Ns <= 0:
        raise EnvelopeError("--tolerance-Ns: must be > 0")
    if not args.recovered_deg > 0:
        raise EnvelopeError("--recovered-deg: must be > 0")
    if args.check_below < 0:
        raise EnvelopeError("--check-below: must be >= 0")
    if not 1 <= args.push_steps <= 10:
        raise EnvelopeError("--push-steps: must be in 1..10")
    if getattr(args, "seed", None) is not None and args.seed < 0:
        raise EnvelopeError("--seed: must be >= 0")
    if not getattr(args, "observer", True) and args.backend != "closed_loop":
        raise EnvelopeError("--no-observer: only with --backend closed_loop (the graph runs its observer)")
    if getattr(args, "observer_config", None) and not getattr(args, "observer", True):
        raise EnvelopeError("--observer-config: not with --no-observer")
    for flag, name in (("--mpc-config", "mpc_config"), ("--lsik-config", "lsik_config"),
                       ("--observer-config", "observer_config")):
        path = getattr(args, name, None)
        if not path:
            continue
        if args.backend != "closed_loop":
            raise EnvelopeError(f"{flag}: only with --backend closed_loop (the graph reads config/)")
        if not os.path.isfile(path):
            raise EnvelopeError(f"{flag}: {path}: no such file")
        setattr(args, name, os.path.abspath(path))
    out = os.path.abspath(args.out or os.path.join(runs_dir, f"envelope-{time.strftime('%Y%m%d-%H%M%S')}"))
    os.makedirs(out, exist_ok=True)
    robot, gait, plan, base = robot_and_gait(root, bin_dir, args.gait)
    first, liftoff = predicted_liftoff_tick(plan, gait.step_time_s)
    step_ticks = round(gait.step_time_s / TICK_S)
    push_start_tick = liftoff + round(args.phase * step_ticks)
    # --push-steps: the same push after the liftoffs of the same foot that follow, two steps apart
    last_push_tick = push_start_tick + 2 * step_ticks * (args.push_steps - 1)
    seed = args.seed if getattr(args, "seed", None) is not None else base.get("seed", 1)
    ctx = {"args": args, "root": root, "bin_dir": bin_dir, "out": out, "domain": domain, "base": base,
           "seed": seed, "duration_s": last_push_tick * TICK_S + args.duration_s + args.after_push_s,
           "env": dict(os.environ, LOLA_COMPOSE_NO_BUILD="1", LOLA_BIN_DIR=bin_dir)}
    observer = " without the observer" if not getattr(args, "observer", True) else ""
    print(f"[envelope] {args.gait}, backend {args.backend}{observer}, stabilizer {','.join(modes)}, directions "
          f"{','.join(f'{d:g}' for d in directions)} deg, seed {seed}; results in {scenario._display(out)}",
          flush=True)

    # the baseline: no push; the step timing checked against it
    baseline = _run(ctx, "baseline", modes[0], None)
    if baseline["metrics"].get("fell"):
        raise EnvelopeError(f"the baseline run without a push fell (see {baseline['dir']})")
    liftoffs = _liftoffs(baseline["dir"], args.backend)
    if not liftoffs:
        raise EnvelopeError(f"no planned liftoff in the baseline run ({baseline['dir']})")
    nearest = min(liftoffs, key=lambda l: abs(l[0] - liftoff))
    offset = nearest[0] - liftoff
    timing_note = "predicted from the configs, confirmed by the baseline's planned " + (
        "contacts (record.csv)" if args.backend == "graph" else "swing height (closed_loop.csv)")
    if args.backend == "closed_loop" and 0 <= offset <= LIFTOFF_CHECK_TICKS["closed_loop"]:
        pass  # the swing height leaves 0 (5 decimals) a few ticks after the liftoff
    elif abs(offset) > LIFTOFF_CHECK_TICKS[args.backend]:
        print(f"[envelope] warning: the baseline's liftoff is at tick {nearest[0]}, the configs predict "
              f"{liftoff}; using the baseline's", flush=True)
        if args.backend == "graph":
            liftoff = nearest[0]
            push_start_tick = liftoff + round(args.phase * step_ticks)
            timing_note = "from the baseline's planned contacts (record.csv); the configs predicted otherwise"
    swing_side = nearest[1]
    push_start_s = push_start_tick * TICK_S
    push_starts_s = [round(push_start_s + 2 * k * step_ticks * TICK_S, 3) for k in range(args.push_steps)]
    push = lipm_bound.Push(phase=args.phase, duration_s=args.duration_s, swing_side=swing_side)
    timing = {"method": timing_note, "first_liftoff_tick": first, "liftoff_tick": liftoff,
              "step_time_s": gait.step_time_s, "swing_side": swing_side, "push_start_s": push_start_s,
              "push_starts_s": push_starts_s,
              "run_duration_s": ctx["duration_s"],
              "baseline": {"max_abs_inclination_deg": baseline["metrics"].get("max_abs_inclination_deg"),
                           "stabilizer": baseline["stabilizer"]}}
    print(f"[envelope] push {args.duration_s:g} s at t = {', '.join(f'{t:.3f}' for t in push_starts_s)} s ({args.phase:g} step after the "
          f"liftoff of the {swing_side} foot at tick {liftoff}); runs of {ctx['duration_s']:.2f} s; baseline "
          f"{baseline['wall_s']:.1f} s wall, stabilizer: {baseline['stabilizer']}", flush=True)

    bounds = {d: lipm_bound.max_impulse(math.radians(d), robot, gait, push) for d in directions}
    results = []
    for mode in modes:
        for d in directions:
            entry = _bisect(ctx, mode, d, bounds[d], push_starts_s)
            results.append(entry)
            print(f"[envelope] {mode:9s} {d:6g} deg: {entry['max_impulse_Ns']:.1f} N s "
                  f"({entry['fraction_of_bound']:.2f} of the LIPM bound {bounds[d]:.1f} N s), "
                  f"{len(entry['runs'])} runs; {entry['stabilizer_ran']}", flush=True)
    document = {
        "gait": args.gait, "backend": args.backend, "stabilizer_modes": modes, "directions_deg": directions,
        "seed": seed,
        # closed_loop: what lola_closed_loop ran with (None: config/'s files; the graph reads config/)
        "closed_loop": {"observer": bool(getattr(args, "observer", True)),
                        "mpc_config": getattr(args, "mpc_config", None),
                        "lsik_config": getattr(args, "lsik_config", None),
                        "observer_config": getattr(args, "observer_config", None)},
        "push": {"duration_s": args.duration_s, "phase": args.phase, "link": "torso",
                 "start_s": push_start_s, "starts_s": push_starts_s, "steps": args.push_steps,
                 "horizontal": True},
        "tolerance_Ns": args.tolerance_Ns, "recovered_deg": args.recovered_deg,
        "check_below": args.check_below, "timing": timing,
        "lipm": dict(lipm_bound.describe(robot, gait, push),
                     bound_Ns={f"{d:g}": bounds[d] for d in directions},
                     curve=[[a, lipm_bound.max_impulse(math.radians(a), robot, gait, push)]
                            for a in range(0, 361, 5)]),
        "results": results,
    }
    path = os.path.join(out, "envelope.json")
    with open(path, "w", encoding="utf-8") as stream:
        json.dump(document, stream, indent=2)
        stream.write("\n")
    print()
    print(table(document))
    plot = _plot(root, path, os.path.join(out, "envelope.png"))
    print()
    print(f"[envelope] {scenario._display(path)}" + (f", {scenario._display(plot)}" if plot else ""))
    return 0


def _bisect(ctx, mode, direction, bound, push_starts_s):
    """The largest force survived at every push start of push_starts_s (one push per run)."""
    args = ctx["args"]
    c, s = math.cos(math.radians(direction)), math.sin(math.radians(direction))
    runs = []
    outcome = {}  # force -> survived at every push step

    def attempt(force):
        for k, start_s in enumerate(push_starts_s):
            name = f"{mode}_{direction:g}deg_{force:.1f}N" + (f"_step{k + 1}" if len(push_starts_s) > 1 else "")
            push = {"start_s": round(start_s, 3), "duration_s": args.duration_s,
                    "force_N": [round(force * c, 6), round(force * s, 6), 0.0], "link": "torso",
                    "offset_m": [0.0, 0.0, 0.0]}
            r = _run(ctx, name, mode, push)
            m = r["metrics"]
            fell = bool(m.get("fell"))
            final = None if fell else final_inclination_deg(r["dir"], args.backend)
            survived = not fell and final is not None and final < args.recovered_deg
            runs.append({"force_N": force, "impulse_Ns": force * args.duration_s, "push_start_s": push["start_s"],
                         "fell": fell, "final_inclination_deg": final, "survived": survived,
                         "fall_time_s": m.get("fall_time_s"),
                         "max_abs_inclination_deg": m.get("max_abs_inclination_deg"),
                         "stabilizer": r["stabilizer"], "dir": os.path.relpath(r["dir"], ctx["out"]),
                         "wall_s": round(r["wall_s"], 2)})
            if not survived:  # the later push steps need not be tried
                outcome[force] = False
                return False
        outcome[force] = True
        return True

    survived, fell = 0.0, None   # the baseline (0 N) survived
    force = args.start_force_N or max(0.5 * bound / args.duration_s, 2.0 * args.tolerance_Ns / args.duration_s)
    force = min(force, MAX_FORCE_N)
    while fell is None:
        if attempt(force):
            survived = force
            if force >= MAX_FORCE_N:
                break
            force = min(2.0 * force, MAX_FORCE_N)
        else:
            fell = force
    def narrow(survived, fell):
        while fell is not None and (fell - survived) * args.duration_s > args.tolerance_Ns:
            middle = 0.5 * (survived + fell)
            if attempt(middle):
                survived = middle
            else:
                fell = middle
        return survived, fell

    survived, fell = narrow(survived, fell)
    # The bisection assumes that a larger push is never easier. It is not always so (measured:
    # mpc at 90 deg survived 90-95 N but not 75-85 N), so pushes below the limit are tried too,
    # at 0.6, 0.7, ... of it; a failure there becomes the new upper end.
    for _ in range(CHECK_ROUNDS):
        if survived <= 0.0:  # nothing but the baseline's 0 N survived: nothing below to check
            break
        failure = None
        for k in range(1, args.check_below + 1):
            force = survived * (0.5 + 0.5 * k / (args.check_below + 1))
            if any(abs(force - f) < 1e-6 for f in outcome):
                continue
            if not attempt(force):
                failure = force
                break
        if failure is None:
            break
        fell = failure
        survived = max((f for f, ok in outcome.items() if ok and f < failure), default=0.0)
        survived, fell = narrow(survived, fell)
    fell = min((f for f, ok in outcome.items() if not ok), default=None)
    if not getattr(args, "keep_logs", False):
        _drop_logs(ctx, runs, keep_forces=(survived, fell))
    impulse = survived * args.duration_s
    monotone = all((f <= survived) == ok for f, ok in outcome.items())
    return {"stabilizer_mode": mode, "direction_deg": direction, "max_impulse_Ns": impulse,
            "max_force_N": survived, "lowest_fall_force_N": fell,  # the lowest failure: a fall or not upright
            "lipm_bound_Ns": bound, "fraction_of_bound": impulse / bound if bound > 0 else None,
            "monotone": monotone, "stabilizer_ran": summarize_ran(r["stabilizer"] for r in runs), "runs": runs}


def _drop_logs(ctx, runs, keep_forces):
    """Removes the per-tick logs (*.csv, ~6 MB a run) of the runs not at the limit: a full
    sweep of 70 runs per envelope otherwise writes ~1 GB. The runs at keep_forces (the largest
    force survived, the lowest failure) keep theirs for tools/plot_scenario.py; every run keeps
    its metrics.json and scenario (--keep-logs keeps everything)."""
    for run in runs:
        run["log_kept"] = any(f is not None and abs(run["force_N"] - f) < 1e-9 for f in keep_forces)
        if run["log_kept"]:
            continue
        run_dir = os.path.join(ctx["out"], run["dir"])
        for name in (os.listdir(run_dir) if os.path.isdir(run_dir) else ()):
            if name.endswith(".csv"):
                os.remove(os.path.join(run_dir, name))


def summarize_ran(kinds):
    """What the stabilizer did over a direction's runs, one entry per mode: 'mpc (376 outputs)'
    for one count, 'mpc (301-456 outputs)' for runs of different lengths; other texts as they are."""
    counts, others = {}, set()
    for kind in kinds:
        for part in kind.split(", "):
            m = re.fullmatch(r"(\w+) \((\d+) outputs\)", part)
            if m:
                counts.setdefault(m.group(1), []).append(int(m.group(2)))
            else:
                others.add(part)
    parts = [f"{mode} ({min(n)} outputs)" if min(n) == max(n) else f"{mode} ({min(n)}-{max(n)} outputs)"
             for mode, n in sorted(counts.items())]
    return "; ".join(parts + sorted(others))


def table(document):
    header = ("mode", "dir [deg]", "max impulse [N s]", "force [N]", "LIPM bound [N s]", "of bound", "runs",
              "stabilizer that ran")
    rows = [header]
    for r in document["results"]:
        rows.append((r["stabilizer_mode"], f"{r['direction_deg']:g}", f"{r['max_impulse_Ns']:.1f}"
                     + ("" if r["monotone"] else " (!)"), f"{r['max_force_N']:.0f}", f"{r['lipm_bound_Ns']:.1f}",
                     f"{r['fraction_of_bound']:.2f}" if r["fraction_of_bound"] is not None else "-",
                     str(len(r["runs"])), r["stabilizer_ran"]))
    widths = [max(len(row[i]) for row in rows) for i in range(len(header))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip() for row in rows]
    lipm = document["lipm"]
    push = document["push"]
    lines.append("")
    starts = push.get("starts_s", [push["start_s"]])
    lines.append(f"push: {push['duration_s']:g} s at the torso, horizontal, {push['phase']:g} step after a liftoff "
                 f"of the {lipm['swing_side']} foot, t = {', '.join(f'{t:.3f}' for t in starts)} s"
                 + (" (survived: at each of them)" if len(starts) > 1 else "") + "; tolerance "
                 f"{document['tolerance_Ns']:g} N s; survived: no fall and |inclination| < "
                 f"{document['recovered_deg']:g} deg over the last {RECOVERED_WINDOW_S:g} s; "
                 f"(!) = a failure below or a survival above the limit")
    lines.append(f"LIPM bound: m {lipm['mass_kg']:.1f} kg, h {lipm['com_height_m']:.3f} m, sole "
                 f"{lipm['sole_m'][0]:.2f} x {lipm['sole_m'][1]:.2f} m, step {lipm['step_time_s']:g} s "
                 f"(double support {lipm['double_support_ratio']:g}), steps x {lipm['step_x_m'][0]:g}..+"
                 f"{lipm['step_x_m'][1]:g} m, lateral {lipm['lateral_distance_range_m'][0]:g}.."
                 f"{lipm['lateral_distance_range_m'][1]:g} m (deploy/README.md)")
    return "\n".join(lines)


def _plot(root, path, png):
    done = subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "plot_envelope.py"), path,
                           "--out", png], capture_output=True, text=True)
    if done.returncode != 0:
        print(f"[envelope] no plot: {(done.stderr or done.stdout).strip()}")
        return None
    return png


def _numbers(text, flag):
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise EnvelopeError(f"{flag}: '{text}' is not a comma-separated list of numbers") from None
    if not values:
        raise EnvelopeError(f"{flag}: no value")
    return values
