"""Removal of Fast DDS shared-memory leftovers in /dev/shm.

A Fast DDS process that dies without cleaning up (SIGKILL, crash) leaves its SHM transport
ports and segments and its data-sharing pools behind. `fastdds shm clean` removes the port
and segment files whose lock is free, but not the data-sharing pools. A file is a leftover
when no live process has it open or mapped: files in use, by this graph or any other graph
on the machine, are never touched.
"""

import os
import shutil
import subprocess

SHM_DIR = "/dev/shm"
FASTDDS_PREFIXES = ("fastrtps_", "fast_datasharing_", "sem.fastrtps_", "sem.fast_datasharing_")


def fastdds_files():
    """The Fast DDS files in /dev/shm, as full paths."""
    try:
        names = os.listdir(SHM_DIR)
    except OSError:
        return set()
    return {os.path.join(SHM_DIR, name) for name in names if name.startswith(FASTDDS_PREFIXES)}


def clean(log):
    """Runs `fastdds shm clean`, then removes the unused files it leaves. log(str) reports."""
    fastdds = shutil.which("fastdds")
    if fastdds:
        try:
            result = subprocess.run([fastdds, "shm", "clean"], stdin=subprocess.DEVNULL,
                                    capture_output=True, text=True, timeout=30, check=False)
            if result.returncode != 0:
                last = (result.stderr.strip().splitlines() or ["no message"])[-1]
                log(f"`fastdds shm clean` failed (exit {result.returncode}): {last}")
        except (OSError, subprocess.TimeoutExpired) as error:
            log(f"`fastdds shm clean` failed: {error}")
    removed = remove_unused()
    if removed:
        log(f"removed {len(removed)} unused Fast DDS shared-memory file(s): "
            f"{' '.join(os.path.basename(path) for path in removed)}")
    return removed


def remove_unused():
    # List the files before scanning the processes: a file created after the listing is not
    # considered, and one created before it is open (shm_open) or mapped by its creator by
    # the time /proc is read.
    candidates = {path for path in fastdds_files() if _owned_by_us(path)}
    if not candidates:
        return []
    in_use = _paths_in_use()
    removed = []
    for path in sorted(candidates - in_use):
        try:
            os.unlink(path)
            removed.append(path)
        except FileNotFoundError:
            pass  # removed meanwhile, by `fastdds shm clean` of another run for instance
        except PermissionError:
            pass
    return removed


def _owned_by_us(path):
    # Files of other users are not ours to judge: their processes may be hidden from us in
    # /proc, and the sticky /dev/shm would refuse the removal anyway.
    try:
        return os.stat(path).st_uid == os.geteuid()
    except OSError:
        return False


def _paths_in_use():
    """Every /dev/shm path that a live process has open or mapped."""
    in_use = set()
    prefix = SHM_DIR + "/"
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        # Open files first, then mappings: a process that maps a file and then closes it is
        # seen in one of the two whatever the timing.
        try:
            for fd in os.listdir(f"/proc/{pid}/fd"):
                try:
                    target = os.readlink(f"/proc/{pid}/fd/{fd}")
                except OSError:
                    continue
                if target.startswith(prefix):
                    in_use.add(target)
            with open(f"/proc/{pid}/maps", encoding="utf-8", errors="replace") as maps:
                for line in maps:
                    fields = line.split(maxsplit=5)
                    if len(fields) == 6 and fields[5].startswith(prefix):
                        in_use.add(fields[5].rstrip("\n").removesuffix(" (deleted)"))
        except OSError:
            continue  # the process ended meanwhile, or is another user's
    return in_use
