"""The `run` verb: plays a scenario file (config/scenarios/) on the simulation graph.

  1. `--set key.path=value` overrides are applied to a copy of the scenario in the output
     directory; lola_scenario --check validates it (errors name file, line and key) and writes
     the run's simulator config (config/lola_sim.yaml with the scenario's seed and terrain).
  2. deploy/graphs/sim.yaml (hw.yaml with --device hw) runs with that config, in lockstep
     unless --realtime; its `scenario` component (lola_scenario) plays and measures it and ends the graph. The
     scenario's `stabilizer: {mode, horizon_s}` goes to the graph as the vars
     `stabilizer_mode` (off | heuristic | mpc, default off) and `stabilizer_horizon_s`
     (default 0.8, in (0.1, 2] s), checked here with an error naming the file and key.
  3. tools/plot_scenario.py plots the per-tick log, tools/plot_record.py the recorder's
     record.csv against the plan; the exit code is 0 iff the scenario's
     success criteria hold.
"""

import json
import os
import re
import subprocess
import sys
import time

import yaml

import graph
import netns
import supervisor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "security"))
import secure_graph  # noqa: E402  (deploy/security: --secure)


def run(args, *, root, bin_dir, runs_dir, domain):
    scenario_path = _scenario_path(root, args.scenario)
    name = os.path.splitext(os.path.basename(scenario_path))[0]
    out = os.path.abspath(args.out or os.path.join(runs_dir, f"scenario-{name}-{time.strftime('%Y%m%d-%H%M%S')}"))
    os.makedirs(out, exist_ok=True)
    played = os.path.join(out, "scenario.yaml")
    _write_with_overrides(scenario_path, args.set, played)
    sim_config = os.path.join(out, "sim_config.yaml")
    # Without --set the copy is the file itself: check the user's file, so that the errors name
    # it (the copy's lines differ from the source's only with --set, and then its header says so).
    checked = played if args.set else scenario_path
    check = subprocess.run([os.path.join(bin_dir, "lola_scenario"), "--scenario", checked, "--check",
                            "--sim-config", os.path.join(root, "config", "lola_sim.yaml"),
                            "--sim-config-out", sim_config], capture_output=True, text=True)
    if check.returncode != 0:
        message = (check.stderr or check.stdout).strip()
        if args.set:  # the copy's lines are not the user's: name the file and the overrides
            sets = ", ".join(f"--set {k}={v}" for k, v in args.set)
            message = re.sub(re.escape(played) + r"(:\d+)?:", f"{_display(scenario_path)} ({sets}):",
                             message)
        print(message)
        print(f"compose: the scenario {scenario_path} is not valid; nothing was started")
        return 1
    try:
        stabilizer_mode, stabilizer_horizon_s = stabilizer_vars(scenario_path, played, args.set)
    except ValueError as error:
        print(error)
        print(f"compose: the scenario {scenario_path} is not valid; nothing was started")
        return 1
    mode = "--realtime" if args.realtime else "--lockstep"
    device = getattr(args, "device", "sim") or "sim"
    try:
        link_vars = link_fault_vars(device, getattr(args, "link_fault", []) or [])
    except ValueError as error:
        print(error)
        return 2
    loaded = graph.load(os.path.join(root, "deploy", "graphs", DEVICES[device]),
                        {"scenario": played, "out": out, "sim_config": sim_config, "mode": mode,
                         # realtime: the device loop, hal and controller at SCHED_FIFO (a
                         # warning, not an error, where the rights are missing); observer and
                         # mpc_stabilizer below them, above everything else: without it the
                         # MPC cycle's p99 was 3.8-4.6 ms, with it 2.1-2.2 ms (README)
                         "rt_priority": "20" if args.realtime else "0",
                         "rt_priority_estimation": "10" if args.realtime else "0",
                         "stabilizer_mode": stabilizer_mode,
                         "stabilizer_horizon_s": stabilizer_horizon_s, **link_vars})
    loaded = secure_graph.apply(args, loaded, root)  # --secure (deploy/security/README.md)
    pair = None
    if getattr(args, "two_hosts", False):  # deploy/README.md, "Two hosts"; netns.py
        try:
            pair = netns.Pair(netns.check_prefix(args.netns_prefix or netns.DEFAULT_PREFIX))
        except netns.NetnsError as error:
            print(f"compose: {error}")
            return 2
        loaded = netns.force_udp(loaded, graph)
    hosts = ", two hosts (network namespaces), UDP only" if pair else ""
    print(f"[run] scenario {name} ({'realtime' if args.realtime else 'lockstep'}, device {device}, stabilizer "
          f"{stabilizer_mode}, horizon {stabilizer_horizon_s} s{hosts}), results in {_display(out)}", flush=True)
    if pair is None:
        outcome, run_dir = supervisor.run_graph(loaded, root=root, bin_dir=bin_dir, runs_dir=runs_dir, domain=domain)
    else:
        try:
            outcome, run_dir = _run_on_two_hosts(loaded, pair, out, root=root, bin_dir=bin_dir, runs_dir=runs_dir,
                                                 domain=domain)
        except netns.NetnsError as error:
            print(f"compose: {error}", flush=True)
            return 1
    plots = getattr(args, "plots", True)
    plot = _plot(root, out) if plots else None
    record_plots = _plot_record(root, out) if plots else []
    print()
    print(f"[run] metrics: {_display(os.path.join(out, 'metrics.json'))}")
    if plot:
        print(f"[run] plot:    {_display(plot)}")
    if record_plots:
        print(f"[run] record:  {_display(os.path.join(out, 'record.csv'))}; plots vs plan: "
              + ", ".join(os.path.basename(p) for p in record_plots))
    print(f"[run] logs:    {_display(run_dir)}")
    if outcome.exit_code != 0:
        print(f"[run] FAILED: {outcome.reason}")
        return 1
    return 0


