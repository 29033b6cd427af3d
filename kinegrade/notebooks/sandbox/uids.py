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
#: Per-uid working folders (runtime folders, read-only files): emptied whenever the uid is leased,
#: so what a killed grader left behind goes with the next lease.
WORK = Path("/tmp/kinegrade-run")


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


def work_dir(uid: int) -> Path:
    """The working folder of ``uid``'s kernels (root's, mode 0711), emptied of what earlier leases left."""
    for d in (WORK, WORK / str(uid)):
        d.mkdir(mode=0o711, exist_ok=True)
        st = d.lstat()
        if d.is_symlink() or st.st_uid != os.geteuid():
            raise RuntimeError(f"{d} is not a folder owned by this user")
        os.chmod(d, 0o711)
    return WORK / str(uid)


def _empty(folder: Path) -> None:
    import shutil

    for entry in folder.iterdir():
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)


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
            _empty(work_dir(uid))
            yield uid
        finally:
            os.close(fd)  # releases the lock
        return
    raise RuntimeError(f"all {UID_COUNT} sandbox uids are in use")
