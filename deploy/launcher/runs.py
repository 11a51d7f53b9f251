"""Run directories, the control socket protocol and the per-run DDS domain lease.

A run directory runs/<id>/ holds everything about one `up`: graph.yaml, compose.log, one
<name>.log per component, state.json and control.sock. The run is live while its compose
process accepts connections on control.sock.
"""

import errno
import fcntl
import json
import os
import secrets
import socket
import time

CONTROL_SOCKET = "control.sock"
STATE_FILE = "state.json"
# sockaddr_un.sun_path holds 108 bytes including the terminating NUL.
_MAX_SOCKET_PATH = 107

DOMAIN_LOCK_DIR = "/tmp/lola-compose-domains"
# Automatic domains. 100..232 stay free for explicit ids: the tests use 101..199
# (tests/CMakeLists.txt); 232 is the highest id of the default RTPS port mapping.
DOMAIN_POOL = range(10, 100)


class RunError(Exception):
    """A run cannot be found or reached; the message says which and why."""


def new_run_id(graph_name):
    return f"{time.strftime('%Y%m%d-%H%M%S')}-{graph_name}-{secrets.token_hex(2)}"


def socket_path(run_dir):
    path = os.path.join(run_dir, CONTROL_SOCKET)
    if len(path.encode()) > _MAX_SOCKET_PATH:
        raise RunError(f"{path}: longer than the {_MAX_SOCKET_PATH} bytes a unix socket path "
                       "may have; use a shorter --runs-dir")
    return path


def write_json_atomic(path, data):
    """Readers never see a half-written file: write a temporary file, then rename it."""
    temporary = f"{path}.tmp"
    with open(temporary, "w", encoding="utf-8") as stream:
        json.dump(data, stream, indent=2)
        stream.write("\n")
    os.replace(temporary, path)


def read_state(run_dir):
    with open(os.path.join(run_dir, STATE_FILE), encoding="utf-8") as stream:
        return json.load(stream)


def request(run_dir, message, timeout_s=5.0):
    """Sends one request to the compose process of a run and returns its reply (a dict)."""
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as connection:
        connection.settimeout(timeout_s)
        try:
            connection.connect(socket_path(run_dir))
            connection.sendall(json.dumps(message).encode() + b"\n")
            reply = b""
            while not reply.endswith(b"\n"):
                chunk = connection.recv(65536)
                if not chunk:
                    break
                reply += chunk
        except (FileNotFoundError, ConnectionRefusedError):
            raise RunError(f"run {os.path.basename(run_dir)} is not live (its compose process "
                           "has ended)") from None
        except OSError as error:
            raise RunError(f"{socket_path(run_dir)}: {error.strerror or error}") from None
    if not reply:
        raise RunError(f"run {os.path.basename(run_dir)} closed the control connection")
    return json.loads(reply)


def is_live(run_dir):
    try:
        request(run_dir, {"verb": "ping"}, timeout_s=2.0)
        return True
    except RunError:
        return False


def find_run(runs_dir, run_id=None, live=True):
    """The run directory for the outside verbs.

    With run_id: that run. Without: the newest live run, or with live=False the newest run
    at all when none is live (so `ps` and `logs` work after the end).
    """
    if run_id:
        path = os.path.join(runs_dir, run_id)
        if not os.path.isfile(os.path.join(path, STATE_FILE)):
            raise RunError(f"no run '{run_id}' in {runs_dir}")
        return path
    try:
        ids = [entry for entry in os.listdir(runs_dir)
               if os.path.isfile(os.path.join(runs_dir, entry, STATE_FILE))]
    except FileNotFoundError:
        ids = []
    ids.sort(key=lambda entry: _started_at(os.path.join(runs_dir, entry)), reverse=True)
    for entry in ids:
        if is_live(os.path.join(runs_dir, entry)):
            return os.path.join(runs_dir, entry)
    if ids and not live:
        return os.path.join(runs_dir, ids[0])
    raise RunError(f"no live run in {runs_dir} (start one with `compose up`, or name one "
                   "with --run-id)")


def _started_at(run_dir):
    try:
        return float(read_state(run_dir).get("started_at", 0))
    except (OSError, ValueError):
        return 0.0


class DomainLease:
    """Holds a DDS domain id that no other compose run on this machine holds.

    The lease is an flock on /tmp/lola-compose-domains/<id>.lock: the kernel drops it when
    compose ends, however it ends, so a crashed run never keeps its domain.
    """

    def __init__(self):
        self.domain = None
        self._fd = None

    def acquire(self):
        os.makedirs(DOMAIN_LOCK_DIR, exist_ok=True)
        try:  # shared by all users of the machine, like /tmp itself
            os.chmod(DOMAIN_LOCK_DIR, 0o1777)
        except PermissionError:
            pass
        for domain in DOMAIN_POOL:
            fd = _open_lock_file(os.path.join(DOMAIN_LOCK_DIR, f"{domain}.lock"))
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as error:
                os.close(fd)
                if error.errno in (errno.EWOULDBLOCK, errno.EACCES):
                    continue
                raise
            self.domain, self._fd = domain, fd
            return domain
        raise RunError(f"every DDS domain of {DOMAIN_POOL.start}..{DOMAIN_POOL.stop - 1} is "
                       f"held by another compose run (locks in {DOMAIN_LOCK_DIR})")

    def release(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _open_lock_file(path):
    try:
        return os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    except PermissionError:  # created by another user: flock needs only a readable fd
        return os.open(path, os.O_RDONLY | os.O_CLOEXEC)
