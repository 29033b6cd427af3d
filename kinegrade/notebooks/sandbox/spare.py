"""A spare kernel per process, started while the last student's answers are graded.

In a batch each worker keeps one kernel started ahead, in a fresh sandbox of its own (never used
by anyone): :func:`take_kernel` hands it over when it was made from the same
:class:`~.kernel.KernelSpec`, and :func:`start_spare` starts the next one in the background.
"""

from __future__ import annotations

import time

from .kernel import Kernel, KernelSpec


class SparePool:
    """One kernel started ahead, from one spec; a single long-lived thread starts every spare.

    The sandbox dies with the thread that started it (bubblewrap's ``--die-with-parent`` and the
    zygote's parent-death signal follow the thread), so the thread outlives every spare.
    """

    def __init__(self):
        self._spec = self._future = self._pool = self._finalizer = None

    def _take(self) -> Kernel | None:
        """The spare's kernel once started (None if it could not start), with the slot emptied."""
        future, self._future, self._spec = self._future, None, None
        if future is None:
            return None
        try:
            return future.result()
        except Exception:
            return None

    def close(self) -> None:
        kernel = self._take()
        if kernel is not None:
            kernel.close()

    def take(self, spec: KernelSpec) -> Kernel:
        """A started kernel for one notebook: the spare if it was made from ``spec`` and lives, else a new one.

        The caller owns it (``close()`` ends it). Its total deadline counts from now.
        """
        same = self._spec == spec
        kernel = self._take()
        if kernel is not None and (not same or not kernel.alive()):
            kernel.close()
            kernel = None
        if kernel is None:
            return Kernel(spec).start()
        kernel.started = time.monotonic()
        return kernel

    def start(self, spec: KernelSpec) -> None:
        """Start the next notebook's kernel (a fresh sandbox of its own) in the background."""
        import multiprocessing.util
        from concurrent.futures import ThreadPoolExecutor

        self.close()
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="kinegrade-spare")
        if self._finalizer is None:
            # Pool workers leave through os._exit, which skips atexit: multiprocessing's finalizers still run.
            self._finalizer = multiprocessing.util.Finalize(None, self.close, exitpriority=10)
        self._spec = spec
        self._future = self._pool.submit(lambda: Kernel(spec).start())


#: This process's spare.
SPARE = SparePool()


def take_kernel(spec: KernelSpec) -> Kernel:
    """:meth:`SparePool.take` of this process's spare."""
    return SPARE.take(spec)


def start_spare(spec: KernelSpec) -> None:
    """:meth:`SparePool.start` of this process's spare."""
    SPARE.start(spec)
