"""Two hosts on one machine: a pair of Linux network namespaces joined by a veth pair
(`compose netns up|down`, `compose run --two-hosts`; deploy/README.md, "Two hosts").

    <prefix>-dev   the device side (lola_sim, the scenario player)   veth-dev 10.203.0.1/30
    <prefix>-ctl   the controllers (hal, planner, observer, mpc,     veth-ctl 10.203.0.2/30
                   lsik, record)

Each namespace has `lo` up and the route 224.0.0.0/4 on its veth: without a route for the
multicast groups the SPDP announcements of Fast DDS (239.255.0.1) fail with "Network is
unreachable" and nothing is discovered (eProsima/Fast-DDS#167: no gateway on any interface).
The veth ends are created inside the namespaces (`ip link add ... netns`), so the fixed names
never meet in the root namespace and several pairs (different prefixes) can coexist.

Setting up is idempotent (each step is skipped or replaces what is there); tearing down
removes both namespaces, which removes the veth ends with them, and is quiet when they are
gone already. Every component of a two-host run is started through `ip netns exec NS`
(supervisor.py) with `--transport udp`, as on two machines: /dev/shm is shared by every
network namespace, and with the default transports the controllers would talk to each other
over shared memory (across the pair Fast DDS 2.9 uses UDP anyway: its host id, a hash of
the interfaces, differs between the namespaces).
"""

import contextlib
import dataclasses
import errno
import fcntl
import json
import os
import re
import signal
import subprocess

IP = "ip"
SUBNET_PREFIX_LEN = 30
DEVICE_ADDRESS = "10.203.0.1"
CONTROLLERS_ADDRESS = "10.203.0.2"
MULTICAST_ROUTE = "224.0.0.0/4"
DEVICE_IF = "veth-dev"
CONTROLLERS_IF = "veth-ctl"
DEFAULT_PREFIX = "lola"
# The device side of a scenario run: the simulator (with --device hw also the bridge, whose
# robot link is loopback UDP to the simulator), and the scenario player, which measures the
# loop latency from the device's side (device/state k out -> device/command k+1 in, both as
# seen next to the device: two crossings of the veth) and reads sim/truth and publishes
# sim/push and sim/control, the simulator's own topics, where they are made.
DEVICE_COMPONENTS = ("sim", "bridge", "scenario")
LOCK_DIR = "/tmp/lola-compose-netns"

_PREFIX_RE = re.compile(r"[a-z0-9][a-z0-9-]{0,40}\Z")
_NO_RIGHTS = ("Operation not permitted", "Permission denied")


class NetnsError(Exception):
    """A namespace operation failed; the message says which command and why."""


class NoRightsError(NetnsError):
    """The process may not create network namespaces (EPERM/EACCES)."""


@dataclasses.dataclass(frozen=True)
class Pair:
    prefix: str = DEFAULT_PREFIX

    @property
    def device(self):
        return f"{self.prefix}-dev"

    @property
    def controllers(self):
        return f"{self.prefix}-ctl"

    def describe(self):
        return (f"device side in netns {self.device} ({DEVICE_IF} {DEVICE_ADDRESS}/{SUBNET_PREFIX_LEN}), "
                f"controllers in netns {self.controllers} "
                f"({CONTROLLERS_IF} {CONTROLLERS_ADDRESS}/{SUBNET_PREFIX_LEN})")


def check_prefix(prefix):
    if not _PREFIX_RE.match(prefix):
        raise NetnsError(f"--netns-prefix '{prefix}': lower-case letters, digits and '-', "
                         "at most 41 characters, starting with a letter or digit")
    return prefix


def no_rights_message(command, detail):
    return (f"cannot create network namespaces: `{command}` failed: {detail}. "
            "Two hosts need root (CAP_SYS_ADMIN and CAP_NET_ADMIN) to create namespaces and a "
            "veth pair; run it as root (e.g. with sudo) or on a machine where that is allowed")


def _ip(*args, check=True):
    command = [IP, *args]
    try:
        done = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                              timeout=20, check=False)
    except FileNotFoundError:
        raise NetnsError("the `ip` command (iproute2) is missing: apt-get install iproute2") from None
    except subprocess.TimeoutExpired:
        raise NetnsError(f"`{' '.join(command)}` did not end within 20 s") from None
    if check and done.returncode != 0:
        detail = (done.stderr or done.stdout).strip().splitlines()
        detail = detail[-1] if detail else f"exit code {done.returncode}"
        if any(text in detail for text in _NO_RIGHTS):
            raise NoRightsError(no_rights_message(" ".join(command), detail))
        raise NetnsError(f"`{' '.join(command)}` failed: {detail}")
    return done


def namespaces():
    """The names of the existing network namespaces (`ip netns list`)."""
    done = _ip("netns", "list", check=False)
    return {line.split()[0] for line in done.stdout.splitlines() if line.strip()}


def exists(pair):
    """True iff both namespaces of the pair exist."""
    present = namespaces()
    return pair.device in present and pair.controllers in present


