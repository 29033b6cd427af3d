"""The relay between an untrusted kernel and the grader: every message the grader reads has passed a budget.

ZeroMQ caps the size of one *frame* (``MAXMSGSIZE``) and queues whole *messages*
(``RCVHWM``), but a Jupyter message may carry any number of extra frames ("buffers"), so a
kernel could make the reading process hold gigabytes with a few messages. The grader
therefore never connects to a kernel: a relay does. It is this file run as a script
(standard library and pyzmq only), as the grader's own user (the kernel cannot signal or
trace it), inside the kernel's control group (its memory is the kernel's; where there is
no group, under its own address-space limit). It connects to the kernel's shell, control
and IOPub sockets, binds the same channels in a folder only the grader can reach, and
forwards:

- grader → kernel: unchanged (the grader is trusted);
- kernel → grader: frame by frame, never holding more than one message. A message keeps
  its routing frames (at most :data:`MAX_PREFIX`), the ``<IDS|MSG>`` delimiter and the five
  signed parts; buffers are dropped (they are not signed, so the signature still holds),
  and a message whose kept parts exceed the budget is dropped whole.

Each drop is reported on the relay's standard output (``dropped <channel> <bytes>`` or
``buffers <channel> <frames>``) for the grader's notes. If a flood outruns the relay, it is
the relay (or the kernel) that runs out of memory, and the grader sees a dead kernel.
"""

from __future__ import annotations

import json
import os
import sys

DELIMITER = b"<IDS|MSG>"
#: Frames before the delimiter (routing identities, the IOPub topic) a message may carry.
MAX_PREFIX = 4
#: The signed parts after the delimiter: signature, header, parent header, metadata, content.
SIGNED_PARTS = 5
#: Channels relayed: the kernel's socket type is the one the grader's would talk to.
CHANNELS = ("shell", "control", "iopub")


def read_bounded(sock, budget: int):
    """One whole message from ``sock``, read a frame at a time: ``(frames, note)``.

    ``frames`` is None when the message was dropped (``note`` is ``("dropped", bytes)``); otherwise
    the frames kept, and ``note`` is ``("buffers", count)`` when extra frames past the signed parts
    were discarded, None for a message passed as it came. At most ``budget`` bytes are held.
    """
    kept, size, signed, extra, dropped = [], 0, -1, 0, False  # signed: -1 before the delimiter, then parts seen
    while True:
        frame = sock.recv(copy=False)
        more, n = frame.more, len(frame.buffer)
        if signed >= SIGNED_PARTS:
            extra += 1  # a buffer: discarded at once, not held
        else:
            size += n
            is_delimiter = signed < 0 and n == len(DELIMITER) and frame.bytes == DELIMITER
            if not dropped and (size > budget or (signed < 0 and not is_delimiter and len(kept) >= MAX_PREFIX)):
                dropped, kept = True, []
            if not dropped:
                kept.append(frame)
            signed = 0 if is_delimiter else signed + (signed >= 0)
        frame = None
        if not more:
            break
    if dropped or signed < SIGNED_PARTS:
        return None, ("dropped", size)
    return kept, (("buffers", extra) if extra else None)


def _limit_memory(limit: int) -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    resource.setrlimit(resource.RLIMIT_DATA, (limit, limit))


def _part(frames, k: int):
    """Signed part ``k`` (0 signature, 1 header, 2 parent header, ...) of a kept message, as a dict (or None)."""
    for i, f in enumerate(frames):
        if f.bytes == DELIMITER:
            try:
                value = json.loads(frames[i + 1 + k].bytes)
            except (ValueError, RecursionError, IndexError):
                return None
            return value if isinstance(value, dict) else None
    return None


