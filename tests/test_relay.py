"""The relay's budget (issue 25): what it keeps of a kernel's message, and which messages it lets through."""

import zmq

from kinegrade.notebooks.sandbox.relay import DELIMITER, MAX_PREFIX, Requests, read_bounded

SIGNED = [b"signature", b'{"msg_type": "stream"}', b'{"msg_id": "r1"}', b"{}", b'{"text": "hi"}']


def _through(frames, budget=1000):
    ctx = zmq.Context()
    a, b = ctx.socket(zmq.PAIR), ctx.socket(zmq.PAIR)
    a.bind("inproc://relay-test")
    b.connect("inproc://relay-test")
    try:
        a.send_multipart(frames)
        kept, note = read_bounded(b, budget)
        return (None if kept is None else [f.bytes for f in kept]), note
    finally:
        a.close(0)
        b.close(0)
        ctx.term()


def test_a_plain_message_passes_whole():
    assert _through([b"topic", DELIMITER, *SIGNED]) == ([b"topic", DELIMITER, *SIGNED], None)


def test_buffers_are_dropped_and_counted_without_counting_against_the_budget():
    kept, note = _through([DELIMITER, *SIGNED] + [b"x" * 4000] * 30)
    assert kept == [DELIMITER, *SIGNED] and note == ("buffers", 30)


def test_a_message_over_the_budget_or_malformed_is_dropped_whole():
    assert _through([DELIMITER, *SIGNED[:-1], b"x" * 2000])[0] is None  # its content alone is over 1000 bytes
    assert _through([DELIMITER, *SIGNED[:3]]) == (None, ("dropped", sum(map(len, [DELIMITER, *SIGNED[:3]]))))
    assert _through([b"id"] * (MAX_PREFIX + 1) + [DELIMITER, *SIGNED])[0] is None  # routing frames without end
    assert _through([b"no delimiter"] * 3)[0] is None
    assert _through([b"id"] * MAX_PREFIX + [DELIMITER, *SIGNED])[0] is not None


def test_replies_pass_once_per_request_and_output_within_its_budget():
    r = Requests(budget=100)
    r.asked("a")
    assert r.passes("shell", {"msg_id": "a"}, 10, False) == (True, "a")
    assert r.passes("shell", {"msg_id": "a"}, 10, False) == (False, "a")  # a second reply to one request
    assert r.passes("control", {"msg_id": "a"}, 10, False) == (True, "a")
    assert r.passes("shell", {"msg_id": "never asked"}, 10, False) == (False, None)
    assert r.passes("iopub", {}, 10, False) == (False, None)  # no parent: not the answer to anything
    assert [r.passes("iopub", {"msg_id": "a"}, 40, False)[0] for _ in range(3)] == [True, True, False]
    statuses = [r.passes("iopub", {"msg_id": "a"}, 50, True)[0] for _ in range(Requests.STATUSES + 1)]
    assert statuses == [True] * Requests.STATUSES + [False]  # small statuses pass beyond the budget, a few
    for k in range(Requests.KEEP + 1):
        r.asked(f"later-{k}")
    assert r.passes("shell", {"msg_id": "later-1"}, 1, False)[0]  # the last KEEP requests are remembered
    assert not r.passes("shell", {"msg_id": "later-0"}, 1, False)[0] and not r.passes("iopub", {"msg_id": "a"}, 1, False)[0]


def test_each_drop_is_noted_once_a_request():
    r = Requests(budget=10)
    r.asked("a")
    assert [r.first_note("a", "over-iopub") for _ in range(2)] == [True, False]
    assert r.first_note(None, "large-iopub") and not r.first_note(None, "large-iopub")  # unknown: the latest request
    r.asked("b")
    assert r.first_note(None, "large-iopub") and r.first_note("b", "over-iopub")
