"""Where an untrusted kernel runs: the sandbox, its limits, its environment and its Python.

Sandboxes, detected at run time (:func:`detect_sandbox`):

- ``bwrap``: bubblewrap builds the kernel's file system from nothing: the system
  directories and the kernel's Python installation read-only (the grader's own package
  masked), a private runtime folder (connection file and IPC sockets), and size-limited
  tmpfs mounts for its home, ``/tmp`` and ``/dev/shm``. It gets its own PID, network,
  IPC and UTS namespaces, a seccomp filter against user namespaces
  (:mod:`.seccomp`), and ends with every process in it.
- ``rlimits-uid`` and ``rlimits`` (fallbacks, **weak**): a separate uid (or none) with a
  private network namespace and ``/proc``, but the host's file system: whatever other
  users may read stays readable, and the scratch folder has no quota. The grader refuses
  them unless the instructor asks for them by name (``--allow-weak-sandbox``).
- ``local``: no sandbox at all, for kinegrade's own notebooks (solutions), never a student's.

Every kind starts the kernel from an allow-listed environment (:func:`kernel_env`), never
the grader's, under ``prlimit`` limits, as a uid leased for that kernel alone
(:mod:`.uids`), in a control group of its own where one can be made (:mod:`.cgroups`).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from functools import lru_cache

SYSTEM_DIRS = ("/usr", "/lib", "/lib64", "/lib32", "/bin", "/sbin", "/etc")
WEAK = ("rlimits-uid", "rlimits")
KINDS = ("bwrap", "rlimits-uid", "rlimits", "local")
#: The student's home inside the bwrap sandbox (a size-limited tmpfs).
HOME = "/home/student"


@dataclass(frozen=True)
class Limits:
    """Per-notebook limits: time in seconds, sizes in bytes."""

    cell_timeout: float = 30.0
    total_timeout: float = 180.0
    memory_bytes: int = 2 * 1024 ** 3
    cpu_seconds: int = 120
    processes: int = 64
    file_bytes: int = 100 * 1024 ** 2
    output_bytes: int = 1024 ** 2
    home_bytes: int = 256 * 1024 ** 2
    tmp_bytes: int = 256 * 1024 ** 2
    shm_bytes: int = 64 * 1024 ** 2
    message_bytes: int = 8 * 1024 ** 2
    cpus: float = 1.0


@dataclass(frozen=True)
class KernelPython:
    """The interpreter kernels run with, and the directories it needs.

    ``site_dirs`` are the ``site-packages`` folders on its ``sys.path`` (a ``.pth`` file
    may add some outside its prefix).
    """

    executable: str
    prefix: str
    base_prefix: str
    site_dirs: tuple


_PROBE = ("import json, sys, numpy, ipykernel; print(json.dumps({'executable': sys.executable, 'prefix': sys.prefix, "
          "'base_prefix': sys.base_prefix, 'path': sys.path}))")


def _site_dirs(paths) -> tuple:
    return tuple(p for p in paths if os.path.isabs(p) and os.path.basename(p) in ("site-packages", "dist-packages")
                 and os.path.isdir(p))


@lru_cache(maxsize=8)
def kernel_python(executable: str | None = None) -> KernelPython:
    """The kernel interpreter: ``executable`` (``--kernel-python``) or this one.

    A dedicated environment with only what students need (numpy, scipy, ipykernel, ...)
    is the best choice; this Python works too, with kinegrade itself masked.
    """
    if executable is None or os.path.realpath(executable) == os.path.realpath(sys.executable):
        return KernelPython(sys.executable, sys.prefix, sys.base_prefix, _site_dirs(sys.path))
    if not os.path.isfile(executable) or not os.access(executable, os.X_OK):
        raise ValueError(f"--kernel-python: {executable!r} is not an executable file")
    try:
        r = subprocess.run([executable, "-I", "-c", _PROBE], capture_output=True, text=True, timeout=60, cwd="/",
                           env=kernel_env("/tmp"))
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ValueError(f"--kernel-python: {executable!r} could not be run ({type(exc).__name__})") from None
    if r.returncode != 0:
        raise ValueError(f"--kernel-python: {executable!r} cannot import numpy and ipykernel "
                         "(install numpy, scipy and ipykernel into that environment)")
    info = json.loads(r.stdout.strip().splitlines()[-1])
    return KernelPython(executable, info["prefix"], info["base_prefix"], _site_dirs(info["path"]))


def kernel_env(home: str, tmp: str = "/tmp") -> dict:
    """The kernel's whole environment: an allow-list, nothing inherited from the grader.

    Examples
    --------
    >>> sorted(kernel_env("/home/student"))[:4]
    ['HOME', 'LANG', 'LC_ALL', 'MKL_NUM_THREADS']
    """
    return {"PATH": "/usr/local/bin:/usr/bin:/bin", "LANG": "C.UTF-8", "LC_ALL": "C.UTF-8", "HOME": home,
            "TMPDIR": tmp, "MPLCONFIGDIR": f"{tmp}/matplotlib", "MPLBACKEND": "Agg", "TERM": "dumb",
            "PYTHONDONTWRITEBYTECODE": "1", "PYTHONNOUSERSITE": "1", "PYTHONHASHSEED": "0",
            "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "PYDEVD_DISABLE_FILE_VALIDATION": "1"}


def _is_grader_entry(name: str) -> bool:
    low = name.lower()
    return low == "kinegrade" or low.startswith(("kinegrade-", "kinegrade.", "kinegrade_")) or \
        (low.startswith("__editable__") and "kinegrade" in low)


def grader_paths(python: KernelPython) -> list:
    """Files and folders of kinegrade itself inside the kernel's view, to be masked.

    The package (its code, templates and example specs with their shipped secret), its
    metadata and any editable-install hook, in every site folder the kernel sees, and
    this running copy's own folders where they lie inside a bound directory.
    """
    found = set()
    for d in python.site_dirs:
        try:
            found |= {os.path.join(d, e.name) for e in os.scandir(d) if _is_grader_entry(e.name)}
        except OSError:
            pass
    import kinegrade

    roots = bound_dirs(python)
    for p in list(kinegrade.__path__):
        p = os.path.realpath(p)
        if any(p == r or p.startswith(r + "/") for r in roots):
            found.add(p)
    return sorted(found)


def bound_dirs(python: KernelPython) -> list:
    """The host directories the bwrap sandbox shows read-only (no duplicates, no nested)."""
    out = []
    for p in SYSTEM_DIRS + (python.base_prefix, python.prefix) + python.site_dirs:
        p = os.path.realpath(p) if p not in SYSTEM_DIRS else p
        if os.path.exists(p) and not any(p == b or p.startswith(b + "/") for b in out):
            out = [b for b in out if not b.startswith(p + "/")] + [p]
    return out


def uid_can_run_python(uid: int, python: KernelPython) -> bool:
    """Whether an unprivileged ``uid`` can start the kernel Python (its prefix may sit in a 0700 home)."""
    if os.geteuid() != 0 or not shutil.which("setpriv"):
        return False
    try:
        r = subprocess.run(["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--", python.executable,
                            "-c", "import ipykernel"], capture_output=True, timeout=30, cwd="/", env=kernel_env("/tmp"))
        return r.returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def describe_sandbox(kind: str) -> str:
    """One line for the report: what isolates the students' kernels."""
    from .cgroups import cgroups_available

    groups = ("a control group per kernel (processes, memory, one CPU)" if cgroups_available()
              else "no control groups here: the per-uid process limit is what counts")
    if kind == "bwrap":
        return ("bubblewrap: a file system of the system folders and the kernel's Python only (kinegrade masked), "
                "size-limited home, /tmp and /dev/shm, no network, own PID/IPC namespaces, no user namespaces "
                f"(seccomp), an allow-listed environment, a uid per running kernel, rlimits, {groups}")
    if kind == "rlimits-uid":
        return ("WEAK fallback (no bubblewrap): a uid per running kernel, rlimits, private network namespace and /proc, "
                f"{groups}; files other users may read stay readable and the scratch folder has no quota")
    if kind == "rlimits":
        return ("WEAK fallback (no bubblewrap, and the kernel Python is not readable by an unprivileged user): the "
                "grader's own user with rlimits and private PID/network namespaces where unshare allows")
    return "none (kinegrade's own notebooks only)"


