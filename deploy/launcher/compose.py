"""compose: starts, watches and stops a graph of processes (see deploy/README.md).

Run by deploy/compose with /usr/bin/python3; needs only the standard library and python3-yaml.
"""

import argparse
import importlib.util
import os
import signal
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GRAPHS_DIR = os.path.join(ROOT, "deploy", "graphs")
DEFAULT_GRAPH = os.path.join(GRAPHS_DIR, "probe.yaml")
MAX_DOMAIN = 232  # the highest domain id of the default RTPS port mapping

if importlib.util.find_spec("yaml") is None:
    sys.exit("compose: python3-yaml is missing: run deploy/setup "
             "(or: sudo apt-get install python3-yaml)")

import demo  # noqa: E402
import envelope  # noqa: E402
import faults  # noqa: E402
import graph  # noqa: E402
import netns  # noqa: E402
import runs  # noqa: E402
import scenario  # noqa: E402
import supervisor  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "deploy", "security"))
import secure_graph  # noqa: E402  (--secure: deploy/security/README.md)


def bin_dir():
    return os.path.abspath(os.environ.get("LOLA_BIN_DIR") or os.path.join(ROOT, "build", "bin"))


def runs_dir(args):
    return os.path.abspath(args.runs_dir or os.path.join(ROOT, "runs"))


# --- verbs ----------------------------------------------------------------------------------

def cmd_demo(args):
    try:
        return demo.run_push_recovery(root=ROOT, bin_dir=bin_dir(), runs_dir=runs_dir(args),
                                domain=_requested_domain(args))
    except (FileNotFoundError, ValueError, OSError) as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1


def cmd_probe(args):
    return demo.run_probe(root=ROOT, bin_dir=bin_dir(), runs_dir=runs_dir(args))


def cmd_up(args):
    loaded = secure_graph.apply(args, graph.load(_graph_path(args.graph), dict(args.var)), ROOT)
    outcome, _ = supervisor.run_graph(loaded, root=ROOT, bin_dir=bin_dir(),
                                      runs_dir=runs_dir(args), domain=_requested_domain(args),
                                      run_id=args.run_id)
    return outcome.exit_code


def cmd_run(args):
    try:
        return scenario.run(args, root=ROOT, bin_dir=bin_dir(), runs_dir=runs_dir(args),
                            domain=_requested_domain(args))
    except (FileNotFoundError, ValueError, OSError) as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1


def cmd_envelope(args):
    try:
        return envelope.run(args, root=ROOT, bin_dir=bin_dir(), runs_dir=runs_dir(args),
                            domain=_requested_domain(args))
    except (envelope.EnvelopeError, FileNotFoundError, ValueError, OSError) as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1


def cmd_faults(args):
    try:
        return faults.run(args, root=ROOT, bin_dir=bin_dir(), runs_dir=runs_dir(args),
                          domain=_requested_domain(args))
    except (faults.FaultsError, FileNotFoundError, ValueError, OSError) as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1


def cmd_netns(args):
    try:
        return netns.main_verb(args)
    except netns.NetnsError as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1


def _requested_domain(args):
    """--domain, else $LOLA_DOMAIN, else None (the run gets a free one)."""
    if args.domain is not None or not os.environ.get("LOLA_DOMAIN"):
        return args.domain
    try:
        return _domain_id(os.environ["LOLA_DOMAIN"], "LOLA_DOMAIN")
    except argparse.ArgumentTypeError as error:
        raise runs.RunError(str(error)) from None


def cmd_down(args):
    run_dir = runs.find_run(runs_dir(args), args.run_id)
    print(runs.request(run_dir, {"verb": "down"})["message"])
    deadline = time.monotonic() + 60  # a few components x the 10 s SIGINT/SIGTERM/SIGKILL
    while runs.is_live(run_dir):
        if time.monotonic() > deadline:
            raise runs.RunError(f"run {os.path.basename(run_dir)} is still stopping after 60 s")
        time.sleep(0.1)
    state = runs.read_state(run_dir)
    print(f"run {state['run_id']} ended, exit code {state['exit_code']}: {state['reason']}")
    return 0


