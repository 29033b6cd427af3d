"""A pre-imported kernel forked into each new sandbox: kernel start-up off the per-student path.

PrairieLearn avoids interpreter start-up with a zygote: a process that has imported
everything once and forks a worker per request. Here the zygote is a fresh interpreter of
the kernel Python, started by the grader's worker with the kernels' own environment, that
imports ipykernel, numpy and scipy and nothing else (no kinegrade, no key, no student's
data: it never runs student code). Each notebook still gets a sandbox of its own, built
as before by bubblewrap (:func:`.sandbox.sandbox_command`), whose only process is a holder
(``sleep``). The zygote forks a child that

1. joins the kernel's control group (:mod:`.cgroups`) while it still sees the host;
2. once the holder runs (so bubblewrap has finished the file system: root switched,
   everything mounted), checks that the holder's namespaces are the ones bubblewrap
   reported, joins its network, IPC, UTS, PID and mount namespaces (``setns``) and checks
   that its root is no longer the host's: from then on it sees only the sandbox's file
   system, with kinegrade masked;
3. forks the kernel, which is PID 2 or so *inside* the sandbox's PID namespace, and waits
   for it, to report its exit status to the worker.

The kernel then does what ``env -i``, ``prlimit``, ``setpriv`` and bubblewrap's
``--new-session`` and ``--seccomp`` did for a kernel started from scratch: every inherited
file descriptor closed, a new session, the rlimits, no supplementary groups, the leased
uid (which drops every capability), no new privileges, the same seccomp filter against
user namespaces, the allow-listed environment, the home folder as its working folder,
fresh random seeds, its own /proc files (dumpable, as after an exec), nothing of the
request kept; then it runs ``IPKernelApp`` (history in memory). Killing the holder ends
the PID namespace, and the kernel with it. ``tests/test_zygote.py`` compares such a kernel
with one started from scratch, property by property. If the zygote cannot be started, or
a request fails, :class:`~.kernel.Kernel` starts the kernel the old way.
"""

from __future__ import annotations

import base64
import json
import os
import select
import subprocess
import threading
import time

from .launch import HOME, KernelPython, grader_paths, kernel_env, sandbox_command
from .seccomp import userns_filter