def detect_sandbox(python: KernelPython | None = None) -> str:
    """``"bwrap"`` when bubblewrap works here; else ``"rlimits-uid"`` or ``"rlimits"`` (see :func:`describe_sandbox`)."""
    python = python or kernel_python()
    bwrap = shutil.which("bwrap")
    if bwrap and os.geteuid() == 0:
        try:
            r = subprocess.run([bwrap, "--ro-bind", "/", "/", "--unshare-net", "--unshare-pid", "true"],
                               capture_output=True, timeout=10)
            if r.returncode == 0:
                return "bwrap"
        except (OSError, subprocess.TimeoutExpired):
            pass
    from .uids import BASE_UID

    return "rlimits-uid" if uid_can_run_python(BASE_UID + 1, python) else "rlimits"


def _parents(path, made):
    out = []
    parts = path.strip("/").split("/")[:-1]
    for k in range(1, len(parts) + 1):
        d = "/" + "/".join(parts[:k])
        if d not in made and d not in SYSTEM_DIRS and d != "/tmp":
            made.add(d)
            out += ["--perms", "0755", "--dir", d]  # bwrap would make them 0700: unreachable for the uid
    return out


# Joins the control groups named before "--", opens the seccomp filter as fd 9 (if any), then runs the rest.
_WRAPPER = ('f="$1"; a="$2"; shift 2; while [ "$1" != "--" ]; do echo $$ > "$1" || exit 97; shift; done; shift; '
            'if [ -n "$f" ]; then exec 9<"$f" || exit 98; fi; if [ -n "$a" ]; then exec 8<"$a" || exit 96; fi; exec "$@"')