class Requests:
    """The grader's requests the kernel may still answer, and what each has used.

    A reply passes once per request and channel; IOPub messages pass only for a known request and
    within its byte budget, plus a few small status messages (the grader waits for the idle one).
    """

    KEEP = 16
    STATUSES = 8
    STATUS_BYTES = 4096

    def __init__(self, budget: int):
        self.budget, self.open, self.noted, self.latest = budget, {}, set(), None

    def asked(self, msg_id) -> None:
        self.open[msg_id] = {"iopub": 0, "statuses": 0, "replied": set()}
        self.latest = msg_id
        while len(self.open) > self.KEEP:
            self.open.pop(next(iter(self.open)))

    def passes(self, channel: str, parent: dict | None, size: int, status: bool) -> tuple:
        """Whether a kernel message passes, and the request it answers (None when unknown)."""
        msg_id = parent.get("msg_id") if isinstance(parent, dict) else None
        used = self.open.get(msg_id) if isinstance(msg_id, str) else None
        if used is None:
            return False, None
        if channel != "iopub":
            ok = channel not in used["replied"]
            used["replied"].add(channel)
            return ok, msg_id
        if status and size <= self.STATUS_BYTES and used["statuses"] < self.STATUSES:
            used["statuses"] += 1
            return True, msg_id
        if used["iopub"] + size > self.budget:
            return False, msg_id
        used["iopub"] += size
        return True, msg_id

    def first_note(self, msg_id, kind: str) -> bool:
        """True the first time ``kind`` is noted for ``msg_id`` (or, unknown, for the latest request)."""
        key = (msg_id if msg_id in self.open else self.latest, kind)
        if key in self.noted:
            return False
        self.noted.add(key)
        return True


def main(config: dict) -> None:
    """Relay between the kernel's endpoints ``config["kernel"]`` and the grader's ``config["front"]``.

    ``config`` also holds ``budget`` (bytes a message may keep, and a request's IOPub output),
    ``procs`` (control-group files to join first) and ``memory`` (an address-space limit, 0 for none).
    """
    for procs in config["procs"]:
        with open(procs, "w") as fh:
            fh.write(str(os.getpid()))
    if config["memory"]:
        _limit_memory(config["memory"])
    import zmq

    budget = int(config["budget"])
    ctx = zmq.Context(1)
    ctx.setsockopt(zmq.LINGER, 0)
    poller, names, front, back, monitors, generation = zmq.Poller(), {}, {}, {}, {}, {}

    def watch(sock, role: str, ch: str) -> None:
        poller.register(sock, zmq.POLLIN)
        names[id(sock)] = (role, ch)

    def connect_back(ch: str) -> None:
        """(Re)connect our socket on the kernel's channel ``ch``, with a monitor on its connection."""
        for old in (back.pop(ch, None), monitors.pop(ch, None)):
            if old is not None:
                poller.unregister(old)
                names.pop(id(old), None)
                old.close(linger=0)
        b = ctx.socket(zmq.SUB if ch == "iopub" else zmq.DEALER)
        b.setsockopt(zmq.MAXMSGSIZE, budget)
        b.setsockopt(zmq.RCVHWM, 4)
        if ch == "iopub":
            b.setsockopt(zmq.SUBSCRIBE, b"")
        else:  # the same identity on every connection: a reply on its way finds the new one
            b.setsockopt(zmq.ROUTING_ID, f"kinegrade-relay-{ch}".encode())
        generation[ch] = generation.get(ch, 0) + 1
        address = f"inproc://monitor-{ch}-{generation[ch]}"
        b.monitor(address, zmq.EVENT_DISCONNECTED | zmq.EVENT_CONNECTED)
        monitors[ch] = ctx.socket(zmq.PAIR)
        monitors[ch].connect(address)
        b.connect(config["kernel"][ch])
        back[ch] = b
        watch(b, "back", ch)
        watch(monitors[ch], "monitor", ch)

    for ch in CHANNELS:
        front[ch] = ctx.socket(zmq.PUB if ch == "iopub" else zmq.ROUTER)
        front[ch].bind(config["front"][ch])
        if ch != "iopub":
            watch(front[ch], "front", ch)
        connect_back(ch)
    # A frame over the budget makes ZeroMQ drop the connection unread, for good: we connect again, and a new
    # connection after a lost one means the kernel lives and a message was dropped (its end gives none).
    reconnected = dict.fromkeys(CHANNELS, False)
    peer, requests = dict.fromkeys(CHANNELS), Requests(budget)
    os.set_blocking(1, False)  # a note the grader has not read yet is lost, never waited for

    def note(text: str) -> None:
        try:
            os.write(1, text.encode() + b"\n")
        except OSError:
            pass

    note("ready")
    while True:
        for sock, _ in poller.poll():
            side, ch = names.get(id(sock), (None, None))
            if side is None or sock.closed:  # closed by a reconnection earlier in this round
                continue
            if side == "monitor":
                event = int.from_bytes(sock.recv_multipart()[0][:2], "little")
                if event == zmq.EVENT_DISCONNECTED:
                    connect_back(ch)
                    reconnected[ch] = True
                elif reconnected[ch]:
                    reconnected[ch] = False
                    if requests.first_note(None, f"large-{ch}"):
                        note(f"large {ch}")
                continue
            if side == "front":  # the grader's request: remember who asked and what, pass it on
                frames = sock.recv_multipart(copy=False)
                peer[ch] = frames[0].bytes
                header = _part(frames, 1)
                if header is not None:
                    requests.asked(header.get("msg_id"))
                back[ch].send_multipart(frames[1:], copy=False)
                continue
            frames, dropped = read_bounded(sock, budget)
            if frames is None:
                if requests.first_note(None, f"large-{ch}"):
                    note(f"large {ch}")
                continue
            header = _part(frames, 1) or {}
            size = sum(len(f.buffer) for f in frames)
            ok, msg_id = requests.passes(ch, _part(frames, 2), size, header.get("msg_type") == "status")
            if dropped is not None and requests.first_note(msg_id, f"buffers-{ch}"):
                note(f"buffers {ch}")
            if not ok:
                if msg_id is not None and requests.first_note(msg_id, f"over-{ch}"):
                    note(f"over {ch}")
                continue
            if ch == "iopub":
                front[ch].send_multipart(frames, copy=False)
            elif peer[ch] is not None:
                front[ch].send_multipart([peer[ch], *frames], copy=False)


