"""Runs one graph in the foreground: starts the components in dependency order, gates on
their READY lines, restarts them by policy and stops them all at the end.

Single-threaded by design: one selector loop waits on the children's output pipes, the control
socket and the wakeup pipe that signal handlers write to. SIGCHLD is one of those signals, so a
death is handled as soon as the kernel reports it (no polling, no heartbeats).
"""

import ctypes
import dataclasses
import functools
import json
import os
import selectors
import shlex
import signal
import socket
import subprocess
import sys
import time

import yaml

import runs
import shm

# Stopping one component: the signal, then how long it gets to take effect.
STOP_SEQUENCE = ((signal.SIGINT, 3.0), (signal.SIGTERM, 2.0), (signal.SIGKILL, 5.0))
# A process that stayed up this long has recovered: its retry count and backoff start over.
STABLE_RUN_S = 10.0
EXIT_FAILED = 3
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_MAX_LINE_BYTES = 65536  # a longer line without newline is cut, so memory stays bounded

_PR_SET_PDEATHSIG = 1
_PR_SET_CHILD_SUBREAPER = 36
_libc = ctypes.CDLL(None, use_errno=True)


@dataclasses.dataclass(frozen=True)
class Outcome:
    exit_code: int
    reason: str
    by_user: bool  # stopped by a signal to compose or by `compose down`


def run_graph(graph, *, root, bin_dir, runs_dir, domain=None, run_id=None, netns=None):
    """Runs a loaded graph until it ends; returns (Outcome, run directory).

    netns: component name -> Linux network namespace to start it in (`ip netns exec NS`,
    compose run --two-hosts); components not named run in compose's own.

    Raises graph.GraphError (an executable is missing) or runs.RunError before anything
    starts or any run directory exists.
    """
    run_id = run_id or runs.new_run_id(graph.name)
    run_dir = os.path.join(os.path.abspath(runs_dir), run_id)
    if os.path.exists(run_dir):
        raise runs.RunError(f"{run_dir} exists already; choose another --run-id")
    runs.socket_path(run_dir)  # fail now if the socket path would be too long
    lease = None
    if domain is None:
        lease = runs.DomainLease()
        domain = lease.acquire()
    try:
        launches = graph.resolve(domain=domain, run_dir=run_dir, root=root, bin_dir=bin_dir)
        os.makedirs(run_dir)
        with open(os.path.join(run_dir, "graph.yaml"), "w", encoding="utf-8") as stream:
            stream.write(f"# {graph.path} as run by compose in run {run_id}, "
                         f"DDS domain {domain}.\n")
            yaml.safe_dump(graph.resolved_document(launches), stream, sort_keys=False,
                           default_flow_style=None, width=100)
        return Supervisor(graph, launches, run_dir, domain, root, netns).run(), run_dir
    finally:
        if lease:
            lease.release()


@dataclasses.dataclass
class _Stop:
    reason: str  # "shutdown", "restart" or "ready-timeout"
    stage: int  # index in STOP_SEQUENCE of the signal sent last
    deadline: float  # monotonic time to send the next one


class _LineReader:
    """Splits one output pipe of a child into lines."""

    def __init__(self, stream, pipe):
        self.stream = stream  # "out" or "err"
        self.pipe = pipe
        self.fd = pipe.fileno()
        self._pending = b""
        os.set_blocking(self.fd, False)

    def read(self):
        """(complete lines, whether the pipe is at its end)."""
        chunks, eof = [], False
        while True:
            try:
                chunk = os.read(self.fd, 65536)
            except BlockingIOError:
                break
            if not chunk:
                eof = True
                break
            chunks.append(chunk)
        data = self._pending + b"".join(chunks)
        *lines, self._pending = data.split(b"\n")
        if eof and self._pending or len(self._pending) > _MAX_LINE_BYTES:
            lines.append(self._pending)
            self._pending = b""
        return [line.rstrip(b"\r").decode("utf-8", "replace") for line in lines], eof


