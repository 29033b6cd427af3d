"""A uid per running kernel, leased with a file lock.

The process limit (``RLIMIT_NPROC``) counts per uid across every process of that uid, so
two kernels running at once under one uid share it: one fork bomb would starve the other.
Each kernel therefore takes the first uid nobody holds, from a range reserved for
kinegrade, by locking ``<LEASES>/<uid>`` (``flock``: the lock ends with the process that
held it, however it ended). Process pools, Dask workers and separate ``kinegrade``
commands on one machine all draw from the same locks.

The leases and the per-uid working folders live under :data:`RUN_ROOT`, never under a fixed
name in world-writable ``/tmp`` (where any local account could make the folder first and stop
every kernel from starting): ``KINEGRADE_RUN_DIR`` if set, else ``/run/kinegrade`` for root (only
root may write ``/run``), else ``~/.cache/kinegrade/run``. Each folder is made without following
links and checked: a directory, owned by this user, not a link, with the mode it should have.
"""

from __future__ import annotations

import fcntl
import os
import signal
import stat
from contextlib import contextmanager
from pathlib import Path

BASE_UID = 62000
UID_COUNT = 1000


def _run_root() -> Path:
    if os.environ.get("KINEGRADE_RUN_DIR"):
        return Path(os.environ["KINEGRADE_RUN_DIR"])
    if os.geteuid() == 0 and os.access("/run", os.W_OK):
        return Path("/run/kinegrade")
    return Path.home() / ".cache" / "kinegrade" / "run"


#: The private folder of the leases and working folders (see the module docstring).
RUN_ROOT = _run_root()
LEASES = RUN_ROOT / "uids"
#: Per-uid working folders (runtime folders, read-only files): emptied whenever the uid is leased,
#: so what a killed grader left behind goes with the next lease.
WORK = RUN_ROOT / "run"


def private_dir(path: Path, mode: int) -> Path:
    """``path`` made if missing (its parents too, 0700 where they are new) and checked: a real directory, owned by
    this user, not a link; its mode set to ``mode``. RuntimeError naming the folder otherwise."""
    for parent in reversed(path.parents):
        if not parent.exists():
            try:
                parent.mkdir(mode=0o700)
            except FileExistsError:
                pass
    try:
        path.mkdir(mode=mode)  # mkdir never follows a link: a link in the way is an existing entry, refused below
    except FileExistsError:
        pass
    st = os.lstat(path)
    if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid():
        raise RuntimeError(f"{path} is not a folder owned by this user (a link, a file or another user's); "
                           f"remove it, or set KINEGRADE_RUN_DIR to a private folder")
    os.chmod(path, mode)  # a directory of ours (checked above) in a folder only we may write
    return path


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
    private_dir(RUN_ROOT, 0o711)  # the leased uids pass through it to their working folders
    return private_dir(LEASES, 0o700)


def work_dir(uid: int) -> Path:
    """The working folder of ``uid``'s kernels (root's, mode 0711), emptied of what earlier leases left."""
    for d in (RUN_ROOT, WORK, WORK / str(uid)):
        private_dir(d, 0o711)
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
