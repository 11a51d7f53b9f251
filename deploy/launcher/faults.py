"""The `faults` verb: the fault-injection suite (tests/fault/README.md, DESIGN.md section 8).

Each run plays a scenario with `compose run --realtime` (stepping in place, step_in_place.yaml,
with its stabilizer off: the mpc_stabilizer runs and publishes a zero modification; or the push
recovery push_in_place.yaml with its stabilizer mpc) while lola_fault_monitor records every
control/joint_command, device/command and health sample with its wall-clock receive time.
During the run, at seeded random times, one component at a time is

  kill  SIGKILLed (the graph's restart policy respawns it; the simulator is never respawned,
        so a simulator kill is the last fault of its run and ends it), or
  hang  SIGSTOPped for 200 ms, then SIGCONTed,

through the run's control socket (what `compose kill NAME --signal SIG` sends). Per fault
(a trial) the suite measures, from the recorded samples: fell or not (the simulator's truth,
record.csv), the time until something noticed (compose saw the death; another component's
health changed state), the time until it resumed (the faulted component's health OK again,
from a new pid after a kill) and until control/joint_command flowed again, the largest gap
between joint_command samples, and the largest command jump on joint_command itself (before
the hal's checks): against the previous joint_command sample and against the device/command
the drives were following the tick before, as a fraction of the joint's speed limit
(config/robot, through `lola_model --json`). The hal's rejected / clamped / synthesized
command counters over the trial come from its health. Everything goes to DIR/faults.json and
a table per component and kind on stdout.
"""

import csv
import json
import math
import os
import random
import signal
import subprocess
import shutil
import sys
import tempfile
import threading
import time

import runs

TICK_S = 0.001
HANG_S = 0.2
# Graph component -> the name DESIGN.md and the issue use.
COMPONENTS = {"observer": "observer", "mpc": "mpc_stabilizer", "planner": "planner",
              "lsik": "local_stabilizer_ik", "hal": "hal", "sim": "simulator"}
# Graph component -> the name its health reports carry (the program's).
HEALTH_NAMES = {"observer": "lola_observer", "mpc": "lola_mpc_stabilizer", "planner": "lola_planner",
                "lsik": "lola_local_stabilizer_ik", "hal": "lola_hal", "sim": "lola_sim"}
HEALTH_STATES = ("STARTING", "OK", "DEGRADED", "HOLD", "DAMP", "STALE", "FAULT", "STOPPING")
SCENARIOS = {"step_in_place": {"file": "step_in_place", "first_s": 2.5, "last_s": 17.0},
             "push_in_place": {"file": "push_in_place", "pushes_s": (4.331, 9.131)}}
RT_PRIORITY = 20    # compose run --realtime's SCHED_FIFO priority of sim, hal, lsik
# Who consumes what the faulted component writes: their health shows that it was noticed.
CONSUMERS = {"observer": ("lsik", "mpc"), "mpc": ("lsik",), "planner": ("lsik", "observer", "mpc"),
             "lsik": ("hal",), "hal": ("sim", "lsik", "observer"), "sim": ("hal",)}
# Counters whose increase means "an input went missing" (deadline misses are not among them:
# they also count the loaded machine's late samples).
DETECTING_COUNTERS = ("liveliness_lost", "stabilizer_stale", "estimates_stale", "controller_misses",
                      "commands_missed", "resyncs")
KILLS_PER_RUN = 3   # the graph allows 3 consecutive restarts (a process up 10 s resets the count)
HANGS_PER_RUN = 2
# A joint_command sample later than this after the previous one is a gap in the loop.
LOOP_GAP_S = 0.005
SETTLE_S = 1.5      # after the last fault, before the run's end counts as the trial's end


class FaultsError(Exception):
    pass


# --- the plan -------------------------------------------------------------------------------