class _Component:
    """The runtime side of one component: its current process, state and history."""

    def __init__(self, spec, launch, log_path):
        self.spec = spec
        self.launch = launch
        self.name = spec.name
        self.log = open(log_path, "a", buffering=1, encoding="utf-8")
        # pending -> starting -> ready -> (restarting -> pending ...) -> exited | failed;
        # stopping while compose stops it, stopped once it did.
        self.state = "pending"
        self.proc = None
        self.readers = []
        self.starts = 0
        self.consecutive_restarts = 0
        self.started_at = None  # wall clock, of the current process
        self.ready_at = None
        self.ready_deadline = None  # monotonic
        self.restart_due = None  # monotonic
        self.stop = None  # a _Stop while compose is stopping the process
        self.exits = []

    @property
    def alive(self):
        return self.proc is not None

    def mark(self, text):
        self.log.write(f"{_clock()} --- {text} ---\n")

    def snapshot(self):
        return {"state": self.state, "pid": self.proc.pid if self.proc else None,
                "restarts": max(0, self.starts - 1), "started_at": self.started_at,
                "ready_at": self.ready_at, "exits": list(self.exits)}


# Every start of a component gets a new RTPS participant id (LOLA_PARTICIPANT_ID, read by
# components/bus), hence new unicast ports: a respawned process must not reopen the
# shared-memory port of the process it replaces, whose data Fast DDS 2.9 then loses for good
# (eProsima/Fast-DDS#4728). Ids below 10 are left to processes the launcher did not start
# (tests, probes: Fast DDS gives them the lowest free id); 119 is the largest id whose ports
# stay in the domain's range. After 110 starts in one run the ids wrap around.
FIRST_PARTICIPANT_ID = 10
LAST_PARTICIPANT_ID = 119


