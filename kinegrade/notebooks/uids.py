"""A uid per running kernel, leased with a file lock.

The process limit (``RLIMIT_NPROC``) counts per uid across every process of that uid, so
two kernels running at once under one uid share it: one fork bomb would starve the other.
Each kernel therefore takes the first uid nobody holds, from a range reserved for
kinegrade, by locking ``<LEASES>/<uid>`` (``flock``: the lock ends with the process that
held it, however it ended). Process pools, Dask workers and separate ``kinegrade``
commands on one machine all draw from the same locks.
"""

from __future__ import annotations

import fcntl
import os
import signal
from contextlib import contextmanager
from pathlib import Path

BASE_UID = 62000
UID_COUNT = 1000
LEASES = Path("/tmp/kinegrade-uids")


def processes_of(uid: int) -> list:
    """Pids of the processes whose real uid is ``uid``."""
    out = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/status") as fh:
                for line in fh:
                    if line.startswith("Uid:"):
                        if int(line.split()[1]) == uid:
                            out.append(int(entry.name))
                        break
        except (OSError, ValueError):
            pass
    return out


def _leases_dir() -> Path:
    LEASES.mkdir(mode=0o700, exist_ok=True)
    st = LEASES.lstat()
    if not LEASES.is_dir() or LEASES.is_symlink() or st.st_uid != os.geteuid():
        raise RuntimeError(f"{LEASES} is not a folder owned by this user; the uid leases cannot be kept there")
    os.chmod(LEASES, 0o700)
    return LEASES


@contextmanager
def uid_lease():
    """Hold a free sandbox uid for the block; yields the uid.

    Any process still running under that uid (left by a crashed earlier run) is killed
    first, so the kernel starts with the whole process limit.
    """
    folder = _leases_dir()
    for uid in range(BASE_UID + 1, BASE_UID + 1 + UID_COUNT):
        fd = os.open(folder / str(uid), os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        try:
            for pid in processes_of(uid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass
            yield uid
        finally:
            os.close(fd)  # releases the lock
        return
    raise RuntimeError(f"all {UID_COUNT} sandbox uids are in use")