def plan_runs(quick, kills_per_component, seed):
    """[(scenario, [(component, kind), ...])]: the faults of each run, in order."""
    rng = random.Random(seed)
    if quick:
        # A kill that may end a run (a fall, the simulator) comes last in it.
        return [("step_in_place", [("observer", "kill"), ("mpc", "kill"), ("planner", "kill"),
                                   ("observer", "hang"), ("mpc", "hang"), ("planner", "hang")]),
                ("step_in_place", [("sim", "hang"), ("hal", "hang"), ("lsik", "hang")]),
                ("push_in_place", [("mpc", "kill"), ("observer", "hang"), ("mpc", "hang"), ("sim", "kill")]),
                ("step_in_place", [("lsik", "kill")]),
                ("step_in_place", [("hal", "kill")])]
    # Round robin over the components, so that a suite cut short has trials of each.
    plan = []
    count = math.ceil(kills_per_component / KILLS_PER_RUN)
    for index in range(max(count, kills_per_component)):
        scenario_name = "step_in_place" if index % 2 == 0 else "push_in_place"
        if index < count:
            for component in ("observer", "mpc", "planner", "lsik", "hal"):
                faults = [(component, "kill")] * KILLS_PER_RUN + [(component, "hang")] * HANGS_PER_RUN
                rng.shuffle(faults)
                plan.append((scenario_name, faults))
        if index < kills_per_component:  # the simulator's kill ends its run
            plan.append((scenario_name, [("sim", "hang"), ("sim", "hang"), ("sim", "kill")]))
    return plan


def fault_times(scenario_name, count, rng):
    """`count` seeded random offsets [s] after the scenario's start. Stepping in place: one
    per equal slot of the run, at a random point of its first half. push_in_place: the pushes'
    recoveries first (0-0.3 s after each push starts), then between and after them, so that
    faults stay >= 2 s apart (a respawn takes 0.5-1.5 s on the loaded machine)."""
    spec = SCENARIOS[scenario_name]
    if "pushes_s" in spec:
        preferred = list(spec["pushes_s"]) + [6.7, 11.5, 2.0]
        if count > len(preferred):
            raise FaultsError(f"at most {len(preferred)} faults in a {scenario_name} run")
        return sorted(t + rng.uniform(0.0, 0.3) for t in preferred[:count])
    slot = (spec["last_s"] - spec["first_s"]) / count
    return [spec["first_s"] + slot * (i + rng.uniform(0.0, 0.5)) for i in range(count)]


# --- one run --------------------------------------------------------------------------------

def _stop_with_parent():
    """In the monitor's child: SIGINT when the suite's process dies, however it dies (it
    flushes and exits; an orphaned monitor at SCHED_FIFO would keep a core busy)."""
    import ctypes
    ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGINT)  # PR_SET_PDEATHSIG


class _Monitor:
    """lola_fault_monitor on the run's domain, until stop()."""

    def __init__(self, bin_dir, out, domain, env):
        os.makedirs(out, exist_ok=True)
        self.process = subprocess.Popen(
            [os.path.join(bin_dir, "lola_fault_monitor"), "--out", out, "--domain", str(domain),
             # the loop's priority: its receive times are the measurement, a starved monitor
             # would report its own delays (and a reader that stops reading its shared-memory
             # port is dropped by the writers)
             f"--rt-priority={RT_PRIORITY}"],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
            preexec_fn=_stop_with_parent)
        self.ready = threading.Event()
        self.log_path = os.path.join(out, "monitor.log")
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self):
        with open(self.log_path, "w", encoding="utf-8") as log:
            for line in self.process.stdout:
                log.write(line)
                log.flush()
                if line.strip() == "READY":
                    self.ready.set()

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._thread.join(timeout=5)


def _find_compose_run(runs_dir, started_after, compose):
    """The run directory compose created (the only one in our private runs dir)."""
    while compose.poll() is None:
        try:
            for entry in os.listdir(runs_dir):
                path = os.path.join(runs_dir, entry)
                state_path = os.path.join(path, runs.STATE_FILE)
                if os.path.isfile(state_path) and os.path.getmtime(state_path) >= started_after - 1:
                    return path
        except FileNotFoundError:
            pass
        time.sleep(0.05)
    return None


def _read_state(run_dir):
    try:
        return runs.read_state(run_dir)
    except (OSError, ValueError):
        return None


