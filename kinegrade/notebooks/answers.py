"""Answers read back from a student's kernel: untrusted JSON, checked before anything believes it.

The checkpoint writer (:func:`kinegrade.notebooks.run.checkpoint_setup`) records each answer
variable as ``{"kind": ...}``; :func:`decode` turns one record into a value the grader
reads, or into a :class:`~kinegrade.grader.Grade` that says why there is nothing to grade.
"""

from __future__ import annotations

import numpy as np

from ..grader import Grade

MAX_TEXT = 20_000


def decode(entry):
    """A checkpoint record as an array, a string, or a Grade explaining why it cannot be graded.

    Examples
    --------
    >>> decode({"kind": "array", "shape": [2, 1], "value": [1.0, 2.0]}).shape
    (2, 1)
    >>> decode({"kind": "none"}).feedback
    'No answer: the variable was not set.'
    >>> decode({"kind": "array", "shape": [3], "value": [1.0]}).format_error
    'unreadable answer'
    """
    if not isinstance(entry, dict):
        return Grade(0.0, "No answer: the variable was never set.", None, None, {"missing": True})
    kind = entry.get("kind")
    if kind == "array":
        values, shape = entry.get("value"), entry.get("shape")
        ok = (isinstance(values, list) and isinstance(shape, list) and len(shape) <= 2
              and all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x <= 10_000 for x in shape)
              and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in values)
              and int(np.prod(shape)) == len(values))
        if not ok:
            return Grade(0.0, "Your answer could not be read back.", None, "unreadable answer", {})
        return np.array(values, dtype=float).reshape(shape or (1,))
    if kind == "text" and isinstance(entry.get("value"), str):
        return entry["value"][:MAX_TEXT]
    if kind in ("missing", "none"):
        return Grade(0.0, "No answer: the variable was not set." if kind == "none" else "No answer: the variable is missing.",
                     None, None, {"missing": True})
    if kind == "nonfinite":
        return Grade(0.0, "Your answer contains NaN or infinite values.", None, "NaN or infinite values", {})
    typename = entry.get("type") if isinstance(entry.get("type"), str) else "value"
    return Grade(0.0, f"Your answer is a {typename[:60]}, not a numpy array of numbers.", None, f"wrong type ({typename[:60]})", {})