class Relay:
    """A running relay (the grader's side): its process, and the notes it wrote."""

    def __init__(self, proc):
        self.proc, self._pending = proc, b""

    def running(self) -> bool:
        return self.proc.poll() is None

    def notes(self) -> set:
        """The drops reported since the last call, e.g. ``{"large iopub", "buffers shell"}``."""
        try:
            while True:
                chunk = os.read(self.proc.stdout.fileno(), 65536)
                if not chunk:
                    break
                self._pending += chunk
        except (BlockingIOError, OSError, ValueError):
            pass
        *lines, self._pending = self._pending.split(b"\n")
        return {line.decode("ascii", "replace") for line in lines if line and line != b"ready"}

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        try:
            self.proc.wait(timeout=10)
        except Exception:
            pass
        if self.proc.stdout is not None:
            self.proc.stdout.close()


#: The relay's own address-space limit, beyond the messages it may hold (measured: about 60 MiB in use).
RELAY_BASE_BYTES = 256 * 1024 ** 2


def start_relay(info: dict, front_ip: str, limits, cgroup_procs=(), timeout: float = 30.0) -> Relay:
    """Start a relay between the kernel of connection ``info`` (IPC transport) and endpoints at ``front_ip``.

    ``limits`` (:class:`~.launch.Limits`) gives the budget (``message_bytes``); ``cgroup_procs`` are
    the kernel's control-group files, which the relay joins. Returns once the relay's sockets are
    bound; RuntimeError if it does not come up within ``timeout`` seconds.
    """
    import select
    import subprocess
    import time

    if info.get("transport") != "ipc":
        raise ValueError(f"transport: the relay expects 'ipc'; got {info.get('transport')!r}")

    def endpoints(ip):
        return {ch: f"ipc://{ip}-{info[ch + '_port']}" for ch in CHANNELS}

    config = {"kernel": endpoints(info["ip"]), "front": endpoints(front_ip), "budget": limits.message_bytes,
              "procs": list(cgroup_procs), "memory": RELAY_BASE_BYTES + 8 * limits.message_bytes}
    proc = subprocess.Popen([sys.executable, "-I", os.path.abspath(__file__), json.dumps(config)], stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd="/", close_fds=True,
                            env={"PATH": "/usr/local/bin:/usr/bin:/bin"})
    relay = Relay(proc)
    fd, got, deadline = proc.stdout.fileno(), b"", time.monotonic() + timeout
    os.set_blocking(fd, False)
    while not got.startswith(b"ready\n"):
        left = deadline - time.monotonic()
        if left <= 0 or proc.poll() is not None:
            relay.stop()
            raise RuntimeError(f"the kernel's relay did not start (status {proc.poll()})")
        select.select([fd], [], [], min(left, 0.5))
        try:
            got += os.read(fd, 64) or b""
        except BlockingIOError:
            pass
    relay._pending = got[len(b"ready\n"):]
    return relay


if __name__ == "__main__":
    main(json.loads(sys.argv[1]))