def play_run(index, scenario_name, faults, rng, *, root, bin_dir, out, domain):
    """Plays one run with its faults; returns its record (faults injected, paths)."""
    name = f"{index:02d}-{scenario_name}-{'-'.join(sorted({c for c, _ in faults}))}"
    run_out = os.path.join(out, "runs", name)
    # The run's control socket path must stay under 108 bytes: compose's run directory goes to
    # a short one in /tmp first and is moved into DIR/compose-runs/ after the analysis.
    compose_runs = tempfile.mkdtemp(prefix="lola-faults-")
    os.makedirs(run_out, exist_ok=True)
    env = dict(os.environ, SKIP_DEFAULT_XML_FILE="1", LOLA_BIN_DIR=bin_dir)
    monitor = _Monitor(bin_dir, os.path.join(run_out, "monitor"), domain, env)
    if not monitor.ready.wait(30):
        monitor.stop()
        raise FaultsError(f"lola_fault_monitor was not ready within 30 s ({monitor.log_path})")
    times = fault_times(scenario_name, len(faults), rng)
    command = ["/usr/bin/python3", os.path.join(root, "deploy", "launcher", "compose.py"), "run",
               "--scenario", SCENARIOS[scenario_name]["file"], "--realtime", "--no-plots",
               "--out", run_out, "--runs-dir", compose_runs,
               "--domain", str(domain)]
    load_average = [round(v, 2) for v in os.getloadavg()]
    started = time.time()
    with open(os.path.join(run_out, "compose.out"), "w", encoding="utf-8") as console:
        compose = subprocess.Popen(command, stdout=console, stderr=subprocess.STDOUT, env=env)
        injected = []
        try:
            run_dir = _find_compose_run(compose_runs, started, compose)
            start = _wait_for_scenario_start(run_dir, compose) if run_dir else None
            for (component, kind), offset in zip(faults, times):
                if start is None:
                    injected.append(_not_injected(component, kind, offset, "the scenario did not start"))
                    continue
                while time.time() < start + offset and compose.poll() is None:
                    time.sleep(min(0.01, max(0.0, start + offset - time.time())))
                injected.append(_inject(run_dir, component, kind, offset, compose))
            compose.wait(timeout=240)
        except subprocess.TimeoutExpired:
            compose.send_signal(signal.SIGINT)
            compose.wait(timeout=60)
        finally:
            if compose.poll() is None:
                compose.kill()
                compose.wait()
            monitor.stop()
    print(f"[faults] run {name}: compose exit {compose.returncode}, "
          f"{sum(1 for f in injected if f['injected'])} of {len(faults)} faults injected", flush=True)
    return {"name": name, "scenario": scenario_name, "load_average": load_average, "dir": run_out, "compose_run": run_dir, "compose_tmp": compose_runs,
            "compose_exit": compose.returncode, "scenario_start_wall": start, "faults": injected}


def _wait_for_scenario_start(run_dir, compose):
    """Wall time the scenario player was READY (it then starts the paused simulator)."""
    while compose.poll() is None:
        state = _read_state(run_dir)
        if state:
            player = state["components"].get("scenario", {})
            if player.get("state") == "ready" and player.get("ready_at"):
                return float(player["ready_at"])
        time.sleep(0.02)
    return None


def _not_injected(component, kind, offset, why):
    return {"component": component, "kind": kind, "planned_offset_s": round(offset, 3),
            "injected": False, "why": why}


def _inject(run_dir, component, kind, offset, compose):
    if compose.poll() is not None:
        return _not_injected(component, kind, offset, "the graph had ended")
    state = _read_state(run_dir) or {"components": {}}
    before = state["components"].get(component, {})
    if before.get("state") != "ready":
        return _not_injected(component, kind, offset, f"{component} was {before.get('state')}")
    fault = {"component": component, "kind": kind, "planned_offset_s": round(offset, 3),
             "pid": before.get("pid")}
    # `at` is when compose's reply came: the signal was sent by then (on the loaded machine the
    # request can wait tens of ms in compose's event loop; `requested_at` is when it was sent).
    try:
        fault["requested_at"] = time.time()
        signal_name = "SIGKILL" if kind == "kill" else "SIGSTOP"
        reply = runs.request(run_dir, {"verb": "kill", "name": component, "signal": signal_name})
        fault["at"] = time.time()
        if kind == "hang" and reply.get("ok"):
            time.sleep(HANG_S)
            reply = runs.request(run_dir, {"verb": "kill", "name": component, "signal": "SIGCONT"})
            fault["continued_at"] = time.time()
    except runs.RunError as error:
        return _not_injected(component, kind, offset, str(error))
    if not reply.get("ok"):
        return _not_injected(component, kind, offset, reply.get("error", "refused"))
    fault["injected"] = True
    return fault


# --- measurements ---------------------------------------------------------------------------

