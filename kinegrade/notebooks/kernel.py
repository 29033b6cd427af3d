"""One kernel for one notebook, started in a sandbox (:mod:`.sandbox`) and talked to over IPC.

Cells run through jupyter_client directly, polling with short timeouts and watching the
kernel process, the cell deadline and the total deadline, so a dead or hung kernel never
blocks the grader (nbclient can wait forever on a dead kernel, its issue #88). The parent
owns every channel: ZeroMQ sockets whose message size is capped before anything is
parsed, and no file the kernel could write for the parent to open. Outputs are capped.
"""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import tempfile
import time
from contextlib import ExitStack
from dataclasses import dataclass, field

from .cgroups import CgroupLimits, make_cgroup
from .sandbox import HOME, KernelPython, Limits, kernel_python, sandbox_command
from .seccomp import userns_filter
from .untrusted import clean_text

#: Messages queued per socket before ZeroMQ drops (with ``Limits.message_bytes``, bounds the parent's memory).
RECEIVE_QUEUE = 32


@dataclass
class CellRun:
    """The outcome of one cell (or one evaluation)."""

    status: str  # "ok", "error", "timeout", "dead", "total-timeout"
    outputs: list = field(default_factory=list)
    error: str | None = None
    truncated: bool = False
    value: str | None = None
    lost_output: bool = False


def _high_pipe() -> tuple:
    """A pipe whose write end is numbered 100 or more: clear of the sandbox wrapper's fd 9 (the seccomp program)."""
    import fcntl

    r, w = os.pipe()
    high = fcntl.fcntl(w, fcntl.F_DUPFD_CLOEXEC, 100)
    os.close(w)
    return r, high


def _read_until(fd: int, end: bytes, timeout: float, limit: int = 65536) -> bytes:
    """What ``fd`` (a pipe) gives until it ends with ``end`` (trailing whitespace aside), EOF, or ``timeout`` seconds."""
    import select

    data, deadline = b"", time.monotonic() + timeout
    while len(data) < limit and not data.rstrip().endswith(end):
        ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            break
        chunk = os.read(fd, 4096)
        if not chunk:
            break
        data += chunk
    return data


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


def _context(limits: Limits):
    import zmq

    ctx = zmq.Context()
    ctx.setsockopt(zmq.MAXMSGSIZE, limits.message_bytes)  # a bigger message drops the connection, unread
    ctx.setsockopt(zmq.RCVHWM, RECEIVE_QUEUE)
    ctx.setsockopt(zmq.LINGER, 0)
    return ctx