def _run_on_two_hosts(loaded, pair, out, **run_options):
    """Runs the graph split over the pair of network namespaces (created for the run and
    removed after unless they were there already) and writes two_hosts.json into `out`:
    where each component ran and what crossed the veth pair during the run."""
    where = netns.placement(loaded.components, pair)
    with netns.held(pair):
        before = netns.counters(pair)
        outcome, run_dir = supervisor.run_graph(loaded, netns=where, **run_options)
        after = netns.counters(pair)
    crossed = {side: {key: after[side][key] - before[side][key] for key in after[side]} for side in after}
    report = {"device_namespace": pair.device, "controllers_namespace": pair.controllers,
              "addresses": {"device": f"{netns.DEVICE_ADDRESS}/{netns.SUBNET_PREFIX_LEN}",
                            "controllers": f"{netns.CONTROLLERS_ADDRESS}/{netns.SUBNET_PREFIX_LEN}"},
              "interfaces": {"device": netns.DEVICE_IF, "controllers": netns.CONTROLLERS_IF},
              "transport": "udp", "placement": where, "veth_during_run": crossed}
    with open(os.path.join(out, "two_hosts.json"), "w", encoding="utf-8") as stream:
        json.dump(report, stream, indent=2)
        stream.write("\n")
    device = crossed["device"]
    print(f"[run] two hosts: {device['tx_bytes']} bytes ({device['tx_packets']} packets) device -> controllers, "
          f"{device['rx_bytes']} bytes ({device['rx_packets']} packets) controllers -> device over the veth pair",
          flush=True)
    return outcome, run_dir


# `compose run --device NAME`: the graph with that device side. Only the device entries of
# the two graphs differ (tests/integration/hardware_bridge).
DEVICES = {"sim": "sim.yaml", "hw": "hw.yaml"}

LINK_FAULTS = {"drop": "fraction", "corrupt": "fraction", "duplicate": "fraction",
               "reorder": "fraction", "delay_ms": "ms", "seed": "seed"}


def link_fault_vars(device, faults):
    """`--link-fault KEY=VALUE`s as the hw graph's link_* vars (ValueError names a bad one)."""
    if faults and device != "hw":
        raise ValueError("compose: --link-fault needs --device hw")
    out = {}
    for key, value in faults:
        kind = LINK_FAULTS.get(key)
        if kind is None:
            raise ValueError(f"compose: --link-fault {key}: not one of {', '.join(LINK_FAULTS)}")
        try:
            number = int(value) if kind == "seed" else float(value)
        except ValueError:
            raise ValueError(f"compose: --link-fault {key}={value}: not a number") from None
        if (kind == "fraction" and not 0.0 <= number <= 1.0) or number < 0:
            raise ValueError(f"compose: --link-fault {key}={value}: out of range")
        out["link_" + key] = value
    return out


STABILIZER_MODES = ("off", "heuristic", "mpc")
DEFAULT_STABILIZER = {"mode": "off", "horizon_s": 0.8}
HORIZON_RANGE_S = (0.1, 2.0)  # (exclusive, inclusive]