def _csv_rows(path, min_columns=None):
    """(header, rows) of a CSV file; rows shorter than min_columns (or than the header when
    None: the last line of a killed writer) are left out. ([], []) if it does not exist."""
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            reader = csv.reader(stream)
            header = next(reader, [])
            width = len(header) if min_columns is None else min_columns
            return header, [row for row in reader if len(row) >= width]
    except FileNotFoundError:
        return [], []


def _read_commands(path):
    return [(int(row[0]) * 1e-9, int(row[1]), int(row[4]), [float(v) for v in row[5:29]])
            for row in _csv_rows(path, 29)[1]]


def _counters(text):
    """`key=value;key=value` -> {key: int(value)}."""
    counters = {}
    for item in text.split(";"):
        key, _, value = item.partition("=")
        if key:
            counters[key] = int(value)
    return counters


def _read_health(path):
    return [{"t": int(row[0]) * 1e-9, "component": row[1], "pid": int(row[2]),
             "sequence": int(row[3]), "state": int(row[4]), "tick": int(row[5]),
             "reason": row[6], "counters": _counters(row[7])}
            for row in _csv_rows(path, 8)[1]]


def _read_record(path):
    """(tick, fallen, fade) per truth tick of record.csv."""
    header, rows = _csv_rows(path)
    try:
        tick, fallen, fade = header.index("tick"), header.index("fallen"), header.index("fade")
        return [(int(row[tick]), row[fallen] == "1", float(row[fade])) for row in rows]
    except ValueError:
        return []


def speed_limits(bin_dir):
    """Each joint's speed limit [rad/s] (config/robot's URDF, through lola_model --json)."""
    done = subprocess.run([os.path.join(bin_dir, "lola_model"), "--json"], capture_output=True, text=True)
    if done.returncode != 0:
        raise FaultsError(f"lola_model --json failed: {done.stderr.strip()}")
    return [joint["velocity"] for joint in json.loads(done.stdout)["joints"]]


def _jump(q, reference, ticks, limits):
    """(largest |q - reference| [rad], largest as a fraction of speed limit x ticks x dt, joint)."""
    worst_rad, worst_ratio, worst_joint = 0.0, 0.0, -1
    for j, (a, b) in enumerate(zip(q, reference)):
        step = abs(a - b)
        ratio = step / (limits[j] * TICK_S * max(ticks, 1))
        if ratio > worst_ratio:
            worst_rad, worst_ratio, worst_joint = step, ratio, j
    return worst_rad, worst_ratio, worst_joint


def _tick_at(commands, t):
    """The tick of the last command received at or before wall time t (None if none)."""
    tick = None
    for received, command_tick, _, _ in commands:
        if received > t:
            break
        tick = command_tick
    return tick


def _hal_counter_delta(health, start, end, names):
    """Increase of the hal's counters over [start, end) (summed over its processes)."""
    totals = {name: 0 for name in names}
    first, last = {}, {}
    for row in health:
        if row["component"] != HEALTH_NAMES["hal"] or not start <= row["t"] < end:
            continue
        pid = row["pid"]
        if pid not in first:
            first[pid] = row["counters"]
        last[pid] = row["counters"]
    baseline = None
    for row in health:  # the last report before the trial: the starting values of that pid
        if row["component"] == HEALTH_NAMES["hal"] and row["t"] < start:
            baseline = row
    for pid, values in last.items():
        origin = baseline["counters"] if baseline and baseline["pid"] == pid else (
            {} if baseline else first[pid])
        for name in names:
            totals[name] += values.get(name, 0) - origin.get(name, 0)
    return totals