class Kernel:
    """One kernel; use as a context manager.

    Parameters
    ----------
    kind : str
        The sandbox (:data:`kinegrade.notebooks.sandbox.KINDS`); ``"local"`` only for our own notebooks.
    limits : Limits
    files : dict
        Name -> bytes, put read-only in the kernel's working folder (``ikin_api.py``).
    python : KernelPython, optional
        The kernel interpreter (default: this one).
    forked : bool
        In a bwrap sandbox, fork the kernel from this process's pre-imported zygote into the
        fresh sandbox (:mod:`.zygote`) instead of starting an interpreter in it (worth it from
        about three kernels per process: the zygote's own start costs about a second); the
        kernel is started the usual way where the zygote cannot run.
    """

    def __init__(self, kind: str, limits: Limits, files: dict | None = None, python: KernelPython | None = None,
                 forked: bool = False):
        self.kind, self.limits, self.files = kind, limits, dict(files or {})
        self.python = python or kernel_python()
        self.forked = forked and kind == "bwrap"
        self.zygote = self.rid = self.holder = None
        self.km = self.kc = self.ctx = None
        self.output_bytes = 0
        self.uid = os.geteuid()
        self.cgroup = None
        self._stack = ExitStack()

    def __enter__(self):
        try:
            self._start()
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def _start(self):
        from .uids import uid_lease, work_dir

        where = None
        if self.kind in ("bwrap", "rlimits-uid"):
            self.uid = self._stack.enter_context(uid_lease())
            where = work_dir(self.uid)
            # The group's task cap sits above the uid's process limit: the sandbox's own helpers count in it.
            self.cgroup = make_cgroup(f"kinegrade-{self.uid}", CgroupLimits(
                self.limits.processes + 16, self.limits.memory_bytes, self.limits.cpus))
            if self.cgroup is not None:
                self._stack.callback(self.cgroup.close)
        self.runtime = tempfile.mkdtemp(prefix="kg-runtime-", dir=where)
        self._stack.callback(shutil.rmtree, self.runtime, True)
        host_files, seccomp = {}, ""
        files_dir = tempfile.mkdtemp(prefix="kg-files-", dir=where)  # root's, outside the sandbox's view
        self._stack.callback(shutil.rmtree, files_dir, True)
        for name, data in self.files.items():
            path = os.path.join(files_dir, name)
            with open(path, "wb") as fh:
                fh.write(data)
            os.chmod(path, 0o644)
            host_files[name] = path
        os.chmod(files_dir, 0o755)
        if self.kind == "bwrap":
            seccomp = os.path.join(files_dir, ".userns.bpf")
            with open(seccomp, "wb") as fh:
                fh.write(userns_filter())
            home = HOME
        elif self.kind == "local":
            home = files_dir
        else:
            home = tempfile.mkdtemp(prefix="kg-scratch-", dir=where)
            self._stack.callback(shutil.rmtree, home, True)
            for name, path in host_files.items():
                shutil.copy(path, os.path.join(home, name))
            os.chown(home, self.uid, self.uid)
            os.chmod(home, 0o700)
        os.chown(self.runtime, self.uid, self.uid)
        os.chmod(self.runtime, 0o700)
        cls = _kernel_manager_class()
        self.ctx = _context(self.limits)
        if self.forked and self._start_forked(cls, home, host_files, seccomp):
            return
        km = self._manager(cls)
        km.sandbox_cmd = sandbox_command(self.kind, self.python, runtime=self.runtime, home=home, uid=self.uid,
                                         limits=self.limits, files=host_files, seccomp=seccomp,
                                         cgroup_procs=self.cgroup.procs if self.cgroup else ())
        km.kernel_spec.interrupt_mode = "message"
        km.kernel_spec.argv = ["-f", "{connection_file}"]
        km.kernel_spec.env = {}
        self.km = km
        km.start_kernel(cwd=home if self.kind != "bwrap" else "/", env={"PATH": "/usr/local/bin:/usr/bin:/bin"}, stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        self.kc = km.client(context=self.ctx)
        self.kc.start_channels()
        self.kc.wait_for_ready(timeout=max(30.0, self.limits.cell_timeout))
        if self.kind != "local":
            self._lock_runtime()
        self.started = time.monotonic()

    def _manager(self, cls):
        """This kernel's KernelManager: IPC sockets and the connection file in its runtime folder, owned by its uid."""
        km = cls(kernel_name="python3", transport="ipc", ip=os.path.join(self.runtime, "k"), context=self.ctx,
                 connection_file=os.path.join(self.runtime, "kernel.json"))
        km.sandbox_uid = self.uid if self.kind != "local" else -1
        return km

    def _lock_runtime(self):
        """Once the kernel is up: it can create nothing more in the runtime folder (which is on the host's disk)."""
        os.chown(self.runtime, 0, 0)
        os.chmod(self.runtime, 0o711)
        os.chown(self.km.connection_file, 0, 0)
        os.chmod(self.km.connection_file, 0o600)

    def _start_forked(self, cls, home, host_files, seccomp) -> bool:
        """Start the kernel from the zygote in a holder sandbox; False (nothing left running) if that cannot be done."""
        import json

        from jupyter_client import BlockingKernelClient

        from .zygote import zygote_for

        z = zygote_for(self.python)
        if z is None:
            return False
        r, w = _high_pipe()
        holder = None
        try:
            cmd = sandbox_command(self.kind, self.python, runtime=self.runtime, home=home, uid=self.uid, limits=self.limits,
                                  files=host_files, seccomp=seccomp, cgroup_procs=self.cgroup.procs if self.cgroup else (),
                                  holder_info_fd=w)
            holder = self.holder = subprocess.Popen(cmd, pass_fds=(w,), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                    stderr=subprocess.DEVNULL, cwd="/",
                                                    env={"PATH": "/usr/local/bin:/usr/bin:/bin"})
            os.close(w)
            w = None
            ready_r = holder.stdout.fileno()
            # bubblewrap reports the namespaces as soon as it made them, before it builds the file system in them:
            # the kernel may join only once the holder runs, in the finished sandbox.
            info = json.loads(_read_until(r, b"}", 30).decode())
            if _read_until(ready_r, b"ready", 30).strip() != b"ready":
                raise RuntimeError("the sandbox did not start")
            namespaces = {ns: int(info[f"{ns}-namespace"]) for ns in ("net", "ipc", "uts", "pid", "mnt")}
            km = self._manager(cls)
            km.write_connection_file()
            self.zygote, self.km = z, km
            self.rid = z.spawn(holder=int(info["child-pid"]), namespaces=namespaces, uid=self.uid, home=HOME,
                               connection_file=km.connection_file, cgroup_procs=self.cgroup.procs if self.cgroup else (),
                               limits=self.limits, seccomp=userns_filter())
            self.kc = BlockingKernelClient(context=self.ctx)
            self.kc.load_connection_file(km.connection_file)
            self.kc.start_channels()
            self._wait_ready(max(30.0, self.limits.cell_timeout))
        except Exception:
            if w is not None:
                os.close(w)
            self.kill()
            if self.kc is not None:
                self.kc.stop_channels()
            self.kc = self.km = self.zygote = self.rid = self.holder = None
            return False
        finally:
            os.close(r)
            if holder is not None:
                holder.stdout.close()  # it said ready (or failed); nothing else comes on it
        self._lock_runtime()
        self.started = time.monotonic()
        return True

    def _wait_ready(self, timeout: float):
        """Until the kernel answers kernel_info and its IOPub carries the idle status of that request.

        The second proves our IOPub subscription is live, so no output of the first cell can be
        lost (jupyter_client's wait_for_ready waits 0.2 s of IOPub silence instead).
        """
        deadline = time.monotonic() + timeout
        msg_id, replied = self.kc.kernel_info(), False
        while True:
            if time.monotonic() > deadline or not self.alive():
                raise RuntimeError(f"the kernel did not start (holder {self.holder.poll()}, kernel "
                                   f"{self.zygote.exit_code(self.rid)}: {self.zygote.errors.get(self.rid, '')})")
            if not replied:
                try:
                    msg = self.kc.get_shell_msg(timeout=0.05)
                except queue.Empty:
                    continue
                replied = isinstance(msg, dict) and msg.get("msg_type") == "kernel_info_reply"
                last = time.monotonic()
                continue
            try:
                msg = self.kc.get_iopub_msg(timeout=0.05)
            except queue.Empty:
                if time.monotonic() > last + 0.1:  # the status was published before we subscribed: ask again
                    msg_id, replied = self.kc.kernel_info(), False
                continue
            if isinstance(msg, dict) and msg.get("msg_type") == "status" \
                    and msg.get("parent_header", {}).get("msg_id") == msg_id \
                    and msg.get("content", {}).get("execution_state") == "idle":
                return

    def alive(self) -> bool:
        if self.holder is not None:
            return self.holder.poll() is None and self.zygote.exit_code(self.rid) is None
        proc = getattr(self.km.provisioner, "process", None)
        return proc is not None and proc.poll() is None

    def exit_code(self):
        if self.holder is not None:
            code = self.zygote.exit_code(self.rid)
            return code if code is not None or self.holder.poll() is None else -9
        proc = getattr(self.km.provisioner, "process", None)
        return None if proc is None else proc.poll()

    def interrupt(self):
        """Ask the kernel to interrupt the running cell (an ``interrupt_request`` on its control channel)."""
        if self.holder is not None:
            self.kc.control_channel.send(self.kc.session.msg("interrupt_request", content={}))
        else:
            self.km.interrupt_kernel()

    def _wait(self, msg_id, run: CellRun, collect: bool, reply: bool) -> CellRun:
        """Follow one request to its end: the idle status (cells) or the shell reply (evaluations)."""
        from nbformat.v4 import output_from_msg

        limits = self.limits
        deadline = time.monotonic() + limits.cell_timeout
        total_deadline = self.started + limits.total_timeout
        interrupted_at = replied_at = None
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
                    self.interrupt()
                except Exception:
                    pass
            if interrupted_at is not None and now > interrupted_at + 2.0:
                self.kill()
                run.status = "timeout"
                return run
            if not reply and replied_at is None and self._replied(msg_id):
                replied_at = now
            if replied_at is not None and now > replied_at + 1.0:
                # The reply came, the idle status did not: output was dropped (a message over the size cap).
                run.lost_output = True
                if interrupted_at is not None:
                    run.status = "timeout"
                return run
            try:
                msg = (self.kc.get_shell_msg if reply else self.kc.get_iopub_msg)(timeout=0.1)
            except queue.Empty:
                continue
            except Exception as exc:  # the kernel's messages are unreadable (e.g. it patched json.dumps)
                self.kill()
                run.status = "dead"
                run.error = f"the kernel's messages could not be read ({type(exc).__name__})"
                return run
            if not isinstance(msg, dict) or not isinstance(msg.get("parent_header"), dict) \
                    or msg["parent_header"].get("msg_id") != msg_id or not isinstance(msg.get("content"), dict):
                continue
            kind, content = msg.get("msg_type"), msg["content"]
            if reply:
                if kind == "execute_reply":
                    if interrupted_at is not None:
                        run.status = "timeout"
                    expr = content.get("user_expressions")
                    value = expr.get("kg") if isinstance(expr, dict) else None
                    data = value.get("data") if isinstance(value, dict) else None
                    text = data.get("text/plain") if isinstance(data, dict) else None
                    run.value = text if isinstance(text, str) else None
                    return run
                continue
            if kind == "status" and content.get("execution_state") == "idle":
                if interrupted_at is not None:
                    run.status = "timeout"
                return run
            if kind == "error":
                run.status = "error" if run.status == "ok" else run.status
                run.error = clean_text(f"{content.get('ename')}: {content.get('evalue')}", 500)
            if collect and kind in ("stream", "display_data", "execute_result", "error"):
                size = len(str(content))
                if self.output_bytes + size > limits.output_bytes:
                    run.truncated = True
                    continue
                self.output_bytes += size
                try:
                    run.outputs.append(output_from_msg(msg))
                except Exception:
                    pass

    def _replied(self, msg_id) -> bool:
        """Whether the shell reply to ``msg_id`` has come (other replies on the way are dropped)."""
        while True:
            try:
                msg = self.kc.get_shell_msg(timeout=0)
            except queue.Empty:
                return False
            except Exception:
                return False
            if isinstance(msg, dict) and isinstance(msg.get("parent_header"), dict) \
                    and msg["parent_header"].get("msg_id") == msg_id:
                return True

    def execute(self, code: str, collect: bool = True) -> CellRun:
        """Run one cell with the cell and total deadlines; never blocks on a dead kernel."""
        try:
            msg_id = self.kc.execute(code, store_history=True, allow_stdin=False, stop_on_error=False)
        except Exception as exc:
            self.kill()
            return CellRun("dead", error=f"the kernel could not be reached ({type(exc).__name__})")
        return self._wait(msg_id, CellRun("ok"), collect, reply=False)

    def evaluate(self, expression: str) -> CellRun:
        """Evaluate ``expression`` silently; its text form comes back on the shell channel (``.value``)."""
        try:
            msg_id = self.kc.execute("", silent=True, store_history=False, allow_stdin=False,
                                     user_expressions={"kg": expression})
        except Exception as exc:
            self.kill()
            return CellRun("dead", error=f"the kernel could not be reached ({type(exc).__name__})")
        return self._wait(msg_id, CellRun("ok"), False, reply=True)

    def kill(self):
        if self.holder is not None:  # the holder's end ends the sandbox's PID namespace, and the kernel in it
            try:
                self.holder.kill()
                self.holder.wait(timeout=10)
            except Exception:
                pass
            return
        try:
            self.km.shutdown_kernel(now=True)
        except Exception:
            pass

    def __exit__(self, *exc):
        try:
            if self.kc is not None:
                self.kc.stop_channels()
        except Exception:
            pass
        if self.km is not None or self.holder is not None:
            self.kill()
        if self.zygote is not None:
            self.zygote.forget(self.rid)
        if self.ctx is not None:
            self.ctx.destroy(linger=0)
        self._stack.close()
        return False


# --- a spare kernel per process, started while the last student's answers are graded -------------

_spare: dict = {"config": None, "future": None, "pool": None, "finalizer": None}


def _config(kind, limits, files, python, forked) -> tuple:
    return (kind, limits, tuple(sorted((name, bytes(data)) for name, data in (files or {}).items())),
            (python or kernel_python()).executable, forked)


def _spare_kernel():
    """The spare's kernel once started (None if it could not start), with the spare slot emptied."""
    future, _spare["future"], _spare["config"] = _spare["future"], None, None
    if future is None:
        return None
    try:
        return future.result()
    except Exception:
        return None


def _close_spare() -> None:
    kernel = _spare_kernel()
    if kernel is not None:
        kernel.__exit__(None, None, None)


def take_kernel(kind: str, limits: Limits, files: dict, python: KernelPython | None = None, forked: bool = False) -> Kernel:
    """A started kernel for one notebook: the spare (never used by anyone) if it was made for this, else a new one.

    The caller owns it (``__exit__`` ends it). Its total deadline counts from now.
    """
    same = _spare["config"] == _config(kind, limits, files, python, forked)
    kernel = _spare_kernel()
    if kernel is not None and (not same or not kernel.alive()):
        kernel.__exit__(None, None, None)
        kernel = None
    if kernel is None:
        return Kernel(kind, limits, files, python, forked).__enter__()
    kernel.started = time.monotonic()
    return kernel


def start_spare(kind: str, limits: Limits, files: dict, python: KernelPython | None = None, forked: bool = False) -> None:
    """Start the next notebook's kernel (a fresh sandbox of its own) in the background; :func:`take_kernel` takes it.

    One long-lived thread starts every spare: the sandbox dies with the thread that started it
    (bubblewrap's ``--die-with-parent`` and the zygote's parent-death signal follow the thread).
    """
    import multiprocessing.util
    from concurrent.futures import ThreadPoolExecutor

    _close_spare()
    if _spare["pool"] is None:
        _spare["pool"] = ThreadPoolExecutor(max_workers=1, thread_name_prefix="kinegrade-spare")
    if _spare["finalizer"] is None:
        # Pool workers leave through os._exit, which skips atexit: multiprocessing's finalizers still run.
        _spare["finalizer"] = multiprocessing.util.Finalize(None, _close_spare, exitpriority=10)
    _spare["config"] = _config(kind, limits, files, python, forked)
    _spare["future"] = _spare["pool"].submit(lambda: Kernel(kind, limits, files, python, forked).__enter__())
