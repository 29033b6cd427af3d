"""A control group per running kernel: its processes, memory and CPU share, counted together.

rlimits count per process (memory) or per uid (processes); a control group counts the
whole sandbox: every process a student starts, the tmpfs pages they write, and one CPU's
worth of time at most, so a notebook full of spinning processes cannot starve the kernel
graded beside it. Both cgroup versions are handled:

- v1 (one hierarchy per controller under ``/sys/fs/cgroup/<controller>``): a child of
  this process's own group in the ``pids``, ``memory`` and ``cpu`` hierarchies;
- v2 (``/sys/fs/cgroup/cgroup.controllers``): a child of this process's group when the
  controllers can be delegated to it.

Where neither can be written (no root, a read-only ``/sys``), :func:`make_cgroup` returns
None and the per-uid process limit is what counts; the report says which.
"""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path("/sys/fs/cgroup")
CPU_PERIOD_US = 100_000


@dataclass(frozen=True)
class CgroupLimits:
    """What one kernel's group may use."""

    processes: int
    memory_bytes: int
    cpus: float = 1.0


def _own_paths() -> dict:
    """This process's group per controller (``""`` is the v2 unified group)."""
    out = {}
    try:
        text = Path("/proc/self/cgroup").read_text()
    except OSError:
        return out
    for line in text.splitlines():
        _, controllers, path = line.split(":", 2)
        for c in (controllers.split(",") if controllers else [""]):
            out[c] = path
    return out


def _write(path: Path, value) -> bool:
    try:
        path.write_text(str(value))
        return True
    except OSError:
        return False


class Cgroup:
    """One kernel's group: ``procs`` are the files a process joins by writing its pid."""

    def __init__(self, dirs: list, procs: list, version: int):
        self.dirs, self.procs, self.version = dirs, procs, version

    def pids(self) -> set:
        out = set()
        for f in self.procs:
            try:
                out |= {int(p) for p in Path(f).read_text().split()}
            except (OSError, ValueError):
                pass
        return out

    def close(self) -> None:
        """Kill whatever is left in the group and remove it."""
        for _ in range(50):
            left = self.pids()
            if not left:
                break
            for pid in left:
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass
            time.sleep(0.02)
        for d in reversed(self.dirs):
            for _ in range(50):
                try:
                    os.rmdir(d)
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    time.sleep(0.02)


def _v1(name: str, limits: CgroupLimits, own: dict):
    dirs, procs = [], []
    settings = {
        "pids": {"pids.max": limits.processes},
        "memory": {"memory.limit_in_bytes": limits.memory_bytes},
        "cpu": {"cpu.cfs_period_us": CPU_PERIOD_US, "cpu.cfs_quota_us": int(limits.cpus * CPU_PERIOD_US)},
    }
    for controller, values in settings.items():
        base = ROOT / controller
        if not (base / "cgroup.procs").exists():
            return None
        d = base / own.get(controller, "/").lstrip("/") / name
        try:
            d.mkdir(exist_ok=True)
        except OSError:
            return None
        dirs.append(d)
        for f, v in values.items():
            if not _write(d / f, v):
                Cgroup(dirs, [], 1).close()
                return None
        if controller == "memory":
            _write(d / "memory.memsw.limit_in_bytes", limits.memory_bytes)  # no swap either, where accounted
        procs.append(str(d / "cgroup.procs"))
    return Cgroup(dirs, procs, 1)


def _v2(name: str, limits: CgroupLimits, own: dict):
    parent = ROOT / own.get("", "/").lstrip("/")
    if not _write(parent / "cgroup.subtree_control", "+pids +memory +cpu"):
        return None
    d = parent / name
    try:
        d.mkdir(exist_ok=True)
    except OSError:
        return None
    ok = (_write(d / "pids.max", limits.processes) and _write(d / "memory.max", limits.memory_bytes)
          and _write(d / "cpu.max", f"{int(limits.cpus * CPU_PERIOD_US)} {CPU_PERIOD_US}"))
    _write(d / "memory.swap.max", 0)
    if not ok:
        Cgroup([d], [], 2).close()
        return None
    return Cgroup([d], [str(d / "cgroup.procs")], 2)


def make_cgroup(name: str, limits: CgroupLimits):
    """A fresh group named ``name`` with ``limits``, or None where groups cannot be made here."""
    if os.geteuid() != 0:
        return None
    own = _own_paths()
    if (ROOT / "cgroup.controllers").exists():
        return _v2(name, limits, own)
    return _v1(name, limits, own)


def cgroups_available() -> bool:
    """Whether a group can be made here (tries one and removes it)."""
    group = make_cgroup(f"kinegrade-probe-{os.getpid()}", CgroupLimits(processes=8, memory_bytes=64 * 1024 ** 2))
    if group is None:
        return False
    group.close()
    return True
