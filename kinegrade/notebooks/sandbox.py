"""Running untrusted notebook code: one kernel per notebook, in a sandbox, with limits.

Two sandboxes, detected at run time (:func:`detect_sandbox`):

- ``bwrap``: bubblewrap gives the kernel a read-only view of the system
  directories and the Python installation only, its scratch directory and a
  private runtime directory (connection file and IPC sockets) read-write, a
  private ``/tmp``, and its own PID, network, IPC and UTS namespaces. The key,
  other submissions and our outputs are not in its view at all; there is no
  network; when the sandbox ends every process in it ends.
- ``rlimits`` (fallback): the kernel runs as an unprivileged uid of its own
  (one per parallel slot) in a 0700 scratch directory, with a private network
  namespace where ``unshare`` allows it. Files other users may read remain
  readable, which the report says.

Both apply ``prlimit`` limits (address space, CPU time, processes, file size),
drop to the unprivileged uid (so the process limit applies), use the IPC
transport (no TCP ports for another kernel to reach) and interrupt by message.
Cells run through jupyter_client directly, polling with short timeouts and
watching the kernel process, the cell deadline and the total deadline, so a
dead or hung kernel never blocks the grader (nbclient can wait forever on a
dead kernel, its issue #88). Outputs are capped.
"""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

SYSTEM_DIRS = ("/usr", "/lib", "/lib64", "/bin", "/sbin", "/etc")
BASE_UID = 62000


@dataclass(frozen=True)
class Limits:
    """Per-notebook limits."""

    cell_timeout: float = 30.0
    total_timeout: float = 180.0
    memory_bytes: int = 2 * 1024 ** 3
    cpu_seconds: int = 120
    processes: int = 64
    file_bytes: int = 100 * 1024 ** 2
    output_bytes: int = 1024 ** 2


@dataclass
class CellRun:
    """The outcome of one cell."""

    status: str  # "ok", "error", "timeout", "dead", "total-timeout"
    outputs: list = field(default_factory=list)
    error: str | None = None
    truncated: bool = False


def uid_can_run_python(uid: int) -> bool:
    """Whether an unprivileged ``uid`` can start this Python (its prefix may sit in a 0700 home)."""
    if os.geteuid() != 0 or not shutil.which("setpriv"):
        return False
    try:
        r = subprocess.run(["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--", sys.executable,
                            "-c", "import ipykernel"], capture_output=True, timeout=30, cwd="/")
        return r.returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


def describe_sandbox(kind: str) -> str:
    """One line for the report: what isolates the students' kernels."""
    if kind == "bwrap":
        return ("bubblewrap: read-only system view, private scratch and /tmp, no network, own PID/IPC namespaces, "
                "a separate uid per slot, rlimits (memory, CPU, processes, file size)")
    if kind == "rlimits-uid":
        return ("fallback (no bubblewrap): a separate unprivileged uid per slot, rlimits, a private network namespace; "
                "files readable by other users stay readable")
    return ("fallback (no bubblewrap, and this Python is not readable by an unprivileged user): the grader's own user "
            "with rlimits and private PID/network namespaces where unshare allows; weaker isolation")


def detect_sandbox() -> str:
    """``"bwrap"`` when bubblewrap works here; else ``"rlimits-uid"`` or ``"rlimits"`` (see :func:`describe_sandbox`)."""
    bwrap = shutil.which("bwrap")
    if bwrap and os.geteuid() == 0:
        try:
            r = subprocess.run([bwrap, "--ro-bind", "/", "/", "--unshare-net", "--unshare-pid", "true"],
                               capture_output=True, timeout=10)
            if r.returncode == 0:
                return "bwrap"
        except (OSError, subprocess.TimeoutExpired):
            pass
    return "rlimits-uid" if uid_can_run_python(BASE_UID) else "rlimits"


def _parents(path, made):
    out = []
    parts = path.strip("/").split("/")[:-1]
    for k in range(1, len(parts) + 1):
        d = "/" + "/".join(parts[:k])
        if d not in made and d not in SYSTEM_DIRS and d != "/tmp":
            made.add(d)
            out += ["--perms", "0755", "--dir", d]  # bwrap would make them 0700: unreachable for the uid
    return out


def sandbox_prefix(kind, scratch, runtime, uid, limits: Limits) -> list:
    """The command prefix that starts the kernel inside the sandbox, limited, as ``uid``."""
    limit = ["prlimit", f"--as={limits.memory_bytes}", f"--cpu={limits.cpu_seconds}",
             f"--nproc={limits.processes}", f"--fsize={limits.file_bytes}", "--"]
    drop = ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups", "--"]
    if kind == "bwrap":
        # The private /tmp first: everything bound after it stays visible, even under /tmp
        # (a virtual environment in a checkout under /tmp, the scratch and runtime folders).
        made, cmd, bound = set(), ["bwrap", "--tmpfs", "/tmp"], []
        for p in SYSTEM_DIRS + (sys.base_prefix, sys.prefix):
            if not os.path.exists(p) or any(p == b or p.startswith(b + "/") for b in bound):
                continue
            cmd += _parents(p, made) + ["--ro-bind", p, p]
            bound.append(p)
        for p in (scratch, runtime):
            cmd += _parents(p, made) + ["--bind", p, p]
        cmd += ["--proc", "/proc", "--dev", "/dev", "--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts",
                "--die-with-parent", "--new-session", "--chdir", scratch, "--setenv", "HOME", scratch,
                "--setenv", "MPLCONFIGDIR", "/tmp", "--unsetenv", "JPY_PARENT_PID", "--"]
        return cmd + limit + drop
    prefix = []
    if shutil.which("unshare") and os.geteuid() == 0:
        prefix = ["unshare", "--net", "--pid", "--fork", "--kill-child", "--"]
    return prefix + limit + (drop if kind == "rlimits-uid" else [])