def analyse_run(run, limits):
    monitor = os.path.join(run["dir"], "monitor")
    joint = _read_commands(os.path.join(monitor, "joint_command.csv"))
    device = _read_commands(os.path.join(monitor, "device_command.csv"))
    health = _read_health(os.path.join(monitor, "health.csv"))
    record = _read_record(os.path.join(run["dir"], "record.csv"))
    try:
        with open(os.path.join(run["dir"], "metrics.json"), encoding="utf-8") as stream:
            metrics = json.load(stream)
    except (OSError, ValueError):
        metrics = {}
    state = _read_state(run["compose_run"]) if run["compose_run"] else None
    device_by_tick = {tick: q for _, tick, _, q in device}
    # The scenario player's fall time (its truth-based criterion, metrics.json); record.csv's
    # fallen flag where there is no metrics.json.
    fall_tick = (round(metrics["fall_time_s"] / TICK_S) if metrics.get("fell") and metrics.get("fall_time_s") is not None
                 else next((tick for tick, fallen, _ in record if fallen), None))
    end_time = joint[-1][0] if joint else time.time()
    injected = [f for f in run["faults"] if f.get("injected")]
    trials = []
    for index, fault in enumerate(injected):
        start = fault["at"]
        end = injected[index + 1]["at"] if index + 1 < len(injected) else end_time + 1e-6
        trial = {"run": run["name"], "scenario": run["scenario"], "component": COMPONENTS[fault["component"]],
                 "graph_name": fault["component"], "kind": fault["kind"],
                 "offset_s": round(start - run["scenario_start_wall"], 3) if run["scenario_start_wall"] else None,
                 "tick": _tick_at(device, start)}
        tick_end = _tick_at(device, end)
        trial["fell"] = bool(fall_tick is not None and trial["tick"] is not None and fall_tick >= trial["tick"]
                             and (tick_end is None or fall_tick <= tick_end))
        trial["fallen_before"] = bool(fall_tick is not None and trial["tick"] is not None
                                      and fall_tick < trial["tick"])
        trial.update(_detection(fault, health, state, start, end))
        # the component may come back after the next fault (of another component)
        trial.update(_resumption(fault, health, joint, start, end_time + 1.0))
        trial.update(_gaps_and_jumps(joint, device_by_tick, start, end, limits))
        trial.update(_fade(record, trial["tick"], tick_end))
        trial["hal_counters"] = _hal_counter_delta(
            health, start, end, ("commands_rejected", "commands_clamped", "commands_synthesized",
                                 "controller_misses"))
        if fault["component"] == "sim":
            trial.update(_after_device_loss(fault, health, joint, device, start, end))
        trials.append(trial)
    baseline = _baseline(joint, injected[0]["at"] if injected else end_time)
    return trials, {"baseline_before_first_fault": baseline, "load_average": run.get("load_average"),
                    "fell": metrics.get("fell"), "fall_time_s": metrics.get("fall_time_s"),
                    "success": metrics.get("success"), "failure": metrics.get("failure"),
                    "missed_ticks": metrics.get("missed_ticks")}


def _detection(fault, health, state, start, end):
    """When the fault was noticed: compose saw the death (kills); a consumer of the faulted
    component (CONSUMERS) changed its health state away from OK or counted a missing input
    (DETECTING_COUNTERS). health_changes lists every state change in the trial."""
    out = {"detect_compose_ms": None, "detect_health_ms": None, "detected_by": None,
           "health_changes": []}
    if fault["kind"] == "kill" and state:
        exits = state["components"].get(fault["component"], {}).get("exits", [])
        seen = [e["at"] for e in exits if e["at"] >= start - 0.05]
        if seen:
            out["detect_compose_ms"] = round((min(seen) - start) * 1e3, 1)
    consumers = {HEALTH_NAMES[name] for name in CONSUMERS[fault["component"]]}
    previous, counters, pid_before = {}, {}, {}
    for row in health:
        if row["t"] >= start:
            break
        previous[row["component"]] = row["state"]
        counters[row["component"]] = row["counters"]
        pid_before[row["component"]] = row["pid"]
    for row in health:
        if row["t"] < start or row["t"] >= end:
            continue
        name = row["component"]
        state_name = HEALTH_STATES[row["state"]] if row["state"] < len(HEALTH_STATES) else str(row["state"])
        after_ms = round((row["t"] - start) * 1e3, 1)
        if row["state"] != previous.get(name) and len(out["health_changes"]) < 16:
            out["health_changes"].append({"component": name, "state": state_name,
                                          "reason": row["reason"], "after_ms": after_ms})
        if out["detect_health_ms"] is None and name in consumers:
            before = counters.get(name, {})
            grown = [key for key, value in row["counters"].items()
                     if key.endswith(DETECTING_COUNTERS) and value > before.get(key, 0)
                     and row["pid"] == pid_before.get(name)]
            if row["state"] not in (0, 1) and row["state"] != previous.get(name):
                out["detect_health_ms"] = after_ms
                out["detected_by"] = f"{name}: {state_name} {row['reason']}".strip()
            elif grown:
                out["detect_health_ms"] = after_ms
                out["detected_by"] = f"{name}: {', '.join(grown)}"
        previous[name] = row["state"]
        counters[name] = row["counters"]
    return out