def cmd_ps(args):
    run_dir = runs.find_run(runs_dir(args), args.run_id, live=False)
    try:
        state = runs.request(run_dir, {"verb": "ps"})["state"]
        status = "live"
    except runs.RunError:
        state = runs.read_state(run_dir)
        status = (f"ended, exit code {state['exit_code']}: {state['reason']}"
                  if state["state"] == "ended" else "compose was killed; the state is its last")
    print(f"run {state['run_id']} ({status})")
    print(f"graph {state['graph']}, DDS domain {state['domain']}")
    rows = [("NAME", "STATE", "PID", "RESTARTS", "UP", "LAST EXIT")]
    now = time.time()
    for name, component in state["components"].items():
        up = (f"{now - component['started_at']:.1f} s"
              if component["pid"] and component["started_at"] else "-")
        rows.append((name, component["state"], str(component["pid"] or "-"),
                     str(component["restarts"]), up, _describe_exit(component["exits"])))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        print("  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip())
    return 0


def cmd_logs(args):
    run_dir = runs.find_run(runs_dir(args), args.run_id, live=False)
    components = runs.read_state(run_dir)["components"]
    if args.name not in components:
        raise runs.RunError(f"no component '{args.name}' in run {os.path.basename(run_dir)} "
                            f"(it has {', '.join(components)})")
    with open(os.path.join(run_dir, f"{args.name}.log"), encoding="utf-8",
              errors="replace") as log:
        sys.stdout.write(log.read())
        if not args.follow:
            return 0
        next_check = 0.0
        try:
            while True:
                chunk = log.read()
                if chunk:
                    sys.stdout.write(chunk)
                    continue
                if time.monotonic() >= next_check:
                    if not runs.is_live(run_dir):
                        sys.stdout.write(log.read())
                        return 0
                    next_check = time.monotonic() + 1.0
                time.sleep(0.1)
        except KeyboardInterrupt:
            return 0


def cmd_kill(args):
    run_dir = runs.find_run(runs_dir(args), args.run_id)
    reply = runs.request(run_dir, {"verb": "kill", "name": args.name, "signal": args.signal})
    return _report(reply)


def cmd_restart(args):
    run_dir = runs.find_run(runs_dir(args), args.run_id)
    reply = runs.request(run_dir, {"verb": "restart", "name": args.name})
    if _report(reply) != 0:
        return 1
    # Wait until the new process is ready (or has ended), so scripts can go on from here.
    # The new process is the one with a restart count of `starts` (the count before it).
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        state = runs.read_state(run_dir)
        component = state["components"][args.name]
        if (component["restarts"] >= reply["starts"]
                and component["state"] in ("ready", "exited", "failed")):
            print(f"{args.name}: {component['state']}, pid {component['pid'] or '-'}")
            return 0 if component["state"] != "failed" else 1
        if state["state"] != "running":
            raise runs.RunError(f"the graph stopped before {args.name} was ready: "
                                f"{state['reason']}")
        time.sleep(0.05)
    raise runs.RunError(f"{args.name} is not ready 60 s after the restart")


# --- helpers --------------------------------------------------------------------------------

def _graph_path(name):
    """A path, or the name of a graph in deploy/graphs ("probe")."""
    if not os.path.exists(name):
        candidate = os.path.join(GRAPHS_DIR, f"{name}.yaml")
        if os.path.exists(candidate):
            return candidate
    return name


def _report(reply):
    if not reply.get("ok"):
        print(f"compose: {reply['error']}", file=sys.stderr)
        return 1
    print(reply["message"])
    return 0


def _describe_exit(exits):
    if not exits:
        return "-"
    last = exits[-1]
    if last.get("error"):
        return last["error"]
    return f"code {last['code']}" if last["code"] is not None else last["signal"]


def _domain_id(text, what="--domain"):
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= MAX_DOMAIN:
        raise argparse.ArgumentTypeError(f"{what}: '{text}' is not a domain id 0..{MAX_DOMAIN}")
    return value


def _key_value(text):
    key, separator, value = text.partition("=")
    if not separator or not key:
        raise argparse.ArgumentTypeError(f"'{text}' is not KEY=VALUE")
    return key, value


def _signal_name(text):
    name = text.upper()
    if name.isdigit():
        try:
            return signal.Signals(int(name)).name
        except ValueError:
            pass
    elif not name.startswith("SIG"):
        name = "SIG" + name
    if name not in signal.Signals.__members__:
        raise argparse.ArgumentTypeError(f"'{text}' is not a signal name (KILL, TERM, INT...)")
    return name


def build_parser():
    parser = argparse.ArgumentParser(
        prog="compose",
        description="Starts, watches and stops a graph of processes. See deploy/README.md.")
    verbs = parser.add_subparsers(dest="verb", required=True, metavar="VERB")

    run_options = argparse.ArgumentParser(add_help=False)
    run_options.add_argument("--runs-dir", metavar="DIR",
                             help="where the run directories are (default: runs/)")
    run_options.add_argument("--run-id", metavar="ID",
                             help="which run (default: the newest live one)")

    demo_verb = verbs.add_parser(
        "demo", help="push recovery on the simulation graph (push_in_place.yaml), stabilizer off and mpc; a comparison and plots")
    demo_verb.add_argument("--runs-dir", metavar="DIR",
                           help="where to put the run directories (default: runs/)")
    demo_verb.add_argument("--domain", type=_domain_id, metavar="N",
                           help="DDS domain id (default: $LOLA_DOMAIN, else a free one)")
    probe_verb = verbs.add_parser(
        "probe", help="run the bus probe over SHM, then UDP, and print its latency")
    probe_verb.add_argument("--runs-dir", metavar="DIR",
                            help="where to put the run directories (default: runs/)")

    up = verbs.add_parser("up", help="run a graph in the foreground until it ends or Ctrl-C")
    up.add_argument("--graph", default=DEFAULT_GRAPH, metavar="FILE",
                    help="graph file, or the name of one in deploy/graphs (default: probe)")
    up.add_argument("--domain", type=_domain_id, metavar="N",
                    help="DDS domain id (default: $LOLA_DOMAIN, else a free one)")
    up.add_argument("--var", type=_key_value, action="append", default=[], metavar="KEY=VALUE",
                    help="override a var of the graph (repeatable)")
    up.add_argument("--runs-dir", metavar="DIR",
                    help="where to create the run directory (default: runs/)")
    up.add_argument("--run-id", metavar="ID",
                    help="name of the run directory (default: time, graph name, random)")
    secure_graph.add_arguments(up)

    run_verb = verbs.add_parser(
        "run", help="play a scenario on the simulation graph (lockstep) and measure it")
    run_verb.add_argument("--scenario", required=True, metavar="FILE",
                          help="scenario file, or the name of one in config/scenarios")
    run_verb.add_argument("--out", metavar="DIR",
                          help="where metrics.json, log.csv, the plot go (default: runs/scenario-...)")
    run_verb.add_argument("--realtime", action="store_true",
                          help="pace at 1 kHz of wall time instead of lockstep")
    run_verb.add_argument("--device", choices=scenario.DEVICES, default="sim",
                          help="the device side: sim (graphs/sim.yaml, the simulator on the device "
                               "topics; default) or hw (graphs/hw.yaml: the simulator as the robot "
                               "over the wire protocol, lola_hardware_bridge as the device)")
    run_verb.add_argument("--link-fault", type=_key_value, action="append", default=[],
                          metavar="KEY=VALUE",
                          help="--device hw: a fault of the robot link, both directions: drop, "
                               "corrupt, duplicate, reorder (fractions), delay_ms, seed (repeatable)")
    run_verb.add_argument("--set", type=_key_value, action="append", default=[],
                          metavar="KEY.PATH=VALUE", help="override a scenario key (repeatable)")
    run_verb.add_argument("--domain", type=_domain_id, metavar="N",
                          help="DDS domain id (default: $LOLA_DOMAIN, else a free one)")
    run_verb.add_argument("--runs-dir", metavar="DIR",
                          help="where to create the run directory (default: runs/)")
    run_verb.add_argument("--no-plots", dest="plots", action="store_false",
                          help="write no plots (metrics and logs only)")
    run_verb.add_argument("--two-hosts", action="store_true",
                          help="split the graph over two network namespaces joined by a veth "
                               "pair: the device side (sim, scenario player) in <prefix>-dev "
                               f"({netns.DEVICE_ADDRESS}), the controllers in <prefix>-ctl "
                               f"({netns.CONTROLLERS_ADDRESS}); UDP only; needs root")
    run_verb.add_argument("--netns-prefix", default=netns.DEFAULT_PREFIX, metavar="P",
                          help=f"--two-hosts: the namespaces' prefix (default {netns.DEFAULT_PREFIX}); "
                               "created and removed by the run unless they exist already")
    secure_graph.add_arguments(run_verb)

    netns_verb = verbs.add_parser(
        "netns", help="create (up) or remove (down) the two-host network namespaces, or show them")
    netns_verb.add_argument("action", choices=("up", "down", "status"))
    netns_verb.add_argument("--netns-prefix", default=netns.DEFAULT_PREFIX, metavar="P",
                            help=f"namespaces P-dev and P-ctl (default {netns.DEFAULT_PREFIX})")

    env = verbs.add_parser(
        "envelope", help="the largest push survived per direction and stabilizer mode (bisection)")
    env.add_argument("--directions-deg", default="0,90,180,270", metavar="D1,D2,...",
                     help="push directions, degrees from +x towards +y (default: 0,90,180,270)")
    env.add_argument("--stabilizer", default="off,heuristic,mpc", metavar="M1,M2,...",
                     help="stabilizer modes: off, heuristic, mpc (default: all three)")
    env.add_argument("--duration-s", type=float, default=0.2, metavar="S",
                     help="push duration (default 0.2 s)")
    env.add_argument("--phase", type=float, default=0.1, metavar="P",
                     help="push start after a liftoff, in step times, [0, 1) (default 0.1)")
    env.add_argument("--push-steps", type=int, default=2, metavar="N",
                     help="push after N liftoffs of the same foot, two steps apart (one push per run); "
                          "a force is survived only if it is at each of them (default 2)")
    env.add_argument("--gait", choices=sorted(envelope.GAITS), default="step_in_place",
                     help="step_in_place or walk (config/scenarios/walk_forward.yaml's 0.3 m/s)")
    env.add_argument("--tolerance-Ns", type=float, default=1.0, metavar="J",
                     help="bisection tolerance on the impulse (default 1 N s)")
    env.add_argument("--check-below", type=int, default=4, metavar="N",
                     help="after the bisection also try N pushes at 0.5-1 of the limit; a failure "
                          "there lowers it (default 4)")
    env.add_argument("--recovered-deg", type=float, default=10.0, metavar="DEG",
                     help="a run survives if it did not fall and its |inclination| over its last "
                          "0.2 s stays below this (default 10 deg)")
    env.add_argument("--backend", choices=("graph", "closed_loop"), default="graph",
                     help="graph: compose run (default); closed_loop: lola_closed_loop (fast)")
    env.add_argument("--seed", type=int, default=None, metavar="N",
                     help="the runs' seed (sensor noise; default: the gait scenario's). The mpc's "
                          "figures are chaotic: compare modes over several seeds")
    env.add_argument("--horizon-s", type=float, default=0.8, metavar="S",
                     help="the scenarios' stabilizer.horizon_s (default 0.8)")
    env.add_argument("--start-force-N", type=float, default=None, metavar="F",
                     help="first force tried (default: half the LIPM bound's)")
    env.add_argument("--after-push-s", type=float, default=8.0, metavar="S",
                     help="simulated time after the push's end (default 8 s: with 3 s, falls "
                          "3.5-7 s after a push counted as survived)")
    env.add_argument("--keep-logs", action="store_true",
                     help="keep every run's per-tick log (*.csv, ~6 MB a run); by default only the "
                          "runs at each limit (largest force survived, lowest failure) keep theirs")
    env.add_argument("--mpc-config", metavar="FILE",
                     help="closed_loop backend: this mpc_stabilizer config instead of "
                          "config/mpc_stabilizer.yaml (e.g. another heuristic_gain)")
    env.add_argument("--lsik-config", metavar="FILE",
                     help="closed_loop backend: this local_stabilizer_ik config instead of "
                          "config/local_stabilizer_ik.yaml")
    observer = env.add_mutually_exclusive_group()
    observer.add_argument("--observer", dest="observer", action="store_true", default=True,
                          help="closed_loop backend: run the observer in the loop, as the graph does "
                               "(the default: its estimate instead of phi_m for the local stabilizer "
                               "and the MPC)")
    observer.add_argument("--no-observer", dest="observer", action="store_false",
                          help="closed_loop backend: no observer, phi_m for both controllers "
                               "(every closed-loop figure before the observer was the default)")
    env.add_argument("--observer-config", metavar="FILE",
                     help="closed_loop backend: this observer config instead of config/observer.yaml")
    env.add_argument("--out", metavar="DIR",
                     help="envelope.json, envelope.png, runs/ (default: runs/envelope-<time>)")
    env.add_argument("--domain", type=_domain_id, metavar="N",
                     help="graph backend: DDS domain id (default: $LOLA_DOMAIN, else a free one)")
    env.add_argument("--runs-dir", metavar="DIR", help="where the default --out goes (default: runs/)")

    fault_verb = verbs.add_parser(
        "faults", help="the fault-injection suite: SIGKILL and SIGSTOP/SIGCONT of each component in realtime")
    fault_verb.add_argument("--quick", action="store_true",
                            help="five runs, one kill of each component (the ctest form)")
    fault_verb.add_argument("--seed", type=int, default=1, metavar="N", help="fault times (default 1)")
    fault_verb.add_argument("--trials", type=int, default=None, metavar="N",
                            help="SIGKILLs per component (default 10; --quick: its fixed plan)")
    fault_verb.add_argument("--out", metavar="DIR", help="faults.json and runs/ (default: runs/faults-<time>)")
    fault_verb.add_argument("--domain", type=_domain_id, metavar="N",
                            help="DDS domain id (default: $LOLA_DOMAIN, else a free one)")
    fault_verb.add_argument("--runs-dir", metavar="DIR", help="where the default --out goes (default: runs/)")

    verbs.add_parser("down", parents=[run_options], help="stop a running graph")
    verbs.add_parser("ps", parents=[run_options], help="show the components of a run")
    logs = verbs.add_parser("logs", parents=[run_options], help="print a component's log")
    logs.add_argument("name", metavar="NAME")
    logs.add_argument("-f", "--follow", action="store_true", help="keep printing new lines")
    kill = verbs.add_parser("kill", parents=[run_options],
                            help="send a signal to a component (fault injection)")
    kill.add_argument("name", metavar="NAME")
    kill.add_argument("--signal", type=_signal_name, default="SIGKILL", metavar="SIG",
                      help="signal name or number (default: KILL)")
    restart = verbs.add_parser("restart", parents=[run_options],
                               help="stop a component and start it again")
    restart.add_argument("name", metavar="NAME")
    return parser


VERBS = {"demo": cmd_demo, "probe": cmd_probe, "up": cmd_up, "run": cmd_run, "envelope": cmd_envelope,
         "faults": cmd_faults, "netns": cmd_netns,
         "down": cmd_down, "ps": cmd_ps, "logs": cmd_logs,
         "kill": cmd_kill, "restart": cmd_restart}


def main(argv):
    args = build_parser().parse_args(argv)
    # Children's lines must reach a pipe (a test, `tee`) as they come, not in 8 kB blocks.
    sys.stdout.reconfigure(line_buffering=True)
    try:
        return VERBS[args.verb](args)
    except graph.GraphError as error:
        print(error, file=sys.stderr)
        count = len(error.problems)
        print(f"compose: {count} problem{'s' if count > 1 else ''} in the graph; "
              "nothing was started", file=sys.stderr)
        return 1
    except runs.RunError as error:
        print(f"compose: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C outside a run (a run handles SIGINT itself)
        return 130


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
