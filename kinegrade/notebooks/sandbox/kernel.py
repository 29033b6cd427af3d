"""One kernel for one notebook, started in a sandbox (:mod:`.launch`) and talked to over IPC.

Cells run through jupyter_client directly (:mod:`.follow`), polling with short timeouts and
watching the kernel process, the cell deadline and the total deadline, so a dead or hung
kernel never blocks the grader (nbclient can wait forever on a dead kernel, its issue #88).
A student's kernel is reached only through its relay (:mod:`.relay`), which runs in the
kernel's control group and passes on only budgeted, buffer-free replies to our own
requests; there is no file the kernel could write for the parent to open. Outputs are capped.
"""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import tempfile
import time
from contextlib import ExitStack
from dataclasses import dataclass

from .cgroups import CgroupLimits, make_cgroup
from .follow import CellRun, RunStatus, follow
from .launch import HOME, KernelPython, Limits, kernel_python, sandbox_command
from .relay import start_relay
from .seccomp import userns_filter

#: Messages queued per socket before ZeroMQ drops (with ``Limits.message_bytes``, bounds the parent's memory).
RECEIVE_QUEUE = 32


@dataclass(frozen=True)
class KernelSpec:
    """Everything that makes one kernel: its sandbox kind, limits, read-only files, interpreter and start.

    ``sandbox`` is one of :data:`~.launch.KINDS` (``"local"`` only for our own notebooks); ``files``
    are ``(name, bytes)`` pairs put read-only in the kernel's working folder (``ikin_api.py``); with
    ``forked`` a bwrap kernel is forked from this process's pre-imported zygote into the fresh
    sandbox (:mod:`.zygote`; worth it from about three kernels per process) instead of started in it.
    """

    sandbox: str
    limits: Limits
    files: tuple = ()
    python: KernelPython | None = None
    forked: bool = False

    @classmethod
    def of(cls, sandbox: str, limits: Limits, files: dict | None = None, python: KernelPython | None = None,
           forked: bool = False) -> "KernelSpec":
        """A spec from a files dict (name → bytes), the interpreter defaulting to this one."""
        return cls(sandbox, limits, tuple(sorted((name, bytes(data)) for name, data in (files or {}).items())),
                   python or kernel_python(), forked and sandbox == "bwrap")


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
    """One kernel made from a :class:`KernelSpec`: ``start()`` it (or use it as a context manager), ``close()`` it.

    It runs cells (:meth:`execute`) and silent evaluations (:meth:`evaluate`) under the spec's
    cell and total deadlines, and never blocks on a dead or hung kernel.
    """

    def __init__(self, spec: KernelSpec):
        self.spec = spec
        self.kind, self.limits, self.files, self.python = spec.sandbox, spec.limits, dict(spec.files), spec.python
        self.zygote = self.rid = self.holder = None
        self.km = self.kc = self.ctx = None
        self.output_bytes = 0
        self.uid = os.geteuid()
        self.cgroup = self.relay = None
        self.started = time.monotonic()
        self._stack = ExitStack()

    def start(self) -> "Kernel":
        """Start the kernel in its sandbox; on failure nothing is left running and the error is raised."""
        try:
            self._start()
        except BaseException:
            self.close()
            raise
        return self

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.close()
        return False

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
        if self.spec.forked and self.kind == "bwrap":
            from .zygote import start_forked

            if start_forked(self, cls, home, host_files, seccomp):
                return
        km = self.make_manager(cls)
        km.sandbox_cmd = sandbox_command(self.kind, self.python, runtime=self.runtime, home=home, uid=self.uid,
                                         limits=self.limits, files=host_files, seccomp=seccomp, cgroup_procs=self.cgroup_procs)
        km.kernel_spec.interrupt_mode = "message"
        km.kernel_spec.argv = ["-f", "{connection_file}"]
        km.kernel_spec.env = {}
        self.km = km
        km.start_kernel(cwd=home if self.kind != "bwrap" else "/", env={"PATH": "/usr/local/bin:/usr/bin:/bin"}, stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        self.connect(where)
        self.wait_ready(max(30.0, self.limits.cell_timeout))
        if self.kind != "local":
            self.lock_runtime()
        self.started = time.monotonic()

    @property
    def cgroup_procs(self) -> tuple:
        """The control-group files the kernel joins (none where no group could be made)."""
        return self.cgroup.procs if self.cgroup else ()

    def connect(self, where) -> None:
        """The client, on the kernel's own sockets (``local``) or, for a student's kernel, through a relay
        (:mod:`.relay`) whose sockets are in a folder of ours under ``where``."""
        from jupyter_client import BlockingKernelClient

        info = self.km.get_connection_info()
        if self.kind != "local":
            front = tempfile.mkdtemp(prefix="kg-relay-", dir=where)  # 0700, root's: the kernel's uid cannot enter
            self._stack.callback(shutil.rmtree, front, True)
            self.relay = start_relay(info, os.path.join(front, "r"), self.limits, self.cgroup_procs)
            self._stack.callback(self.relay.stop)
            info = dict(info, ip=os.path.join(front, "r"))
        self.kc = BlockingKernelClient(context=self.ctx)
        self.kc.load_connection_info(info)
        self.kc.start_channels(stdin=False, hb=False)

    def start_failure(self) -> str:
        """What is known of a kernel that did not come up: its exit status (and the zygote's error)."""
        if self.relay_lost():
            return "its relay stopped"
        if self.holder is not None:
            return (f"holder {self.holder.poll()}, kernel {self.zygote.exit_code(self.rid)}: "
                    f"{self.zygote.errors.get(self.rid, '')}")
        return f"exit status {self.exit_code()}"

    def relay_lost(self) -> bool:
        """Whether the relay ended before the kernel (a flood it could not hold): the kernel is treated as dead."""
        return self.relay is not None and not self.relay.running()

    def relay_notes(self) -> set:
        """What the relay dropped since the last call (``"large iopub"``, ``"buffers shell"``, ``"over iopub"``...)."""
        return self.relay.notes() if self.relay is not None else set()

    def wait_ready(self, timeout: float) -> None:
        """Until the kernel answers kernel_info and its IOPub carries the idle status of that request.

        The second proves our IOPub subscription is live, so no output of the first cell can be
        lost (jupyter_client's wait_for_ready waits 0.2 s of IOPub silence instead).
        """
        deadline = time.monotonic() + timeout
        msg_id, replied = self.kc.kernel_info(), False
        while True:
            if time.monotonic() > deadline or not self.alive():
                raise RuntimeError(f"the kernel did not start ({self.start_failure()})")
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

    def make_manager(self, cls):
        """This kernel's KernelManager: IPC sockets and the connection file in its runtime folder, owned by its uid."""
        km = cls(kernel_name="python3", transport="ipc", ip=os.path.join(self.runtime, "k"), context=self.ctx,
                 connection_file=os.path.join(self.runtime, "kernel.json"))
        km.sandbox_uid = self.uid if self.kind != "local" else -1
        return km

    def lock_runtime(self):
        """Once the kernel is up: it can create nothing more in the runtime folder (which is on the host's disk)."""
        os.chown(self.runtime, 0, 0)
        os.chmod(self.runtime, 0o711)
        os.chown(self.km.connection_file, 0, 0)
        os.chmod(self.km.connection_file, 0o600)

    def alive(self) -> bool:
        if self.relay_lost():
            return False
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

    def execute(self, code: str, collect: bool = True) -> CellRun:
        """Run one cell with the cell and total deadlines; never blocks on a dead kernel."""
        try:
            msg_id = self.kc.execute(code, store_history=True, allow_stdin=False, stop_on_error=False)
        except Exception as exc:
            self.kill()
            return CellRun(RunStatus.DEAD, error=f"the kernel could not be reached ({type(exc).__name__})")
        return follow(self, msg_id, CellRun(RunStatus.OK), collect, reply=False)

    def evaluate(self, expression: str) -> CellRun:
        """Evaluate ``expression`` silently; its text form comes back on the shell channel (``.value``)."""
        try:
            msg_id = self.kc.execute("", silent=True, store_history=False, allow_stdin=False,
                                     user_expressions={"kg": expression})
        except Exception as exc:
            self.kill()
            return CellRun(RunStatus.DEAD, error=f"the kernel could not be reached ({type(exc).__name__})")
        return follow(self, msg_id, CellRun(RunStatus.OK), False, reply=True)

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

    def close(self):
        """End the kernel and its sandbox; free its uid, control group and folders (safe to call twice)."""
        try:
            if self.kc is not None:
                self.kc.stop_channels()
        except Exception:
            pass
        if self.km is not None or self.holder is not None:
            self.kill()
        if self.zygote is not None:
            self.zygote.forget(self.rid)
            self.zygote = None
        if self.ctx is not None:
            self.ctx.destroy(linger=0)
            self.ctx = None
        self.kc = None
        self._stack.close()