#: The zygote's program (run as ``python -c``; stdlib, numpy, scipy and ipykernel only).
#: The zygote's whole command line: it reads its program from stdin (then its configuration, then requests).
BOOT = "import json, sys; exec(json.loads(sys.stdin.readline()))"
ZYGOTE = r'''
import ctypes, json, os, random, resource, signal, sys
libc = ctypes.CDLL(None, use_errno=True)
libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG: the zygote ends with the grader's worker
config = json.loads(sys.stdin.readline())
started_env = dict(os.environ)
masked = tuple(config["masked"])
sys.path[:] = [p for p in sys.path if p and not any(p == m or p.startswith(m + "/") for m in masked)]
sys.meta_path[:] = [f for f in sys.meta_path if "kinegrade" not in type(f).__module__.lower()
                    and "__editable__" not in type(f).__module__]
for name in [m for m in sys.modules if m.startswith("__editable__") or m.split(".")[0] == "kinegrade"]:
    del sys.modules[name]
sys.path_importer_cache.clear()
import numpy, numpy.linalg, scipy.linalg
from ipykernel.kernelapp import IPKernelApp
import ipykernel.ipkernel, ipykernel.zmqshell, IPython.core.interactiveshell
# What a kernel imports while it starts (measured: sys.modules of a started kernel), so no child imports it again.
for name in ("ipykernel.debugger", "IPython.core.debugger", "IPython.core.completerlib", "IPython.core.oinspect",
             "IPython.extensions.storemagic", "IPython.utils.wildcard", "sqlite3", "tornado.gen", "tornado.queues",
             "tornado.locks", "tornado.platform.asyncio", "faulthandler", "unicodedata", "gzip", "mimetypes"):
    try:
        __import__(name)
    except Exception:
        pass
# What those imports put into the environment (debugpy's PYDEVD_USE_FRAME_EVAL): a started kernel has it too.
import_env = {k: v for k, v in os.environ.items() if started_env.get(k) != v}
if len(os.listdir("/proc/self/task")) != 1:  # a thread would make setns(mount) fail: refuse rather than misbehave
    raise SystemExit("kinegrade zygote: an import started a thread")
CLONE = {"net": 0x40000000, "ipc": 0x08000000, "uts": 0x04000000, "pid": 0x20000000, "mnt": 0x00020000}
LIMITS = {"as": resource.RLIMIT_AS, "cpu": resource.RLIMIT_CPU, "nproc": resource.RLIMIT_NPROC,
          "fsize": resource.RLIMIT_FSIZE, "data": resource.RLIMIT_DATA}
report = os.dup(1)
os.set_inheritable(report, True)
FD_END = max(65536, resource.getrlimit(resource.RLIMIT_NOFILE)[0])

class Prog(ctypes.Structure):
    _fields_ = [("len", ctypes.c_ushort), ("filter", ctypes.c_char_p)]

def say(fd, **msg):
    os.write(fd, (json.dumps(msg) + "\n").encode())

def kernel(req):
    """In the sandbox's namespaces, still root: become the kernel (``report`` stays open until the kernel runs)."""
    null = os.open("/dev/null", os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(null, fd)
    os.closerange(3, report)
    os.closerange(report + 1, FD_END)
    os.chdir(req["home"])
    os.setsid()
    for name, value in req["rlimits"].items():
        resource.setrlimit(LIMITS[name], (value, value))
    os.setgroups([])
    os.setresgid(req["uid"], req["uid"], req["uid"])
    os.setresuid(req["uid"], req["uid"], req["uid"])
    libc.prctl(4, 1, 0, 0, 0)  # PR_SET_DUMPABLE, as after an exec: its /proc files are its own, as a started kernel's are
    if libc.prctl(38, 1, 0, 0, 0) != 0:  # PR_SET_NO_NEW_PRIVS
        raise OSError(ctypes.get_errno(), "PR_SET_NO_NEW_PRIVS")
    bpf = ctypes.create_string_buffer(base64.b64decode(req["seccomp"]))
    prog = Prog(len(bpf.raw) // 8, ctypes.cast(bpf, ctypes.c_char_p))
    if libc.prctl(22, 2, ctypes.byref(prog), 0, 0) != 0:  # PR_SET_SECCOMP, SECCOMP_MODE_FILTER
        raise OSError(ctypes.get_errno(), "PR_SET_SECCOMP")
    os.environ.clear()
    os.environ.update(req["env"])
    os.environ.update(import_env)
    random.seed()
    numpy.random.seed()
    argv = ["-f", req["connection_file"], "--HistoryManager.hist_file=:memory:"]  # history in memory: no sqlite file
    sys.argv = ["ipykernel_launcher", *argv]
    req.clear()  # the kernel keeps nothing of the request (its frames stay reachable from student code)
    config.clear()
    os.close(report)  # from here on the process holds no descriptor of ours
    IPKernelApp.launch_instance(argv=argv)
    os._exit(0)

def child(req):
    """Forked from the zygote: join the kernel's cgroup and its sandbox, then fork the kernel and wait for it."""
    signal.signal(signal.SIGCHLD, signal.SIG_DFL)
    code, rid = 99, req["id"]
    try:
        code = 93
        for procs in req["cgroup_procs"]:
            with open(procs, "w") as fh:
                fh.write(str(os.getpid()))
        pid = req["holder"]
        fds = {ns: os.open(f"/proc/{pid}/ns/{ns}", os.O_RDONLY) for ns in CLONE}
        code = 98  # not the sandbox bubblewrap made (its holder is gone), setns refused, or the host's root still
        host_root = os.stat("/")
        if all(os.fstat(fds[ns]).st_ino == req["namespaces"][ns] for ns in CLONE) and \
                all(libc.setns(fds[ns], flag) == 0 for ns, flag in CLONE.items()) and \
                (os.stat("/").st_dev, os.stat("/").st_ino) != (host_root.st_dev, host_root.st_ino):
            for fd in fds.values():
                os.close(fd)
            k = os.fork()
            if k == 0:
                try:
                    kernel(req)
                except BaseException as exc:
                    try:
                        say(report, id=rid, error=f"{type(exc).__name__}: {exc}"[:500])
                    except OSError:
                        pass
                finally:
                    os._exit(94)
            os.closerange(3, report)
            os.closerange(report + 1, FD_END)
            _, status = os.waitpid(k, 0)
            code = os.waitstatus_to_exitcode(status)
    finally:
        say(report, id=rid, exit=code)
        os._exit(0)

signal.signal(signal.SIGCHLD, signal.SIG_IGN)  # children are reaped by the system; each reports its own exit
say(report, ready=True)
for line in sys.stdin:
    req = json.loads(line)
    c = os.fork()
    if c == 0:
        sys.stdin.close()
        child(req)
    say(report, id=req["id"], started=c)
'''.replace("import ctypes, json", "import base64, ctypes, json", 1)