def _resumption(fault, health, joint, start, end):
    """When the faulted component was back (health OK; from a new pid after a kill) and when
    control/joint_command flowed again after its largest gap."""
    out = {"resume_ms": None, "new_pid": None}
    # Health is keyed by the component's own name (LOLA_COMPONENT = the graph's name).
    for row in health:
        if row["t"] < start or row["t"] >= end or row["component"] != HEALTH_NAMES[fault["component"]]:
            continue
        if row["state"] != 1:
            continue
        if fault["kind"] == "kill" and row["pid"] == fault.get("pid"):
            continue
        if fault["kind"] == "hang" and row["t"] < fault.get("continued_at", start):
            continue
        out["resume_ms"] = round((row["t"] - start) * 1e3, 1)
        out["new_pid"] = row["pid"] if fault["kind"] == "kill" else None
        break
    return out


def _gaps_and_jumps(joint, device_by_tick, start, end, limits):
    """Largest gap between joint_command samples, the loop's resume, the largest jumps."""
    window = [row for row in joint if start - 0.05 <= row[0] < end]
    out = {"max_gap_ms": None, "max_gap_ticks": None, "loop_resume_ms": None,
           "joint_command_samples": len(window),
           "max_jump_rad": 0.0, "max_jump_ratio": 0.0, "max_jump_joint": None,
           "max_jump_vs_device_rad": 0.0, "max_jump_vs_device_ratio": 0.0, "max_jump_vs_device_joint": None}
    if len(window) < 2:
        return out
    gap, gap_ticks, resumed = 0.0, 0, None
    for before, after in zip(window, window[1:]):
        if after[0] - before[0] > gap:
            gap, gap_ticks = after[0] - before[0], after[1] - before[1]
            resumed = after[0]
        rad, ratio, j = _jump(after[3], before[3], after[1] - before[1], limits)
        if ratio > out["max_jump_ratio"]:
            out.update(max_jump_rad=round(rad, 5), max_jump_ratio=round(ratio, 3), max_jump_joint=j)
        followed = device_by_tick.get(after[1] - 1)
        if followed is not None:
            rad, ratio, j = _jump(after[3], followed, 1, limits)
            if ratio > out["max_jump_vs_device_ratio"]:
                out.update(max_jump_vs_device_rad=round(rad, 5), max_jump_vs_device_ratio=round(ratio, 3),
                           max_jump_vs_device_joint=j)
    out["max_gap_ms"] = round(gap * 1e3, 1)
    out["max_gap_ticks"] = gap_ticks
    out["loop_resume_ms"] = round((resumed - start) * 1e3, 1) if gap > LOOP_GAP_S else 0.0
    return out


def _fade(record, tick, tick_end):
    """The executed modification's blend w over the trial (record.csv, sim time): its
    smallest value, when it first fell below its value at the fault, when it was back."""
    out = {"fade_at_fault": None, "fade_min": None, "fade_out_ms": None, "fade_back_ms": None}
    if tick is None:
        return out
    window = [(t, fade) for t, _, fade in record if t >= tick and (tick_end is None or t <= tick_end)]
    if not window:
        return out
    at_fault = window[0][1]
    out["fade_at_fault"] = at_fault
    out["fade_min"] = min(fade for _, fade in window)
    dropped = next((t for t, fade in window if fade < at_fault - 1e-6), None)
    if dropped is not None:
        out["fade_out_ms"] = float(dropped - tick)  # one tick is 1 ms of simulated time
        back = next((t for t, fade in window if t > dropped and fade >= at_fault - 1e-6), None)
        out["fade_back_ms"] = float(back - tick) if back is not None else None
    return out


def _baseline(joint, before):
    """The loop before the run's first fault: how loaded the machine was (from tick 100 on:
    the simulator's start from its pause is not part of it)."""
    window = [row for row in joint if row[0] < before and row[1] >= 100]
    gaps = [b[0] - a[0] for a, b in zip(window, window[1:])]
    return {"samples": len(window), "max_gap_ms": round(max(gaps) * 1e3, 1) if gaps else None,
            "gaps_over_5ms": sum(1 for g in gaps if g > LOOP_GAP_S)}


def _after_device_loss(fault, health, joint, device, start, end):
    """Device lost: did the hal report stale data, did anything still act (commands)?"""
    stale = next((row for row in health if row["component"] == HEALTH_NAMES["hal"] and row["t"] >= start
                  and row["state"] == 5), None)
    settle = start + 0.05
    return {"hal_stale_ms": round((stale["t"] - start) * 1e3, 1) if stale else None,
            "joint_commands_after_50ms": sum(1 for row in joint if settle <= row[0] < end),
            "device_commands_after_50ms": sum(1 for row in device if settle <= row[0] < end)}


