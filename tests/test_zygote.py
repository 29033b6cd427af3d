"""Kernels forked from the pre-imported zygote into fresh sandboxes (issue 17) are kernels started from scratch
in every property the sandbox promises: compared side by side with a kernel started the old way."""

import json
import os
from pathlib import Path

import pytest

from kinegrade.notebooks.sandbox.spare import SPARE
from kinegrade.notebooks.sandbox import Kernel, KernelSpec, Limits, detect_sandbox, kernel_env, start_spare, take_kernel
from kinegrade.notebooks.sandbox.uids import BASE_UID, UID_COUNT

pytestmark = pytest.mark.xdist_group("sandbox")

LIMITS = Limits(cell_timeout=5, total_timeout=60)

PROBE = r'''
import json, os, resource, socket, sys
status = dict(line.split(":", 1) for line in open("/proc/self/status").read().splitlines() if ":" in line)
fds = []
for f in os.listdir("/proc/self/fd"):
    try:
        target = os.readlink(f"/proc/self/fd/{f}")
        if "/.ipython/" not in target:  # the history database: a forked kernel keeps its history in memory
            fds.append(target.split(":")[0].split("[")[0])
    except FileNotFoundError:  # the listing's own descriptor
        pass
try:
    import kinegrade
    grader = "importable"
except ImportError:
    grader = "masked"
print(json.dumps({
    "uid": os.getuid(), "euid": os.geteuid(), "gid": os.getgid(), "groups": os.getgroups(),
    "caps": [status[k].strip() for k in ("CapInh", "CapPrm", "CapEff", "CapAmb")],
    "no_new_privs": status["NoNewPrivs"].strip(), "seccomp": status["Seccomp"].strip(),
    "rlimits": [resource.getrlimit(r) for r in (resource.RLIMIT_AS, resource.RLIMIT_CPU, resource.RLIMIT_NPROC,
                                                resource.RLIMIT_FSIZE)],
    "env": sorted(os.environ), "environ_file": sorted(k.split("=")[0] for k in open("/proc/self/environ").read().split("\0") if k),
    "cwd": os.getcwd(), "home_first": os.getcwd() in sys.path[:2], "hostname": socket.gethostname(),
    "sid": os.getsid(0), "pid_small": os.getpid() < 20,
    "root": sorted(os.listdir("/")), "tmp": sorted(os.listdir("/tmp")), "grader": grader,
    "net": sorted(os.listdir("/sys/class/net")) if os.path.isdir("/sys/class/net") else None,
    "cgroup": open("/proc/self/cgroup").read().count("kinegrade-"),
    "fds": sorted(set(fds)), "modules": "kinegrade" in " ".join(sys.modules),
    "cmdlines": [open(f"/proc/{p}/cmdline", "rb").read().decode(errors="replace").replace("\0", " ")
                 for p in os.listdir("/proc") if p.isdigit()],
}))
'''


@pytest.fixture(scope="module", autouse=True)
def needs_bwrap():
    assert detect_sandbox() == "bwrap", "these tests need bubblewrap (the CI installs it)"


def _probe(kernel) -> dict:
    run = kernel.execute(PROBE)
    assert run.status == "ok", run.error
    return json.loads("".join(o.get("text", "") for o in run.outputs))


def test_a_forked_kernel_has_every_property_of_one_started_from_scratch():
    with Kernel(KernelSpec.of("bwrap", LIMITS, {"ikin_api.py": b"X = 1\n"})) as classic:
        assert classic.holder is None
        old = _probe(classic)
    with Kernel(KernelSpec.of("bwrap", LIMITS, {"ikin_api.py": b"X = 1\n"}, forked=True)) as forked:
        assert forked.holder is not None, "the zygote should have started this kernel"
        new = _probe(forked)
    for p in (old, new):
        assert BASE_UID < p["uid"] <= BASE_UID + UID_COUNT and p["uid"] == p["euid"] == p["gid"] and p["groups"] == []
        assert p["caps"] == ["0000000000000000"] * 4 and p["no_new_privs"] == "1" and p["seccomp"] == "2"
        assert p["grader"] == "masked" and not p["modules"] and p["hostname"] == "sandbox" and p["pid_small"]
    same = ("caps", "no_new_privs", "seccomp", "rlimits", "env", "cwd", "home_first", "hostname", "root",
            "grader", "net", "cgroup", "fds")
    assert os.getsid(0) not in (old["sid"], new["sid"])  # a session of its own, apart from the grader's terminal
    assert {k: new[k] for k in same} == {k: old[k] for k in same}
    # No process in view names a host path beyond what is bound in the sandbox: bubblewrap's options are read from a
    # file (pid 1 shows "bwrap --args 8"), the zygote's program comes on its stdin (issue 25, item 10).
    from kinegrade.notebooks.sandbox.launch import grader_paths, kernel_python

    for p in (old, new):
        seen = " ".join(p["cmdlines"])
        assert "--ro-bind" not in seen and "--tmpfs" not in seen and "bwrap --args 8" in seen, seen[:600]
        assert not [g for g in grader_paths(kernel_python()) if g in seen], seen[:600]
    assert "masked" not in " ".join(new["cmdlines"]) and "import base64" not in " ".join(new["cmdlines"])
    # The environment each process began with is the allow-list, nothing of the grader's.
    assert new["environ_file"] == old["environ_file"] == sorted(kernel_env("/home/student"))