def up(pair):
    """Creates what is missing of the pair and (re)applies addresses, links and routes."""
    present = namespaces()
    for name in (pair.device, pair.controllers):
        if name not in present:
            _ip("netns", "add", name)
    if _ip("-n", pair.device, "link", "show", DEVICE_IF, check=False).returncode != 0:
        # One end was left alone (the other namespace was removed by hand): start over.
        _ip("-n", pair.controllers, "link", "del", CONTROLLERS_IF, check=False)
        _ip("link", "add", DEVICE_IF, "netns", pair.device, "type", "veth",
            "peer", "name", CONTROLLERS_IF, "netns", pair.controllers)
    for ns, interface, address in ((pair.device, DEVICE_IF, DEVICE_ADDRESS),
                                   (pair.controllers, CONTROLLERS_IF, CONTROLLERS_ADDRESS)):
        _ip("-n", ns, "link", "set", "lo", "up")
        _ip("-n", ns, "addr", "replace", f"{address}/{SUBNET_PREFIX_LEN}", "dev", interface)
        _ip("-n", ns, "link", "set", interface, "up")
        _ip("-n", ns, "route", "replace", MULTICAST_ROUTE, "dev", interface)


def down(pair):
    """Removes both namespaces (and the veth pair with them); a missing one is no error.
    Returns the names removed."""
    present = namespaces()
    removed = []
    for name in (pair.device, pair.controllers):
        if name in present:
            _ip("netns", "del", name)
            removed.append(name)
    return removed


def counters(pair):
    """{"device": {...}, "controllers": {...}}: rx/tx bytes and packets of each veth end."""
    out = {}
    for side, ns, interface in (("device", pair.device, DEVICE_IF),
                                ("controllers", pair.controllers, CONTROLLERS_IF)):
        done = _ip("-n", ns, "-j", "-s", "link", "show", interface)
        stats = json.loads(done.stdout)[0]["stats64"]
        out[side] = {"rx_bytes": stats["rx"]["bytes"], "rx_packets": stats["rx"]["packets"],
                     "tx_bytes": stats["tx"]["bytes"], "tx_packets": stats["tx"]["packets"]}
    return out


def placement(component_names, pair):
    """component name -> namespace: DEVICE_COMPONENTS on the device side, the rest with the
    controllers."""
    return {name: pair.device if name in DEVICE_COMPONENTS else pair.controllers
            for name in component_names}


def wrap(ns, argv):
    """The command line that runs argv inside network namespace ns."""
    return [IP, "netns", "exec", ns, *argv]


def force_udp(loaded, graph_module):
    """The graph with `--transport udp` for every component (replacing a `--transport X`)."""
    components = {}
    for name, spec in loaded.components.items():
        args = list(spec.args)
        where = spec.executable.where
        texts = [arg.text for arg in args]
        if "--transport" in texts and texts.index("--transport") + 1 < len(args):
            index = texts.index("--transport") + 1
            args[index] = graph_module.Template("udp", args[index].where)
        else:
            args = [arg for arg in args if not arg.text.startswith("--transport=")]
            args += [graph_module.Template("--transport", where), graph_module.Template("udp", where)]
        components[name] = dataclasses.replace(spec, args=tuple(args))
    return dataclasses.replace(loaded, components=components)


@contextlib.contextmanager
def held(pair, log=print):
    """Sets the pair up for the body and removes it after, whatever happens (an exception,
    Ctrl-C, SIGTERM or SIGHUP outside the supervisor's own handling), unless it existed
    before (`compose netns up`): then it is left as it was found. One run per pair at a time
    (an flock in /tmp/lola-compose-netns)."""
    path = os.path.join(LOCK_DIR, f"{pair.prefix}.lock")
    try:
        os.makedirs(LOCK_DIR, exist_ok=True)
        lock = open(path, "w")
    except PermissionError as error:  # another user's (root's) lock: not root ourselves
        raise NoRightsError(no_rights_message(f"open {path}", error.strerror)) from None
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as error:
        lock.close()
        if error.errno in (errno.EAGAIN, errno.EACCES):
            raise NetnsError(f"the namespaces {pair.device}/{pair.controllers} are in use by "
                             "another run; choose another --netns-prefix") from None
        raise
    previous = {sig: signal.signal(sig, _raise_interrupt) for sig in (signal.SIGTERM, signal.SIGHUP)}
    created = False
    try:
        created = not exists(pair)
        up(pair)
        log(f"[netns] {pair.describe()}; "
            f"{'created' if created else 'already there, left in place after the run'}")
        yield pair
    finally:
        try:
            if created or not exists(pair):
                removed = down(pair)
                if removed:
                    log(f"[netns] removed {', '.join(removed)}")
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            lock.close()


def _raise_interrupt(signum, _frame):
    raise KeyboardInterrupt(signal.Signals(signum).name)


def main_verb(args, log=print):
    """`compose netns up|down|status [--netns-prefix P]`."""
    pair = Pair(check_prefix(args.netns_prefix))
    if args.action == "up":
        up(pair)
        log(f"netns up: {pair.describe()}")
        log(f"  e.g. ip netns exec {pair.controllers} <command>; "
            f"remove with: deploy/compose netns down --netns-prefix {pair.prefix}")
        return 0
    if args.action == "down":
        removed = down(pair)
        log(f"netns down: removed {', '.join(removed)}" if removed
            else f"netns down: {pair.device} and {pair.controllers} were not there")
        return 0
    present = namespaces()
    for name in (pair.device, pair.controllers):
        log(f"{name}: {'present' if name in present else 'absent'}")
    if exists(pair):
        for side, values in counters(pair).items():
            log(f"  {side} veth: " + ", ".join(f"{k} {v}" for k, v in values.items()))
        return 0
    return 1