def _keep_compose_run(record, out):
    """Moves compose's run directory (logs, state.json) from /tmp into DIR/compose-runs/."""
    if not record["compose_run"]:
        shutil.rmtree(record["compose_tmp"], ignore_errors=True)
        return
    target = os.path.join(out, "compose-runs", record["name"])
    os.makedirs(os.path.dirname(target), exist_ok=True)
    shutil.move(record["compose_run"], target)
    shutil.rmtree(record["compose_tmp"], ignore_errors=True)
    record["compose_run"] = target


def _write_partial(out, args, kills, domain, started, limits, run_results, trials):
    """faults.json after every run (`"partial": true`), so a suite cut short keeps its trials."""
    runs.write_json_atomic(os.path.join(out, "faults.json"), {
        "partial": True, "suite": "quick" if args.quick else "full", "seed": args.seed,
        "kills_per_component": kills, "domain": domain, "wall_s": round(time.time() - started, 1),
        "speed_limits_rad_s": limits, "summary": summarize(trials), "runs": run_results, "trials": trials})


def _top_up(trials, kills):
    """Runs for the components with fewer SIGKILLs than asked for (a fall ends a run early)."""
    done = {}
    for trial in trials:
        if trial["kind"] == "kill" and not trial["fallen_before"]:
            done[trial["graph_name"]] = done.get(trial["graph_name"], 0) + 1
    queue = []
    for component in COMPONENTS:
        missing = kills - done.get(component, 0)
        if missing <= 0:
            continue
        if component == "sim":
            queue += [("step_in_place", [("sim", "kill")])] * missing
        else:
            for _ in range(math.ceil(missing / KILLS_PER_RUN)):
                queue.append(("step_in_place", [(component, "kill")] * KILLS_PER_RUN))
    if queue:
        print(f"[faults] {len(queue)} more run(s) for the components below {kills} kills", flush=True)
    return queue


# --- the summary ----------------------------------------------------------------------------

