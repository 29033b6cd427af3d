"""A one-line progress bar on standard error, for commands that take more than a second."""

from __future__ import annotations

import sys


class Progress:
    """``with Progress("exam", n, enabled) as bar: ... bar.step()``: prints ``exam [####    ] 3/8`` in place.

    Disabled (the default off a terminal), it prints nothing, so piped output and logs stay clean.
    """

    def __init__(self, label: str, total: int, enabled: bool = False, width: int = 30):
        self.label, self.total, self.enabled, self.width, self.done = label, max(1, int(total)), enabled, width, 0

    def __enter__(self):
        self._show()
        return self

    def step(self, n: int = 1):
        self.done += n
        self._show()

    def _show(self):
        if self.enabled:
            bar = "#" * (self.width * min(self.done, self.total) // self.total)
            print(f"\r{self.label} [{bar:<{self.width}}] {self.done}/{self.total}", end="", file=sys.stderr, flush=True)

    def __exit__(self, *exc):
        if self.enabled:
            print(file=sys.stderr, flush=True)
        return False
