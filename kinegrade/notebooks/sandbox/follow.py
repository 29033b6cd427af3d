"""Following one request to a kernel to its end, under the cell and total deadlines: what came back, and how it ended.

The kernel's messages are untrusted: anything not shaped as a reply to this request is skipped,
and outputs are capped. A dead or hung kernel never blocks: the loop polls with short timeouts,
watching the kernel process and both deadlines.
"""

from __future__ import annotations

import queue
import time
from dataclasses import dataclass, field
from enum import StrEnum

from ..cells import error_line
from ..untrusted import clean_text


class RunStatus(StrEnum):
    """How one request to the kernel ended."""

    OK = "ok"
    ERROR = "error"  # the cell raised
    TIMEOUT = "timeout"  # over the cell's time (interrupted, or killed when it ignored the interrupt)
    DEAD = "dead"  # the kernel died or could not be reached
    TOTAL_TIMEOUT = "total-timeout"  # over the notebook's time: the kernel was killed


@dataclass
class CellRun:
    """The outcome of one cell (or one evaluation)."""

    status: RunStatus
    outputs: list = field(default_factory=list)
    error: str | None = None
    truncated: bool = False
    value: str | None = None
    lost_output: bool = False


def follow(kernel, msg_id, run: CellRun, collect: bool, reply: bool) -> CellRun:
    """Follow one request of ``kernel`` (a :class:`~.kernel.Kernel`) to its end: the idle status (cells) or
    the shell reply (evaluations), under the cell and total deadlines; the outcome goes into ``run``."""
    from nbformat.v4 import output_from_msg

    limits = kernel.limits
    deadline = time.monotonic() + limits.cell_timeout
    total_deadline = kernel.started + limits.total_timeout
    interrupted_at = replied_at = None
    while True:
        now = time.monotonic()
        if now > total_deadline:
            kernel.kill()
            run.status = RunStatus.TOTAL_TIMEOUT
            return run
        if not kernel.alive():
            run.status = RunStatus.DEAD
            return run
        if now > deadline and interrupted_at is None:
            interrupted_at = now
            try:
                kernel.interrupt()
            except Exception:
                pass
        if interrupted_at is not None and now > interrupted_at + 2.0:
            kernel.kill()
            run.status = RunStatus.TIMEOUT
            return run
        if not reply and replied_at is None and _replied(kernel, msg_id):
            replied_at = now
        if replied_at is not None and now > replied_at + 1.0:
            # The reply came, the idle status did not: output was dropped (a message over the size cap).
            run.lost_output = True
            if interrupted_at is not None:
                run.status = RunStatus.TIMEOUT
            return run
        try:
            msg = (kernel.kc.get_shell_msg if reply else kernel.kc.get_iopub_msg)(timeout=0.1)
        except queue.Empty:
            continue
        except Exception as exc:  # the kernel's messages are unreadable (e.g. it patched json.dumps)
            kernel.kill()
            run.status = RunStatus.DEAD
            run.error = f"the kernel's messages could not be read ({type(exc).__name__})"
            return run
        if not isinstance(msg, dict) or not isinstance(msg.get("parent_header"), dict) \
                or msg["parent_header"].get("msg_id") != msg_id or not isinstance(msg.get("content"), dict):
            continue
        kind, content = msg.get("msg_type"), msg["content"]
        if reply:
            if kind == "execute_reply":
                if interrupted_at is not None:
                    run.status = RunStatus.TIMEOUT
                expr = content.get("user_expressions")
                value = expr.get("kg") if isinstance(expr, dict) else None
                data = value.get("data") if isinstance(value, dict) else None
                text = data.get("text/plain") if isinstance(data, dict) else None
                run.value = text if isinstance(text, str) else None
                return run
            continue
        if kind == "status" and content.get("execution_state") == "idle":
            if interrupted_at is not None:
                run.status = RunStatus.TIMEOUT
            return run
        if kind == "error":
            run.status = RunStatus.ERROR if run.status == RunStatus.OK else run.status
            run.error = clean_text(f"{content.get('ename')}: {content.get('evalue')}", 500) + error_line(content.get("traceback"))
        if collect and kind in ("stream", "display_data", "execute_result", "error"):
            size = len(str(content))
            if kernel.output_bytes + size > limits.output_bytes:
                run.truncated = True
                continue
            kernel.output_bytes += size
            try:
                out = output_from_msg(msg)
            except Exception:
                continue
            last = run.outputs[-1] if run.outputs else None
            if out.get("output_type") == "stream" and last is not None and last.get("output_type") == "stream" \
                    and last.get("name") == out.get("name"):  # one stream, however the kernel's flushes split it
                last["text"] = str(last.get("text", "")) + str(out.get("text", ""))
            else:
                run.outputs.append(out)

def _replied(kernel, msg_id) -> bool:
    """Whether the shell reply to ``msg_id`` has come (other replies on the way are dropped)."""
    while True:
        try:
            msg = kernel.kc.get_shell_msg(timeout=0)
        except queue.Empty:
            return False
        except Exception:
            return False
        if isinstance(msg, dict) and isinstance(msg.get("parent_header"), dict) \
                and msg["parent_header"].get("msg_id") == msg_id:
            return True