def stabilizer_vars(source, played, overrides=()):
    """The graph vars (stabilizer_mode, stabilizer_horizon_s) of the scenario `played` (the
    copy with the --set overrides applied), as strings. ValueError names the scenario file
    `source`, the line of the key there (or the --set that gave it) and the key."""
    with open(played, encoding="utf-8") as stream:
        document = yaml.load(stream, Loader=_Yaml12Loader) or {}
    section = document.get("stabilizer", {}) if isinstance(document, dict) else {}
    if section is None:
        section = {}
    if not isinstance(section, dict):
        raise ValueError(_where(source, overrides, "stabilizer") + "stabilizer: not a mapping")
    mode = section.get("mode", DEFAULT_STABILIZER["mode"])
    horizon = section.get("horizon_s", DEFAULT_STABILIZER["horizon_s"])
    if not isinstance(mode, str) or mode not in STABILIZER_MODES:
        raise ValueError(_where(source, overrides, "stabilizer.mode")
                         + f"stabilizer.mode: '{mode}' is not one of {', '.join(STABILIZER_MODES)}")
    if (isinstance(horizon, bool) or not isinstance(horizon, (int, float))
            or not HORIZON_RANGE_S[0] < horizon <= HORIZON_RANGE_S[1]):
        raise ValueError(_where(source, overrides, "stabilizer.horizon_s")
                         + f"stabilizer.horizon_s: '{horizon}' is not a number in "
                         f"({HORIZON_RANGE_S[0]:g}, {HORIZON_RANGE_S[1]:g}] s")
    return mode, repr(float(horizon))


def _where(source, overrides, key):
    """'FILE:LINE: ' of `key` (dotted) in the scenario file, or 'FILE (--set K=V): '."""
    for set_key, value in overrides or ():
        if set_key == key or key.startswith(set_key + "."):
            return f"{_display(source)} (--set {set_key}={value}): "
    try:
        with open(source, encoding="utf-8") as stream:
            node = yaml.compose(stream, Loader=_Yaml12Loader)
        line = node.start_mark.line + 1 if node is not None else 1
        for part in key.split("."):
            if not isinstance(node, yaml.MappingNode):
                break
            found = [(k, v) for k, v in node.value if k.value == part]
            if not found:
                break
            line = found[0][0].start_mark.line + 1
            node = found[0][1]
        return f"{_display(source)}:{line}: "
    except (OSError, yaml.YAMLError):
        return f"{_display(source)}: "


def _scenario_path(root, name):
    if os.path.exists(name):
        return os.path.abspath(name)
    candidate = os.path.join(root, "config", "scenarios", name if name.endswith(".yaml") else name + ".yaml")
    if os.path.exists(candidate):
        return candidate
    raise FileNotFoundError(f"no scenario '{name}' (a path, or a name in config/scenarios/)")


class _Yaml12Loader(yaml.SafeLoader):
    """YAML 1.2 booleans: only true/false (PyYAML's 1.1 reads `off`, `no`, `on` as booleans,
    and `mode: off` must stay the string lola_scenario expects)."""


_Yaml12Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
    list("tTfF"))


def _write_with_overrides(source, overrides, target):
    with open(source, encoding="utf-8") as stream:
        text = stream.read()
    if overrides:
        document = yaml.load(text, Loader=_Yaml12Loader) or {}
        for key, value in overrides:
            node = document
            parts = key.split(".")
            for part in parts[:-1]:
                node = node.setdefault(part, {})
                if not isinstance(node, dict):
                    raise ValueError(f"--set {key}: '{part}' is not a mapping in {source}")
            node[parts[-1]] = yaml.load(value, Loader=_Yaml12Loader)
        text = f"# {source} with --set {', '.join(k + '=' + v for k, v in overrides)}\n" + yaml.safe_dump(
            document, sort_keys=False)
    with open(target, "w", encoding="utf-8") as stream:
        stream.write(text)


def _plot(root, out):
    log = os.path.join(out, "log.csv")
    if not os.path.exists(log):
        return None
    png = os.path.join(out, "scenario.png")
    done = subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "plot_scenario.py"), log, png],
                          capture_output=True, text=True)
    if done.returncode != 0:
        print(f"[run] no plot: {(done.stderr or done.stdout).strip()}")
        return None
    return png


def _plot_record(root, out):
    """The recorder's plots (inclination, CoM, feet vs plan, forces), if it recorded."""
    if not os.path.exists(os.path.join(out, "record.csv")):
        return []
    done = subprocess.run(["/usr/bin/python3", os.path.join(root, "tools", "plot_record.py"), out],
                          capture_output=True, text=True)
    if done.returncode != 0:
        print(f"[run] no record plots: {(done.stderr or done.stdout).strip()}")
        return []
    names = ["inclination.png", "com.png", "feet.png", "forces.png"]
    return [os.path.join(out, n) for n in names if os.path.exists(os.path.join(out, n))]


def _display(path):
    relative = os.path.relpath(path)
    return path if relative.startswith("..") else relative