def test_each_notebook_gets_a_fresh_sandbox_even_when_its_kernel_was_started_ahead():
    first = take_kernel(KernelSpec.of("bwrap", LIMITS, forked=True))
    try:
        start_spare(KernelSpec.of("bwrap", LIMITS, forked=True))  # the next student's, started while this one runs
        assert first.execute("open('/tmp/left-behind', 'w').write('x'); import os; os.makedirs('/home/student/d')").status == "ok"
        mine = _probe(first)
    finally:
        first.close()
    second = take_kernel(KernelSpec.of("bwrap", LIMITS, forked=True))
    try:
        theirs = _probe(second)
        assert second.holder is not None and theirs["uid"] != mine["uid"]
        assert "left-behind" in mine["tmp"] and "left-behind" not in theirs["tmp"]
        assert second.execute("import os; assert not os.path.exists('/home/student/d')").status == "ok"
    finally:
        second.close()
        SPARE.close()


def test_a_forked_kernel_that_exits_or_is_killed_is_seen_dead():
    with Kernel(KernelSpec.of("bwrap", LIMITS, forked=True)) as k:
        assert k.holder is not None
        run = k.execute("import os; os._exit(3)")
        assert run.status == "dead" and k.exit_code() == 3 and not k.alive()
    with Kernel(KernelSpec.of("bwrap", LIMITS, forked=True)) as k:
        assert k.alive()
        k.kill()
        assert not k.alive() and k.exit_code() is not None


def test_without_a_zygote_the_kernel_starts_the_old_way(monkeypatch):
    monkeypatch.setattr("kinegrade.notebooks.sandbox.zygote.zygote_for", lambda python: None)
    with Kernel(KernelSpec.of("bwrap", LIMITS, forked=True)) as k:
        assert k.holder is None and k.execute("x = 1").status == "ok"


DENY_PROBE = r'''
import ctypes, json, platform
from kinegrade_denied import DENIED
libc = ctypes.CDLL(None, use_errno=True)
column = 0 if platform.machine() == "x86_64" else 1
got = {}
for name, numbers in DENIED.items():
    ctypes.set_errno(0)
    # add_key("user", "k", "secret", 6, KEY_SPEC_USER_KEYRING) and null or zero arguments for the rest
    args = (b"user", b"kinegrade-probe", b"secret", 6, -4) if name == "add_key" else (0, 0, 0, 0, 0)
    rc = libc.syscall(numbers[column], *args)
    got[name] = (rc, ctypes.get_errno())
print(json.dumps(got))
'''


@pytest.mark.parametrize("forked", [False, True])
def test_the_deny_list_is_refused_one_call_at_a_time(forked):
    """Each call in seccomp.DENIED returns its errno inside the sandbox (add_key would succeed without the filter,
    io_uring_setup and perf_event_open would fail with EFAULT), and an honest kernel still computes."""
    import errno

    from kinegrade.notebooks.sandbox import seccomp

    table = "DENIED = " + repr({k: v for k, v in seccomp.DENIED.items()}) + "\n"
    with Kernel(KernelSpec.of("bwrap", LIMITS, {"kinegrade_denied.py": table.encode()}, forked=forked)) as kernel:
        run = kernel.execute(DENY_PROBE)
        assert run.status == "ok", run.error
        got = json.loads("".join(o.get("text", "") for o in run.outputs))
        assert got == {name: [-1, numbers[2]] for name, numbers in seccomp.DENIED.items()}, got
        assert got["io_uring_setup"][1] == errno.ENOSYS and got["add_key"][1] == errno.EPERM
        run = kernel.execute("import numpy as np\nprint(int(np.eye(3).sum() * 2))")
        assert run.status == "ok" and "6" in "".join(o.get("text", "") for o in run.outputs)


def test_leases_and_working_folders_are_private_never_fixed_names_in_tmp(tmp_path):
    """Any local account could make /tmp/kinegrade-uids first and stop every kernel; the run root is root's own."""
    from kinegrade.notebooks.sandbox import uids

    assert not str(uids.RUN_ROOT).startswith("/tmp/") and uids.LEASES.parent == uids.WORK.parent == uids.RUN_ROOT
    if os.geteuid() == 0:
        assert uids.RUN_ROOT == Path("/run/kinegrade") or "KINEGRADE_RUN_DIR" in os.environ
    made = uids.private_dir(tmp_path / "a" / "b", 0o711)
    assert made.is_dir() and (made.stat().st_mode & 0o777) == 0o711 and (tmp_path / "a").stat().st_mode & 0o077 == 0
    (tmp_path / "elsewhere").mkdir(mode=0o755)
    os.chmod(tmp_path / "elsewhere", 0o755)
    (tmp_path / "link").symlink_to(tmp_path / "elsewhere")
    (tmp_path / "file").write_text("x")
    for bad in ("link", "file"):
        with pytest.raises(RuntimeError, match=f"{bad} is not a folder owned by this user"):
            uids.private_dir(tmp_path / bad, 0o700)
    if os.geteuid() == 0:
        (tmp_path / "theirs").mkdir()
        os.chown(tmp_path / "theirs", 65534, 65534)  # made first by another account
        with pytest.raises(RuntimeError, match="theirs is not a folder owned by this user"):
            uids.private_dir(tmp_path / "theirs", 0o700)
    assert (tmp_path / "elsewhere").stat().st_mode & 0o777 == 0o755  # the link's target is left alone