class Zygote:
    """One zygote per grader worker and kernel Python; :meth:`spawn` forks a kernel into a sandbox."""

    def __init__(self, python: KernelPython):
        self.python = python
        config = {"masked": grader_paths(python)}
        # The program and its configuration come on stdin: a forked kernel's command line is the zygote's, and
        # must name no host path.
        self.proc = subprocess.Popen([python.executable, "-c", BOOT], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd="/", env=kernel_env(HOME))
        self.proc.stdin.write((json.dumps(ZYGOTE) + "\n" + json.dumps(config) + "\n").encode())
        self.proc.stdin.flush()
        self.lock = threading.Lock()
        self.exits = {}
        self.errors = {}
        self.forks = {}
        self.next_id = 0
        self._buf = b""
        if not self._read_until(lambda m: m.get("ready"), timeout=120):
            self.close()
            raise RuntimeError("the kernel zygote did not start")

    def alive(self) -> bool:
        return self.proc.poll() is None

    def _pump(self, timeout: float) -> list:
        """Messages the zygote has written, waiting up to ``timeout`` seconds for the first."""
        out = []
        fd = self.proc.stdout.fileno()
        ready, _, _ = select.select([fd], [], [], timeout)
        while ready:
            chunk = os.read(fd, 65536)
            if not chunk:
                break
            self._buf += chunk
            ready, _, _ = select.select([fd], [], [], 0)
        *lines, self._buf = self._buf.split(b"\n")
        for line in lines:
            try:
                msg = json.loads(line)
            except ValueError:
                continue
            if isinstance(msg, dict):
                if "exit" in msg and isinstance(msg.get("id"), int):
                    self.exits.setdefault(msg["id"], msg["exit"])
                if "error" in msg and isinstance(msg.get("id"), int):
                    self.errors[msg["id"]] = str(msg["error"])
                out.append(msg)
        return out

    def _read_until(self, want, timeout: float):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and self.alive():
            for msg in self._pump(min(0.1, max(0.0, deadline - time.monotonic()))):
                if want(msg):
                    return msg
        return None

    def spawn(self, *, holder: int, namespaces: dict, uid: int, home: str, connection_file: str, cgroup_procs,
              limits, seccomp: bytes) -> int:
        """Fork a kernel into the sandbox whose holder is ``holder``; returns the request id."""
        with self.lock:
            self.next_id += 1
            rid = self.next_id
            req = {"id": rid, "holder": holder, "namespaces": namespaces, "uid": uid, "home": home,
                   "connection_file": connection_file, "cgroup_procs": list(cgroup_procs),
                   "rlimits": {"as": limits.memory_bytes, "cpu": limits.cpu_seconds, "nproc": limits.processes,
                               "fsize": limits.file_bytes, "data": limits.memory_bytes},
                   "seccomp": base64.b64encode(seccomp).decode(), "env": kernel_env(home, "/tmp")}
            self.proc.stdin.write((json.dumps(req) + "\n").encode())
            self.proc.stdin.flush()
            msg = self._read_until(lambda m: m.get("id") == rid and "started" in m, timeout=30)
            if not msg:
                raise RuntimeError("the kernel zygote did not fork")
            self.forks[rid] = int(msg["started"])
            return rid

    def exit_code(self, rid: int):
        """The kernel's exit status (negative: a signal), or None while it runs."""
        with self.lock:
            if rid not in self.exits:
                self._pump(0)
            if rid not in self.exits and not os.path.exists(f"/proc/{self.forks.get(rid, 0)}"):
                self._pump(0.2)  # its child is gone: its report is on the way, or it was killed before it wrote one
                self.exits.setdefault(rid, -9)
            return self.exits.get(rid)

    def forget(self, rid: int):
        self.exits.pop(rid, None)
        self.errors.pop(rid, None)
        self.forks.pop(rid, None)

    def close(self):
        try:
            self.proc.kill()
            self.proc.wait(timeout=10)
        except Exception:
            pass


