"""A seccomp filter that keeps a student's kernel from making user namespaces.

Inside the sandbox an unprivileged process could still call ``unshare(CLONE_NEWUSER)``,
become root of its own namespace and mount a tmpfs whose memory no rlimit counts. The
filter (classic BPF, loaded by bubblewrap's ``--seccomp FD``) answers:

- ``unshare`` or ``clone`` with ``CLONE_NEWUSER`` in the flags: ``EPERM``;
- ``clone3`` (its flags sit in memory a filter cannot read): ``ENOSYS``, so the C
  library falls back to ``clone``, which the filter can check;
- any other architecture's system calls (32-bit ``int 0x80``, x32): ``ENOSYS``;
- the calls in :data:`DENIED`, which no notebook needs and which are the usual building blocks
  of a Linux privilege escalation or outlive the kernel: the keyring (``add_key``,
  ``request_key``, ``keyctl``: a key added by one student stays with the uid, where the next
  student leased it could read it), ``io_uring_setup``/``_enter``/``_register`` (``ENOSYS``,
  so libraries fall back as on an old kernel), ``userfaultfd``, ``bpf``, ``perf_event_open``,
  and loading kernels or modules (``kexec_load``, ``kexec_file_load``, ``init_module``,
  ``finit_module``, ``delete_module``): ``EPERM``.

Everything else is allowed. bubblewrap sets ``no_new_privs`` before loading it.
"""

from __future__ import annotations

import errno
import platform
import struct

CLONE_NEWUSER = 0x10000000

#: (audit architecture, unshare, clone, clone3) per machine.
SYSCALLS = {
    "x86_64": (0xC000003E, 272, 56, 435),
    "aarch64": (0xC00000B7, 97, 220, 435),
}

#: System calls refused outright, by name: (number on x86_64, number on aarch64, errno).
DENIED = {
    "add_key": (248, 217, errno.EPERM), "request_key": (249, 218, errno.EPERM), "keyctl": (250, 219, errno.EPERM),
    "io_uring_setup": (425, 425, errno.ENOSYS), "io_uring_enter": (426, 426, errno.ENOSYS),
    "io_uring_register": (427, 427, errno.ENOSYS), "userfaultfd": (323, 282, errno.EPERM),
    "bpf": (321, 280, errno.EPERM), "perf_event_open": (298, 241, errno.EPERM),
    "kexec_load": (246, 104, errno.EPERM), "kexec_file_load": (320, 294, errno.EPERM),
    "init_module": (175, 105, errno.EPERM), "finit_module": (313, 273, errno.EPERM),
    "delete_module": (176, 106, errno.EPERM),
}

_LD_ABS_W = 0x20
_JEQ_K = 0x15
_JGE_K = 0x35
_JSET_K = 0x45
_RET_K = 0x06
_ALLOW = 0x7FFF0000
_ERRNO = 0x00050000
_X32_BIT = 0x40000000


def _op(code, k, jt=0, jf=0) -> bytes:
    return struct.pack("=HBBI", code, jt, jf, k)


def userns_filter(machine: str | None = None) -> bytes:
    """The filter program as bytes (an array of ``struct sock_filter``), for ``bwrap --seccomp``.

    Parameters
    ----------
    machine : str, optional
        ``"x86_64"`` or ``"aarch64"``; default: this machine (``platform.machine()``).

    Examples
    --------
    >>> len(userns_filter("x86_64")) // 8  # instructions: 14, and two per denied call
    42
    """
    machine = machine or platform.machine()
    if machine not in SYSCALLS:
        raise ValueError(f"machine: no seccomp filter for {machine!r}; expected one of {sorted(SYSCALLS)}")
    arch, unshare, clone, clone3 = SYSCALLS[machine]
    column = 0 if machine == "x86_64" else 1
    denied = []
    for numbers in DENIED.values():  # each: the number? refuse it; else on to the next
        denied += [_op(_JEQ_K, numbers[column], 0, 1), _op(_RET_K, _ERRNO | numbers[2])]
    prog = [
        _op(_LD_ABS_W, 4),                       # 0: arch
        _op(_JEQ_K, arch, 1, 0),                 # 1: native? skip the next
        _op(_RET_K, _ERRNO | errno.ENOSYS),      # 2: foreign architecture
        _op(_LD_ABS_W, 0),                       # 3: system call number
        _op(_JGE_K, _X32_BIT, 0, 1),             # 4: x32 numbering?
        _op(_RET_K, _ERRNO | errno.ENOSYS),      # 5
        _op(_JEQ_K, clone3, 0, 1),               # 6
        _op(_RET_K, _ERRNO | errno.ENOSYS),      # 7: clone3 -> fall back to clone
        *denied,                                 # the deny list (relative jumps: the rest is unchanged)
        _op(_JEQ_K, unshare, 1, 0),              # 8: unshare -> check flags
        _op(_JEQ_K, clone, 0, 3),                # 9: clone -> check flags, else allow
        _op(_LD_ABS_W, 16),                      # 10: low word of the first argument (flags)
        _op(_JSET_K, CLONE_NEWUSER, 0, 1),       # 11
        _op(_RET_K, _ERRNO | errno.EPERM),       # 12: a new user namespace
        _op(_RET_K, _ALLOW),                     # 13
    ]
    return b"".join(prog)
