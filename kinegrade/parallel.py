"""Work spread over processes (or a Dask cluster), results taken as they finish: the one pool loop of the products.

``notebooks grade`` runs a student per task in spawned workers (or on a cluster), ``notebooks
assign`` a chunk of students per forked worker; both read :func:`map_unordered`'s results as
they come, each task's failure apart from the others'.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass


@dataclass(frozen=True)
class Lost:
    """A task that gave no result: its worker died or it raised ``error``."""

    error: BaseException


def map_unordered(fn, items, workers: int = 1, *, here: bool = False, context: str = "spawn", scheduler: str | None = None,
                  initializer=None, initargs=(), poll=None, poll_seconds: float = 0.2):
    """Yield ``(item, fn(item))`` for each item as it finishes, or ``(item, Lost(error))`` when it failed.

    Parameters
    ----------
    workers : int
        Worker processes (at least one, even for one item: a worker that dies takes only its items).
    here : bool
        Run the items in this process instead, in order (no worker is started).
    context : str
        How workers start: ``"spawn"`` (a fresh interpreter, nothing inherited) or ``"fork"``
        (they share the parent's imports and data).
    scheduler : str, optional
        A Dask distributed scheduler's address: the items run on its cluster instead.
    initializer, initargs
        Run once in each worker process before its first item.
    poll : callable, optional
        Called about every ``poll_seconds`` while waiting (a progress bar's refresh).

    Examples
    --------
    >>> sorted(r for _, r in map_unordered(abs, [-2, 1, -3], here=True))
    [1, 2, 3]
    """
    items = list(items)
    if scheduler:
        yield from _on_cluster(fn, items, scheduler)
        return
    if here:
        if initializer is not None:
            initializer(*initargs)
        for item in items:
            try:
                yield item, fn(item)
            except Exception as exc:
                yield item, Lost(exc)
            if poll is not None:
                poll()
        return
    yield from _in_pools(fn, items, workers, context, initializer, initargs, poll, poll_seconds)


#: Pools a run may lose before every item still waiting is given up (each loss is a worker that died).
MAX_BROKEN_POOLS = 8


def _in_pools(fn, items, workers, context, initializer, initargs, poll, poll_seconds):
    """The items in a process pool; when a worker dies (the pool is broken), a new pool for the rest.

    The items that were running when the pool broke are run again first, one at a time in a pool of
    their own, so the one that kills its worker is known and is the only item lost.
    """
    args = (context, initializer, initargs, poll, poll_seconds)
    queue, alone, broken = list(range(len(items))), [], 0
    while queue or alone:
        if alone:
            lost, _ = yield from _one_pool(fn, items, [alone.pop(0)], 1, *args)
            for k in lost:
                yield items[k], Lost(RuntimeError("its worker died while grading it (over its memory, or a crash); "
                                                  "the others were graded in a new pool"))
            continue
        lost, suspects = yield from _one_pool(fn, items, queue, workers, *args)
        broken += bool(lost)
        if broken > MAX_BROKEN_POOLS:
            for k in lost:
                yield items[k], Lost(RuntimeError(f"the worker pool broke {broken} times; not run"))
            return
        alone = suspects or lost[:1]
        queue = [k for k in lost if k not in alone]


def _one_pool(fn, items, indices, workers, context, initializer, initargs, poll, poll_seconds):
    """Yield the results of ``items[k]`` for ``k`` in ``indices`` from one pool; return ``(lost, suspects)``: the
    indices a broken pool took with it, and those of them that were running when it broke."""
    from concurrent.futures.process import BrokenProcessPool

    lost, running = [], set()
    with ProcessPoolExecutor(max_workers=max(1, workers), mp_context=multiprocessing.get_context(context),
                             initializer=initializer, initargs=initargs) as pool:
        pending = {pool.submit(fn, items[k]): k for k in indices}
        while pending:
            done, _ = wait(pending, timeout=poll_seconds, return_when=FIRST_COMPLETED)
            if poll is not None:
                poll()
            for fut in done:
                k = pending.pop(fut)
                try:
                    yield items[k], fut.result()
                except BrokenProcessPool:
                    lost.append(k)
                except Exception as exc:
                    yield items[k], Lost(exc)
            running = {k for fut, k in pending.items() if fut.running()} or running
    return lost, [k for k in lost if k in running]


def _on_cluster(fn, items, scheduler):
    from dask.distributed import Client, as_completed

    client = Client(scheduler)
    try:
        futures = {client.submit(fn, item, pure=False): item for item in items}
        for fut in as_completed(futures):
            try:
                yield futures[fut], fut.result()
            except Exception as exc:
                yield futures[fut], Lost(exc)
    finally:
        client.close()