def _write_private(path: str, data: bytes) -> None:
    """``data`` into a new file at ``path`` that only this user can read (an existing one is replaced)."""
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)


def sandbox_command(kind: str, python: KernelPython, *, runtime: str, home: str, uid: int, limits: Limits,
                    files: dict, seccomp: str = "", cgroup_procs=(), holder_info_fd: int | None = None) -> list:
    """The command that starts ``python -m ipykernel_launcher`` for one kernel, before its ``-f`` argument.

    ``files`` maps names in the kernel's home to host files bound read-only there
    (``ikin_api.py``); ``seccomp`` is the path of the filter program (bwrap only);
    ``cgroup_procs`` are the control-group files the kernel joins. For bwrap with a filter, bubblewrap's
    options are written to ``seccomp + ".args"`` and read from there (``--args``), so that the
    sandbox's pid 1, whose command line any process in it can read, names no host path. With ``holder_info_fd``
    (bwrap only) the sandbox is the same but runs only a holder (``sleep``): bubblewrap
    writes its namespaces to that descriptor, and the holder prints ``ready`` on its standard
    output once it runs, that is once the sandbox is complete (its root switched, everything
    mounted); a forked kernel then joins it (:mod:`.zygote`).
    """
    if kind not in KINDS:
        raise ValueError(f"sandbox: expected one of {KINDS}; got {kind!r}")
    # env runs before the privilege drop: the uid may not be able to look the interpreter up by itself.
    env = ["env", "-i", *[f"{k}={v}" for k, v in sorted(kernel_env(home, "/tmp" if kind == "bwrap" else home).items())]]
    kernel = [python.executable, "-m", "ipykernel_launcher"]
    options = seccomp + ".args" if kind == "bwrap" and seccomp else ""
    wrapper = ["/bin/sh", "-c", _WRAPPER, "kinegrade-sandbox", seccomp if kind == "bwrap" else "", options,
               *cgroup_procs, "--"]
    if kind == "local":
        return wrapper + env + kernel
    # --data too: the grading worker's own (lower) data limit must not pass to the kernel.
    limit = ["prlimit", f"--as={limits.memory_bytes}", f"--data={limits.memory_bytes}", f"--cpu={limits.cpu_seconds}",
             f"--nproc={limits.processes}", f"--fsize={limits.file_bytes}", "--"]
    drop = ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--"]
    if kind == "bwrap":
        # The private /tmp first: whatever is bound after it stays visible, even under /tmp.
        made, cmd = set(), ["bwrap", "--size", str(limits.tmp_bytes), "--perms", "1777", "--tmpfs", "/tmp"]
        for p in bound_dirs(python):
            cmd += _parents(p, made) + ["--ro-bind", p, p]
        for p in grader_paths(python):
            cmd += ["--perms", "0700", "--tmpfs", p] if os.path.isdir(p) else ["--ro-bind", "/dev/null", p]
        cmd += ["--dev", "/dev", "--proc", "/proc",
                "--size", str(limits.shm_bytes), "--perms", "1777", "--tmpfs", "/dev/shm",
                "--size", str(limits.home_bytes), "--perms", "1777", "--tmpfs", home]
        for name, host in sorted(files.items()):
            cmd += ["--ro-bind", host, f"{home}/{name}"]
        cmd += _parents(runtime, made) + ["--bind", runtime, runtime]
        cmd += ["--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts", "--hostname", "sandbox",
                "--die-with-parent", "--new-session", "--chdir", home]
        if seccomp:
            cmd += ["--seccomp", "9"]
        if holder_info_fd is not None:
            cmd += ["--info-fd", str(holder_info_fd)]
            run = ["/bin/sh", "-c", "echo ready; exec sleep infinity >/dev/null"]
        else:
            run = env + limit + drop + kernel
        if options:  # bubblewrap's options from a file (it closes it): pid 1's command line shows no host path
            _write_private(options, b"\0".join(a.encode() for a in cmd[1:]) + b"\0")
            cmd = ["bwrap", "--args", "8"]
        return wrapper + cmd + ["--"] + run
    prefix = []
    if shutil.which("unshare") and os.geteuid() == 0:
        prefix = ["unshare", "--net", "--pid", "--fork", "--kill-child", "--mount-proc", "--"]
    return wrapper + prefix + env + limit + (drop if kind == "rlimits-uid" else []) + kernel
