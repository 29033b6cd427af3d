"""The one pool loop: a worker that dies costs only the item it was running (issue 25)."""

import os
import signal

from kinegrade.parallel import Lost, map_unordered


def _square_or_die(x):
    if x == 7:
        os.kill(os.getpid(), signal.SIGKILL)  # as the kernel would for a worker over its memory
    return x * x


def test_a_worker_killed_by_one_item_costs_only_that_item():
    out = dict(map_unordered(_square_or_die, range(12), 2, context="fork", poll_seconds=0.05))
    assert sorted(out) == list(range(12))
    assert isinstance(out[7], Lost) and "worker died while grading it" in str(out[7].error)
    assert {k: v for k, v in out.items() if k != 7} == {k: k * k for k in range(12) if k != 7}


def test_two_killers_in_one_run_are_both_named_and_the_rest_graded():
    out = list(map_unordered(_square_or_die, [7, 1, 2, 7, 3, 4], 2, context="fork", poll_seconds=0.05))
    assert sorted((x, v) for x, v in out if not isinstance(v, Lost)) == [(1, 1), (2, 4), (3, 9), (4, 16)]
    assert [x for x, v in out if isinstance(v, Lost)] == [7, 7]