def summarize(trials):
    groups = {}
    for trial in trials:
        groups.setdefault((trial["component"], trial["kind"]), []).append(trial)
    rows = []
    for (component, kind), group in sorted(groups.items()):
        counted = [t for t in group if not t["fallen_before"]]
        def worst(key):
            values = [t[key] for t in counted if t.get(key) is not None]
            return max(values) if values else None
        def median(key):
            values = sorted(t[key] for t in counted if t.get(key) is not None)
            return values[len(values) // 2] if values else None
        rows.append({"component": component, "kind": kind, "trials": len(counted),
                     "after_a_fall": len(group) - len(counted),
                     "falls": sum(1 for t in counted if t["fell"]),
                     "resumed": sum(1 for t in counted if t["resume_ms"] is not None),
                     "median_detect_ms": median("detect_health_ms"),
                     "median_resume_ms": median("resume_ms"), "worst_resume_ms": worst("resume_ms"),
                     "worst_gap_ms": worst("max_gap_ms"), "worst_jump_ratio": worst("max_jump_ratio"),
                     "worst_jump_vs_device_ratio": worst("max_jump_vs_device_ratio"),
                     "hal_rejected": sum(t["hal_counters"]["commands_rejected"] for t in counted),
                     "hal_clamped": sum(t["hal_counters"]["commands_clamped"] for t in counted)})
    return rows


def print_table(rows):
    header = ("component", "kind", "trials", "falls", "resumed", "detect ms", "resume ms (med/max)",
              "worst gap ms", "worst jump", "vs device", "hal rej/clamp")
    lines = [header]
    for r in rows:
        lines.append((r["component"], r["kind"], str(r["trials"]) + (f" (+{r['after_a_fall']} fallen)" if r["after_a_fall"] else ""),
                      str(r["falls"]), str(r["resumed"]), _fmt(r["median_detect_ms"]),
                      f"{_fmt(r['median_resume_ms'])} / {_fmt(r['worst_resume_ms'])}",
                      _fmt(r["worst_gap_ms"]), _fmt(r["worst_jump_ratio"], 2), _fmt(r["worst_jump_vs_device_ratio"], 2),
                      f"{r['hal_rejected']}/{r['hal_clamped']}"))
    widths = [max(len(line[i]) for line in lines) for i in range(len(header))]
    for line in lines:
        print("  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip())
    print("jump: largest |dq| on control/joint_command as a fraction of the joint's speed limit x dt "
          "(vs the previous sample; vs device: vs the device/command of the tick before)")


def _fmt(value, digits=0):
    if value is None:
        return "-"
    return f"{value:.{digits}f}"


# --- the verb -------------------------------------------------------------------------------

def run(args, *, root, bin_dir, runs_dir, domain):
    kills = args.trials if args.trials is not None else (1 if args.quick else 10)
    if kills < 1:
        raise FaultsError("--trials must be at least 1")
    for executable in ("lola_fault_monitor", "lola_model", "lola_sim"):
        if not os.path.exists(os.path.join(bin_dir, executable)):
            raise FaultsError(f"{os.path.join(bin_dir, executable)} is missing (build with tests on: "
                              "cmake -DLOLA_BUILD_TESTS=ON)")
    out = os.path.abspath(args.out or os.path.join(runs_dir, f"faults-{time.strftime('%Y%m%d-%H%M%S')}"))
    os.makedirs(out, exist_ok=True)
    lease = None
    if domain is None:
        lease = runs.DomainLease()
        domain = lease.acquire()
    limits = speed_limits(bin_dir)
    plan = plan_runs(args.quick, kills, args.seed)
    rng = random.Random(args.seed * 7919 + 1)
    print(f"[faults] {'quick' if args.quick else 'full'} suite, seed {args.seed}, {len(plan)} runs on "
          f"DDS domain {domain}, realtime; results in {out}", flush=True)
    started = time.time()
    played, trials, run_results = [], [], []
    queue = list(plan)
    top_up_rounds = 2  # at most twice more runs for components a fall left short of kills
    try:
        while queue:
            scenario_name, faults = queue.pop(0)
            for attempt in range(2):
                record = play_run(len(played), scenario_name, faults, rng, root=root, bin_dir=bin_dir,
                                  out=out, domain=domain)
                run_trials, outcome = analyse_run(record, limits)
                played.append(record)
                _keep_compose_run(record, out)
                # A fall before the first fault measures nothing about the faults (on a loaded
                # machine a realtime run can fall by itself): that run is played once more.
                unfaulted_fall = outcome["fell"] and (not run_trials or run_trials[0]["fallen_before"])
                run_results.append({"name": record["name"], "scenario": scenario_name,
                                    "compose_exit": record["compose_exit"], "logs": record["compose_run"],
                                    "scenario_start_wall": record["scenario_start_wall"],
                                    **outcome,
                                    "fell_before_any_fault": bool(unfaulted_fall),
                                    "faults": record["faults"]})
                if not unfaulted_fall or attempt == 1:
                    trials.extend(run_trials)
                    _write_partial(out, args, kills, domain, started, limits, run_results, trials)
                    break
                print(f"[faults] run {record['name']} fell before its first fault: playing it again",
                      flush=True)
            if not queue and not args.quick and top_up_rounds > 0:
                top_up_rounds -= 1
                queue = _top_up(trials, kills)
    finally:
        if lease:
            lease.release()
    # A simulator kill ends its run before the scenario player writes metrics.json: a run
    # failed only if its scenario never started.
    unplayed = [r["name"] for r in run_results if r["scenario_start_wall"] is None]
    summary = summarize(trials)
    result = {"partial": False, "unplayed_runs": unplayed, "suite": "quick" if args.quick else "full", "seed": args.seed, "kills_per_component": kills,
              "hang_s": HANG_S, "mode": "realtime", "stabilizer": {"step_in_place": "off", "push_in_place": "mpc"}, "domain": domain,
              "wall_s": round(time.time() - started, 1), "speed_limits_rad_s": limits,
              "summary": summary, "runs": run_results, "trials": trials}
    path = os.path.join(out, "faults.json")
    runs.write_json_atomic(path, result)
    print()
    print_table(summary)
    print(f"[faults] {len(trials)} trials in {len(played)} runs, {result['wall_s']:.0f} s; {path}")
    if unplayed:
        # the graph did not play (a missing executable, a READY timeout): nothing was measured
        print(f"[faults] FAILED: the scenario never started in {', '.join(unplayed)} (see its compose.out)")
        return 1
    return 0
