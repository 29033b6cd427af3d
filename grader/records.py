"""Answer records: how a student's answer variables are read out of their own process, and checked on return.

The reader (:func:`reader_source`, defined in the student's process before any of their code)
records each answer variable as ``{"kind": ...}`` in JSON; :func:`read_records` and
:func:`decode` turn what came back, untrusted, into values the grader reads or into a
:class:`~kinegrade.grader.Grade` that says why there is nothing to grade. The notebook grader's
checkpoint and PrairieLearn's workbook grader (:mod:`kinegrade.prairielearn.external`) both use them.
"""

from __future__ import annotations

import json

import numpy as np

from .results import Grade

#: Answers beyond this much JSON in one checkpoint are recorded as too large.
MAX_ANSWER_JSON = 2 * 1024 ** 2


def reader_source(name: str) -> str:
    """Python source that defines the answer reader ``name``, to run before any student code.

    ``name(names)`` returns an object whose text form is the JSON record of each variable (its
    ``repr``, for the kernel protocol's ``user_expressions``; ``.text`` in a plain process).
    The functions it needs are bound as defaults, so patching numpy, json or builtins later cannot
    reach it.
    """
    return f'''
class _KgRecord:
    __slots__ = ("text",)
    def __init__(self, text):
        self.text = text
    def __repr__(self):
        return self.text
def {name}(names, _dumps=__import__("json").dumps, _float=float, _finite=__import__("math").isfinite,
           _asarray=__import__("numpy").asarray, _str=str, _type=type, _isinstance=isinstance, _len=len,
           _list=list, _g=globals, _record=_KgRecord, _cap={MAX_ANSWER_JSON}):
    out = {{}}
    g = _g()
    used = 0
    for n in names:
        if n not in g:
            out[n] = {{"kind": "missing"}}
            continue
        v = g[n]
        try:
            if v is None:
                entry = {{"kind": "none"}}
            elif _isinstance(v, _str):
                entry = {{"kind": "text", "value": v[:20000]}}
            else:
                a = _asarray(v, dtype=_float)
                if a.size > 10000 or a.ndim > 2:
                    entry = {{"kind": "type", "type": "array of shape " + _str(a.shape)}}
                else:
                    vals = [_float(x) for x in a.ravel()]
                    if not all(_finite(x) for x in vals):
                        entry = {{"kind": "nonfinite"}}
                    else:
                        entry = {{"kind": "array", "shape": _list(a.shape), "value": vals}}
        except Exception:
            entry = {{"kind": "type", "type": _type(v).__name__[:60]}}
        text = _dumps(entry)
        used += _len(text)
        out[n] = entry if used <= _cap else {{"kind": "type", "type": "answer too large to read back"}}
    return _record(_dumps(out))
'''


def read_records(text):
    """The reader's JSON text as a dict of records, or None if it is not one (untrusted: checked, capped)."""
    if not isinstance(text, str) or len(text) > 2 * MAX_ANSWER_JSON:
        return None
    try:
        value = json.loads(text)
    except (ValueError, RecursionError):
        return None
    return value if isinstance(value, dict) else None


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