def _kernel_manager_class():
    from jupyter_client import KernelManager

    class SandboxKernelManager(KernelManager):
        """A KernelManager whose kernel starts inside our sandbox, as the sandbox uid."""

        sandbox_cmd: list = []
        sandbox_uid: int = -1

        def write_connection_file(self, **kwargs):
            super().write_connection_file(**kwargs)
            if self.sandbox_uid >= 0:
                os.chown(self.connection_file, self.sandbox_uid, self.sandbox_uid)

        def format_kernel_cmd(self, extra_arguments=None):
            return list(self.sandbox_cmd) + super().format_kernel_cmd(extra_arguments)

    return SandboxKernelManager


class Kernel:
    """One sandboxed kernel for one notebook; use as a context manager."""

    def __init__(self, scratch, kind, uid, limits: Limits):
        self.scratch, self.kind, self.uid, self.limits = scratch, kind, uid, limits
        self.runtime = tempfile.mkdtemp(prefix="kg-runtime-")
        self.started = time.monotonic()
        self.km = self.kc = None
        self.output_bytes = 0

    def __enter__(self):
        if self.kind == "rlimits":
            self.uid = os.geteuid()  # no privilege drop possible (see describe_sandbox)
        for d in (self.scratch, self.runtime):
            os.chown(d, self.uid, self.uid)
            os.chmod(d, 0o700)
        cls = _kernel_manager_class()
        env = {k: v for k, v in os.environ.items() if k not in ("JPY_PARENT_PID",) and not k.startswith("KINEGRADE")}
        env.update({"HOME": self.scratch, "MPLCONFIGDIR": os.path.join(self.scratch, ".mpl"), "PYTHONDONTWRITEBYTECODE": "1"})
        km = cls(kernel_name="python3", transport="ipc", ip=os.path.join(self.runtime, "k"),
                 connection_file=os.path.join(self.runtime, "kernel.json"))
        km.sandbox_cmd = sandbox_prefix(self.kind, self.scratch, self.runtime, self.uid, self.limits)
        km.sandbox_uid = self.uid if self.kind != "rlimits" else -1
        km.kernel_spec.interrupt_mode = "message"
        km.kernel_spec.argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        self.km = km
        km.start_kernel(cwd=self.scratch, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                        stdin=subprocess.DEVNULL)
        self.kc = km.client()
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=max(20.0, self.limits.cell_timeout))
        return self

    def alive(self) -> bool:
        proc = getattr(self.km.provisioner, "process", None)
        return proc is not None and proc.poll() is None

    def exit_code(self):
        proc = getattr(self.km.provisioner, "process", None)
        return None if proc is None else proc.poll()

    def execute(self, code: str, collect=True) -> CellRun:
        """Run one cell with the cell and total deadlines; never blocks on a dead kernel."""
        from nbformat.v4 import output_from_msg

        limits = self.limits
        try:
            msg_id = self.kc.execute(code, store_history=True, allow_stdin=False, stop_on_error=False)
        except Exception as exc:
            self.kill()
            return CellRun("dead", error=f"the kernel could not be reached ({type(exc).__name__})")
        now = time.monotonic()
        deadline = now + limits.cell_timeout
        total_deadline = self.started + limits.total_timeout
        interrupted_at = None
        run = CellRun("ok")
        while True:
            now = time.monotonic()
            if now > total_deadline:
                self.kill()
                run.status = "total-timeout"
                return run
            if not self.alive():
                run.status = "dead"
                return run
            if now > deadline and interrupted_at is None:
                interrupted_at = now
                try:
                    self.km.interrupt_kernel()
                except Exception:
                    pass
            if interrupted_at is not None and now > interrupted_at + 2.0:
                self.kill()
                run.status = "timeout"
                return run
            try:
                msg = self.kc.get_iopub_msg(timeout=0.1)
            except queue.Empty:
                continue
            except Exception as exc:  # the kernel's messages are unreadable (e.g. it patched json.dumps)
                self.kill()
                run.status = "dead"
                run.error = f"the kernel's messages could not be read ({type(exc).__name__})"
                return run
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            kind = msg["msg_type"]
            if kind == "status" and msg["content"].get("execution_state") == "idle":
                if interrupted_at is not None:
                    run.status = "timeout"
                return run
            if kind == "error":
                run.status = "error" if run.status == "ok" else run.status
                run.error = f"{msg['content'].get('ename')}: {msg['content'].get('evalue')}"
            if collect and kind in ("stream", "display_data", "execute_result", "error"):
                size = len(str(msg["content"]))
                if self.output_bytes + size > limits.output_bytes:
                    run.truncated = True
                    continue
                self.output_bytes += size
                try:
                    run.outputs.append(output_from_msg(msg))
                except ValueError:
                    pass

    def kill(self):
        try:
            self.km.shutdown_kernel(now=True)
        except Exception:
            pass

    def __exit__(self, *exc):
        try:
            if self.kc is not None:
                self.kc.stop_channels()
        finally:
            if self.km is not None:
                self.kill()
            shutil.rmtree(self.runtime, ignore_errors=True)
        return False