class Supervisor:
    def __init__(self, graph, launches, run_dir, domain, root, netns=None):
        self.graph = graph
        self.netns = dict(netns or {})
        self.run_dir = run_dir
        self.run_id = os.path.basename(run_dir)
        self.domain = domain
        self.root = root
        self.order = [_Component(graph.components[name], launches[name],
                                 os.path.join(run_dir, f"{name}.log"))
                      for name in graph.start_order]
        self.components = {c.name: c for c in self.order}
        self.by_pid = {}
        self.next_participant_id = FIRST_PARTICIPANT_ID
        self.outcome = None
        self.shutdown_queue = []
        self.forced = False
        self.started_at = time.time()
        self.selector = selectors.DefaultSelector()
        self.compose_log = open(os.path.join(run_dir, "compose.log"), "a", buffering=1,
                                encoding="utf-8")
        self.prefix_width = max(len(name) for name in [*self.components, "compose"]) + 2
        self.console_open = True
        self.written_state = None

    # --- the loop -------------------------------------------------------------------------

    def run(self):
        wake_read, wake_write = os.pipe2(os.O_NONBLOCK | os.O_CLOEXEC)
        previous_wakeup = signal.set_wakeup_fd(wake_write, warn_on_full_buffer=False)
        # The handlers do nothing: the signal number arriving on the wakeup pipe is the event.
        previous_handlers = {sig: signal.signal(sig, lambda *_: None)
                             for sig in (signal.SIGCHLD, *_STOP_SIGNALS)}
        # Orphans of the components are re-parented to compose, so none can escape the end.
        _libc.prctl(_PR_SET_CHILD_SUBREAPER, 1)
        server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM | socket.SOCK_CLOEXEC)
        try:
            server.bind(runs.socket_path(self.run_dir))
            server.listen(8)
            server.setblocking(False)
            self.selector.register(wake_read, selectors.EVENT_READ,
                                   functools.partial(self._on_wakeup, wake_read))
            self.selector.register(server, selectors.EVENT_READ,
                                   functools.partial(self._on_connect, server))
            self._log(f"run {self.run_id}: graph {self.graph.path}, DDS domain {self.domain}, "
                      f"started {time.strftime('%Y-%m-%d %H:%M:%S')}")
            self._log(f"run directory {self.run_dir}")
            for ns in sorted(set(self.netns.values())):
                names = [c.name for c in self.order if self.netns.get(c.name) == ns]
                self._log(f"network namespace {ns}: {', '.join(names)}")
            shm.clean(self._log_quietly)
            self._settle()
            while self.outcome is None or any(c.alive for c in self.order):
                for key, _ in self.selector.select(self._next_timeout()):
                    # An earlier event of this batch may have closed this file (a reaped
                    # child's pipe) and its number may even be in use again.
                    if self.selector.get_map().get(key.fd) is key:
                        key.data()
                self._fire_timers()
                self._settle()
            self._kill_orphans()
            shm.clean(self._log_quietly)
            self._log(f"run ended, exit code {self.outcome.exit_code}: {self.outcome.reason}")
        finally:
            for c in self.order:  # only after an error in compose itself
                if c.alive:
                    _signal_group(c.proc.pid, signal.SIGKILL)
            server.close()
            try:
                os.unlink(runs.socket_path(self.run_dir))
            except FileNotFoundError:
                pass
            signal.set_wakeup_fd(previous_wakeup)
            for sig, handler in previous_handlers.items():
                signal.signal(sig, handler)
            self.selector.close()
            os.close(wake_read)
            os.close(wake_write)
            self._write_state(ended=True)
            for c in self.order:
                c.log.close()
            self.compose_log.close()
        return self.outcome

    def _settle(self):
        """Starts what may start, notices the end of the graph, and records the state."""
        if self.outcome is None:
            self._start_due_components()
        if self.outcome is None and all(c.state in ("exited", "failed") for c in self.order):
            failed = [c.name for c in self.order if c.state == "failed"]
            if failed:
                self._begin_shutdown(EXIT_FAILED, f"every component has ended; failed: "
                                     f"{', '.join(failed)}")
            else:
                self._begin_shutdown(0, "every component has ended")
        if self.outcome is not None:
            self._advance_shutdown()
        self._write_state()

    def _next_timeout(self):
        deadlines = []
        for c in self.order:
            if c.stop:
                deadlines.append(c.stop.deadline)
            elif c.state == "starting" and c.ready_deadline is not None:
                deadlines.append(c.ready_deadline)
            elif c.state == "restarting":
                deadlines.append(c.restart_due)
        return max(0.0, min(deadlines) - time.monotonic()) if deadlines else None

    def _fire_timers(self):
        now = time.monotonic()
        for c in self.order:
            if c.stop and now >= c.stop.deadline:
                self._escalate(c)
            elif c.state == "starting" and c.ready_deadline is not None and now >= c.ready_deadline:
                self._log(f"{c.name}: no '{c.spec.ready.line}' line within "
                          f"{c.spec.ready.timeout_s:g} s; stopping it")
                self._stop(c, "ready-timeout")
            elif c.state == "restarting" and now >= c.restart_due:
                c.state, c.restart_due = "pending", None

    # --- starting -------------------------------------------------------------------------

    def _start_due_components(self):
        for c in self.order:
            if c.state != "pending":
                continue
            dependencies = [self.components[name] for name in c.spec.depends_on]
            failed = [d.name for d in dependencies if d.state == "failed"]
            if failed:
                self._begin_shutdown(EXIT_FAILED, f"{c.name} cannot start: its dependency "
                                     f"{failed[0]} has failed")
                return
            # A dependency that has ended with success for good (a one-shot job) counts too.
            if all(d.state in ("ready", "exited") for d in dependencies):
                self._spawn(c)

    def _new_participant_id(self):
        """A participant id no process of this run had yet (until the range wraps)."""
        pid = self.next_participant_id
        self.next_participant_id += 1
        if self.next_participant_id > LAST_PARTICIPANT_ID:
            self.next_participant_id = FIRST_PARTICIPANT_ID
        return pid

    def _spawn(self, c):
        env = dict(os.environ, LOLA_DOMAIN=str(self.domain), LOLA_RUN_DIR=self.run_dir,
                   LOLA_ROOT=self.root, LOLA_COMPONENT=c.name, SKIP_DEFAULT_XML_FILE="1",
                   LOLA_PARTICIPANT_ID=str(self._new_participant_id()))
        env.update(c.launch.env)
        argv = [c.launch.executable, *c.launch.args]
        if c.name in self.netns:  # ip execs the program: the pid stays the component's
            argv = ["ip", "netns", "exec", self.netns[c.name], *argv]
        c.starts += 1
        try:
            c.proc = subprocess.Popen(
                argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                env=env, cwd=self.root, start_new_session=True,
                preexec_fn=functools.partial(_die_with_parent, os.getpid()))
        except OSError as error:
            c.mark(f"start {c.starts} failed: {error}")
            c.exits.append({"at": time.time(), "code": None, "signal": None,
                            "error": str(error)})
            self._after_exit(c, True, f"could not be started ({error.strerror})")
            return
        self.by_pid[c.proc.pid] = c
        c.started_at, c.ready_at = time.time(), None
        for stream, pipe in (("out", c.proc.stdout), ("err", c.proc.stderr)):
            reader = _LineReader(stream, pipe)
            c.readers.append(reader)
            self.selector.register(reader.fd, selectors.EVENT_READ,
                                   functools.partial(self._on_output, c, reader))
        c.mark(f"start {c.starts}, pid {c.proc.pid}: {shlex.join(argv)}")
        restart_note = f" (restart {c.starts - 1})" if c.starts > 1 else ""
        self._log(f"{c.name}: started, pid {c.proc.pid}{restart_note}")
        if c.spec.ready:
            c.state = "starting"
            c.ready_deadline = time.monotonic() + c.spec.ready.timeout_s
        else:
            self._mark_ready(c)

    def _mark_ready(self, c):
        c.state, c.ready_at, c.ready_deadline = "ready", time.time(), None
        if c.spec.ready:
            self._log(f"{c.name}: ready after {c.ready_at - c.started_at:.2f} s")

    # --- events ---------------------------------------------------------------------------

    def _on_output(self, c, reader):
        lines, eof = reader.read()
        for line in lines:
            c.log.write(f"{_clock()} {reader.stream} {line}\n")
            self._console(c.name, line)
            if (reader.stream == "out" and c.state == "starting"
                    and line == c.spec.ready.line):
                self._mark_ready(c)
        if eof:
            self._close_reader(c, reader)

    def _close_reader(self, c, reader):
        self.selector.unregister(reader.fd)
        reader.pipe.close()
        c.readers.remove(reader)

    def _on_wakeup(self, fd):
        try:
            signals = os.read(fd, 512)
        except BlockingIOError:
            signals = b""
        for number in signals:
            if number in _STOP_SIGNALS:
                self._on_stop_signal(signal.Signals(number))
        self._reap()  # every time: SIGCHLDs coalesce, and the pipe may have dropped some

    def _on_stop_signal(self, sig):
        if self.outcome is None:
            self._begin_shutdown(0, f"{sig.name} received", by_user=True)
        elif not self.forced:
            self.forced = True
            self._log(f"{sig.name} received again: killing every component now")
            for c in self.order:
                if c.alive:
                    c.stop = _Stop("shutdown", len(STOP_SEQUENCE) - 1,
                                   time.monotonic() + STOP_SEQUENCE[-1][1])
                    _signal_group(c.proc.pid, signal.SIGKILL)

    def _reap(self):
        while True:
            try:
                # WNOWAIT leaves the child a zombie, which keeps its process group id
                # reserved until the rest of the group has been killed.
                info = os.waitid(os.P_ALL, 0, os.WEXITED | os.WNOHANG | os.WNOWAIT)
            except ChildProcessError:
                return
            if info is None:
                return
            c = self.by_pid.pop(info.si_pid, None)
            if c:  # what the component started dies with it
                _signal_group(info.si_pid, signal.SIGKILL)
            _, status = os.waitpid(info.si_pid, 0)
            if c:  # else an orphan that compose adopted as subreaper
                self._on_exit(c, os.waitstatus_to_exitcode(status))

    def _on_exit(self, c, code):
        c.proc.returncode = code
        for reader in list(c.readers):  # the last lines come before the exit in the logs
            self._on_output(c, reader)
            if reader in c.readers:
                self._close_reader(c, reader)
        c.proc = None
        c.exits.append({"at": time.time(), "code": code if code >= 0 else None,
                        "signal": signal.Signals(-code).name if code < 0 else None})
        why = f"exited with code {code}" if code >= 0 else f"killed by {signal.Signals(-code).name}"
        c.mark(why)
        stop, c.stop = c.stop, None
        if stop and stop.reason == "ready-timeout":
            self._after_exit(c, True, f"did not become ready within {c.spec.ready.timeout_s:g} s",
                             stop.reason)
        else:
            self._after_exit(c, code != 0, why, stop.reason if stop else None)

    def _after_exit(self, c, failed, why, stop_reason=None):
        """Decides what follows the end of a component's process: nothing, a restart, the end
        of the graph."""
        if self.outcome is not None or stop_reason == "shutdown":
            c.state = "stopped"
            self._log(f"{c.name}: {why}")
            return
        if stop_reason == "restart":
            c.state, c.consecutive_restarts = "pending", 0
            self._log(f"{c.name}: {why}; starting it again as requested")
            return
        if not failed and c.spec.exits_graph:
            c.state = "exited"
            self._begin_shutdown(0, f"{c.name} has finished")
            return
        if c.ready_at is not None and time.time() - c.ready_at >= STABLE_RUN_S:
            c.consecutive_restarts = 0
        restart = c.spec.restart
        wanted = restart.policy == "always" or (restart.policy == "on-failure" and failed)
        if wanted and (restart.max_retries is None
                       or c.consecutive_restarts < restart.max_retries):
            c.consecutive_restarts += 1
            delay = min(restart.backoff_s * 2 ** (c.consecutive_restarts - 1),
                        restart.backoff_max_s)
            limit = "" if restart.max_retries is None else f"/{restart.max_retries}"
            self._log(f"{c.name}: {why}; restart {c.consecutive_restarts}{limit} "
                      f"in {delay:.2f} s")
            c.state, c.restart_due = "restarting", time.monotonic() + delay
            return
        c.state = "failed" if failed else "exited"
        retries = (f" and has used its {restart.max_retries} restart(s)"
                   if wanted and failed else "")
        self._log(f"{c.name}: {why}{retries}")
        if failed and (c.spec.required or c.spec.exits_graph):
            kind = "required" if c.spec.required else "the graph's job"
            self._begin_shutdown(EXIT_FAILED, f"{c.name} ({kind}) {why}{retries}")
        elif stop_reason == "ready-timeout":  # whatever its role: the graph did not come up
            self._begin_shutdown(EXIT_FAILED, f"{c.name} {why}{retries}")

    # --- stopping -------------------------------------------------------------------------

    def _begin_shutdown(self, exit_code, reason, by_user=False):
        if self.outcome is not None:
            return
        self.outcome = Outcome(exit_code, reason, by_user)
        self._log(f"stopping the graph: {reason}")
        for c in self.order:
            if c.state in ("pending", "restarting"):
                c.state, c.restart_due = "stopped", None
            if c.stop:
                c.stop.reason = "shutdown"
        # Dependents first, so no component sees its inputs vanish while it still runs.
        self.shutdown_queue = [c for c in reversed(self.order) if c.alive]

    def _advance_shutdown(self):
        while self.shutdown_queue and not self.shutdown_queue[0].alive:
            self.shutdown_queue.pop(0)
        if self.shutdown_queue and self.shutdown_queue[0].stop is None:
            self._stop(self.shutdown_queue[0], "shutdown")

    def _stop(self, c, reason):
        sig, _ = STOP_SEQUENCE[0]
        c.stop = _Stop(reason, 0, time.monotonic() + self._stage_wait_s(c, 0))
        c.state, c.ready_deadline = "stopping", None
        _signal_group(c.proc.pid, sig)

    @staticmethod
    def _stage_wait_s(c, stage):
        """How long compose waits after stage's signal: the SIGINT's is the component's
        stop_timeout_s (the graph; 3 s by default), the others are STOP_SEQUENCE's."""
        return c.spec.stop_timeout_s if stage == 0 else STOP_SEQUENCE[stage][1]

    def _escalate(self, c):
        previous_signal, _ = STOP_SEQUENCE[c.stop.stage]
        previous_wait = self._stage_wait_s(c, c.stop.stage)
        stage = c.stop.stage + 1
        if stage < len(STOP_SEQUENCE):
            sig, _ = STOP_SEQUENCE[stage]
            wait_s = self._stage_wait_s(c, stage)
            self._log(f"{c.name}: still running {previous_wait:g} s after "
                      f"{previous_signal.name}; sending {sig.name}")
            c.stop.stage, c.stop.deadline = stage, time.monotonic() + wait_s
            _signal_group(c.proc.pid, sig)
            return
        # Only a process stuck in the kernel survives SIGKILL; waiting longer would not help.
        pid = c.proc.pid
        self.by_pid.pop(pid, None)
        for reader in list(c.readers):
            self._close_reader(c, reader)
        c.exits.append({"at": time.time(), "code": None, "signal": None,
                        "error": "did not end after SIGKILL"})
        c.mark(f"pid {pid} did not end after SIGKILL")
        c.proc, stop, c.stop = None, c.stop, None
        self._after_exit(c, True, f"pid {pid} still there {previous_wait:g} s after SIGKILL; "
                         "giving up on it", stop.reason)

    def _kill_orphans(self):
        """Kills what the components started and left behind outside their process groups."""
        self._reap()  # the orphans that are dead already
        orphans = _children_of(os.getpid())
        for pid in orphans:
            self._log(f"killing pid {pid}, left behind by a component")
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + 2.0
        while orphans and time.monotonic() < deadline:
            try:
                pid, _ = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                break
            if pid:
                orphans.discard(pid)
            else:
                time.sleep(0.01)

    # --- requests from other shells -------------------------------------------------------

    def _on_connect(self, server):
        try:
            connection, _ = server.accept()
        except BlockingIOError:
            return
        connection.setblocking(False)
        self.selector.register(connection, selectors.EVENT_READ,
                               functools.partial(self._on_request, connection, bytearray()))

    def _on_request(self, connection, received):
        try:
            chunk = connection.recv(65536)
        except BlockingIOError:
            return
        except OSError:
            chunk = b""
        received += chunk
        if chunk and b"\n" not in received:
            return
        self.selector.unregister(connection)
        try:
            if b"\n" in received:
                reply = self._handle_request(received)
                connection.settimeout(1.0)
                connection.sendall(json.dumps(reply).encode() + b"\n")
        except OSError:
            pass  # the client went away; nothing to tell it
        finally:
            connection.close()

    def _handle_request(self, received):
        try:
            request = json.loads(received)
            verb = request["verb"]
        except (ValueError, KeyError, TypeError):
            return {"ok": False, "error": "malformed request"}
        if verb == "ping":
            return {"ok": True}
        if verb == "ps":
            return {"ok": True, "state": self._state()}
        if verb == "down":
            if self.outcome is not None:
                return {"ok": True, "message": "the graph is already stopping"}
            self._begin_shutdown(0, "`compose down` requested", by_user=True)
            return {"ok": True, "message": f"stopping run {self.run_id}"}
        c = self.components.get(request.get("name"))
        if c is None:
            return {"ok": False, "error": f"no component '{request.get('name')}' "
                                          f"(the graph has {', '.join(self.components)})"}
        if verb == "kill":
            return self._kill_request(c, request.get("signal", "SIGKILL"))
        if verb == "restart":
            return self._restart_request(c)
        return {"ok": False, "error": f"unknown request '{verb}'"}

    def _kill_request(self, c, signal_name):
        try:
            sig = signal.Signals[signal_name]
        except KeyError:
            return {"ok": False, "error": f"unknown signal '{signal_name}'"}
        if not c.alive:
            return {"ok": False, "error": f"{c.name} is not running (state {c.state})"}
        pid = c.proc.pid
        self._log(f"{c.name}: sending {sig.name} to pid {pid} as requested")
        _signal_group(pid, sig)
        return {"ok": True, "message": f"sent {sig.name} to {c.name} (pid {pid})", "pid": pid}

    def _restart_request(self, c):
        if self.outcome is not None:
            return {"ok": False, "error": "the graph is stopping"}
        # "starts" lets the client recognize the new process in state.json.
        if c.state in ("starting", "ready"):
            pid = c.proc.pid
            self._log(f"{c.name}: restart requested; stopping pid {pid}")
            self._stop(c, "restart")
            return {"ok": True, "message": f"restarting {c.name} (pid {pid})", "starts": c.starts}
        if c.state in ("restarting", "exited", "failed"):
            self._log(f"{c.name}: restart requested")
            c.state, c.restart_due, c.consecutive_restarts = "pending", None, 0
            return {"ok": True, "message": f"starting {c.name}", "starts": c.starts}
        return {"ok": False, "error": f"{c.name} is {c.state}; try again when it is not"}

    # --- output ---------------------------------------------------------------------------

    def _console(self, name, line):
        if not self.console_open:
            return
        try:
            sys.stdout.write(f"{'[' + name + ']':<{self.prefix_width}} {line}\n")
        except BrokenPipeError:  # e.g. `compose up | head`: the run goes on, logs still fill
            self.console_open = False

    def _log(self, message):
        self._log_quietly(message)
        self._console("compose", message)

    def _log_quietly(self, message):
        self.compose_log.write(f"{_clock()} {message}\n")

    def _state(self, ended=False):
        outcome = dataclasses.asdict(self.outcome) if self.outcome else {}
        return {"run_id": self.run_id, "graph": self.graph.path, "graph_name": self.graph.name,
                "domain": self.domain, "compose_pid": os.getpid(), "started_at": self.started_at,
                "state": "ended" if ended else "stopping" if self.outcome else "running",
                "exit_code": outcome.get("exit_code"), "reason": outcome.get("reason"),
                "components": {c.name: c.snapshot() for c in self.order}}

    def _write_state(self, ended=False):
        state = self._state(ended)
        if state != self.written_state:
            runs.write_json_atomic(os.path.join(self.run_dir, runs.STATE_FILE), state)
            self.written_state = state


def _die_with_parent(parent_pid):
    """Runs in the child between fork and exec: SIGKILL it when compose dies, however."""
    _libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent_pid:  # compose died before the line above took effect
        os._exit(1)


def _signal_group(pgid, sig):
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _children_of(parent_pid):
    children = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8", errors="replace") as stat:
                # "pid (comm) state ppid ...": comm may hold spaces and parentheses.
                fields = stat.read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[1]) == parent_pid:
            children.add(int(entry))
    return children


def _clock():
    now = time.time()
    return f"{time.strftime('%H:%M:%S', time.localtime(now))}.{int(now * 1000) % 1000:03d}"