_zygotes: dict = {}


def zygote_for(python: KernelPython) -> Zygote | None:
    """This process's zygote for ``python`` (started on first use; None if it cannot start here)."""
    z = _zygotes.get(python.executable)
    if z is not None and z.alive():
        return z
    try:
        z = _zygotes[python.executable] = Zygote(python)
    except Exception:
        _zygotes.pop(python.executable, None)
        return None
    return z


# --- a kernel forked into its sandbox ------------------------------------------------------

def _high_pipe() -> tuple:
    """A pipe whose write end is numbered 100 or more: clear of the sandbox wrapper's fd 9 (the seccomp program)."""
    import fcntl

    r, w = os.pipe()
    high = fcntl.fcntl(w, fcntl.F_DUPFD_CLOEXEC, 100)
    os.close(w)
    return r, high


def _read_until(fd: int, end: bytes, timeout: float, limit: int = 65536) -> bytes:
    """What ``fd`` (a pipe) gives until it ends with ``end`` (trailing whitespace aside), EOF, or ``timeout`` seconds."""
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


def start_forked(kernel, cls, home, host_files, seccomp) -> bool:
    """Start ``kernel`` (a :class:`~.kernel.Kernel` whose uid, folders and group are made) from the zygote, in a
    holder sandbox; False (nothing left running) if that cannot be done, and it is started the usual way."""
    z = zygote_for(kernel.python)
    if z is None:
        return False
    r, w = _high_pipe()
    holder = None
    try:
        cmd = sandbox_command(kernel.kind, kernel.python, runtime=kernel.runtime, home=home, uid=kernel.uid,
                              limits=kernel.limits, files=host_files, seccomp=seccomp, cgroup_procs=kernel.cgroup_procs,
                              holder_info_fd=w)
        holder = kernel.holder = subprocess.Popen(cmd, pass_fds=(w,), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                                  stderr=subprocess.DEVNULL, cwd="/", env={"PATH": "/usr/local/bin:/usr/bin:/bin"})
        os.close(w)
        w = None
        ready_r = holder.stdout.fileno()
        # bubblewrap reports the namespaces as soon as it made them, before it builds the file system in them:
        # the kernel may join only once the holder runs, in the finished sandbox.
        info = json.loads(_read_until(r, b"}", 30).decode())
        if _read_until(ready_r, b"ready", 30).strip() != b"ready":
            raise RuntimeError("the sandbox did not start")
        namespaces = {ns: int(info[f"{ns}-namespace"]) for ns in ("net", "ipc", "uts", "pid", "mnt")}
        km = kernel.make_manager(cls)
        km.write_connection_file()
        kernel.zygote, kernel.km = z, km
        kernel.rid = z.spawn(holder=int(info["child-pid"]), namespaces=namespaces, uid=kernel.uid, home=HOME,
                             connection_file=km.connection_file, cgroup_procs=kernel.cgroup_procs,
                             limits=kernel.limits, seccomp=userns_filter())
        kernel.connect(os.path.dirname(kernel.runtime))
        kernel.wait_ready(max(30.0, kernel.limits.cell_timeout))
    except Exception:
        if w is not None:
            os.close(w)
        kernel.kill()
        if kernel.kc is not None:
            kernel.kc.stop_channels()
        if kernel.relay is not None:
            kernel.relay.stop()
        kernel.kc = kernel.relay = kernel.km = kernel.zygote = kernel.rid = kernel.holder = None
        return False
    finally:
        os.close(r)
        if holder is not None:
            holder.stdout.close()  # it said ready (or failed); nothing else comes on it
    kernel.lock_runtime()
    kernel.started = time.monotonic()
    return True
