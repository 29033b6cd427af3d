"""A one-line progress bar on standard error, for commands that take more than a second.

The one bar of every command: documents step it themselves; work spread over worker
processes counts into :meth:`Progress.shared`, which the workers inherit when they are
forked, and the bar shows the count each time it is refreshed.
"""

from __future__ import annotations

import multiprocessing
import os
import sys


class SharedCount:
    """A count that forked worker processes add to and the parent reads (``on_add`` runs when the parent adds)."""

    def __init__(self, context: str = "fork", on_add=None):
        self._value = multiprocessing.get_context(context).Value("i", 0)
        self._owner, self._on_add = os.getpid(), on_add

    def add(self, n: int = 1) -> None:
        with self._value.get_lock():
            self._value.value += n
        if self._on_add is not None and os.getpid() == self._owner:
            self._on_add()

    @property
    def value(self) -> int:
        return self._value.value


class Progress:
    """``with Progress("exam", n, enabled) as bar: ... bar.step()``: prints ``exam [####    ] 3/8`` in place.

    Disabled (the default off a terminal), it prints nothing, so piped output and logs stay clean.

    Examples
    --------
    >>> with Progress("key", 2) as bar:
    ...     bar.step(note="ada")
    >>> bar.done
    1
    """

    def __init__(self, label: str, total: int, enabled: bool = False, width: int = 30):
        self.label, self.total, self.enabled, self.width, self.done = label, max(1, int(total)), enabled, width, 0
        self.counter: SharedCount | None = None
        self.note = ""

    def __enter__(self):
        self._show()
        return self

    def step(self, n: int = 1, note: str = ""):
        """``n`` more done (``note``: a short word on the last one, printed after the count)."""
        self.done += n
        self.note = note
        self._show()

    def shared(self) -> SharedCount:
        """A count for worker processes forked after this call (and for this one); :meth:`refresh` shows it."""
        self.counter = SharedCount(on_add=self.refresh)
        return self.counter

    def refresh(self):
        """Show what the workers have counted so far."""
        if self.counter is not None:
            self.done = self.counter.value
        self._show()

    def _show(self):
        if self.enabled:
            bar = "#" * (self.width * min(self.done, self.total) // self.total)
            note = f" {self.note}" if self.note else ""
            print(f"\r{self.label} [{bar:<{self.width}}] {self.done}/{self.total}{note}".ljust(90), end="", file=sys.stderr,
                  flush=True)

    def __exit__(self, *exc):
        if self.enabled:
            print(file=sys.stderr, flush=True)
        return False
