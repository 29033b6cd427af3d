"""server.py's phases run as PrairieLearn runs them, each checked against the data contract.

Before each phase ``random`` and ``numpy.random`` are seeded from the variant seed; after it,
the keys it changed must be among those the phase may change (PrairieLearn's ``checkData``),
and ``data`` must stay plain JSON (no NaN, no numpy scalars). :func:`submit` is one submission:
the elements parse, then ``parse``; the elements grade, then ``grade``, whose score must be the
weighted total of ``partial_scores``.
"""

from __future__ import annotations

import copy
import math
import random

import numpy as np

from .elements import weighted_score

ALLOWED = {
    "generate": {"params", "correct_answers"},
    "prepare": {"params", "correct_answers"},
    "parse": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback"},
    "grade": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback", "partial_scores", "score"},
    "test": {"raw_submitted_answers", "partial_scores", "score", "format_errors", "feedback"},
}


class Failure(Exception):
    """A check the question failed, said the way the tester reports it."""


def json_problems(x, where="data"):
    """Why ``x`` is not plain JSON (NaN, inf, numpy scalars, tuples, non-string keys), or []."""
    out = []
    if isinstance(x, dict):
        for k, v in x.items():
            if not isinstance(k, str):
                out.append(f"{where}: key {k!r} is not a string")
            out += json_problems(v, f"{where}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out += json_problems(v, f"{where}[{i}]")
    elif type(x) is float:
        if not math.isfinite(x):
            out.append(f"{where}: {x!r} is not allowed in JSON")
    elif x is None or type(x) in (bool, int, str):
        pass
    else:
        out.append(f"{where}: {type(x).__module__}.{type(x).__name__} is not plain JSON")
    return out[:5]


def run_phase(server, phase, data, seed):
    func = getattr(server, phase, None)
    if func is None:
        return None
    before = copy.deepcopy({k: v for k, v in data.items()})
    random.seed(seed)
    np.random.seed(seed % (2 ** 32))
    result = func(data)
    changed = {k for k in set(before) | set(data) if before.get(k) != data.get(k)}
    bad = changed - ALLOWED[phase]
    if bad:
        raise Failure(f"{phase}: changed {sorted(bad)}, which {phase}() may not change")
    if "variant_seed" in changed or "options" in changed:
        raise Failure(f"{phase}: changed the read-only variant_seed or options")
    problems = json_problems(data)
    if problems:
        raise Failure(f"{phase}: data is not JSON-safe: {problems[0]}")
    return result


def submit(server, base, els, raw, seed, files=None):
    """One submission of the raw answers ``raw`` (and, from a workspace, the saved ``files``: name and base64 contents)."""
    data = copy.deepcopy(base)
    data.update({"raw_submitted_answers": dict(raw), "submitted_answers": dict(raw), "format_errors": {},
                 "partial_scores": {}, "score": 0.0, "feedback": {}})
    if files is not None:
        data["submitted_answers"]["_files"] = copy.deepcopy(files)
    for el in els:
        el.parse(data)
    run_phase(server, "parse", data, seed)
    if data["format_errors"]:
        return data
    for el in els:
        el.grade(data)
    data["score"] = weighted_score(data)
    run_phase(server, "grade", data, seed)
    if not 0.0 <= data["score"] <= 1.0:
        raise Failure(f"grade: score {data['score']} outside [0, 1]")
    if abs(data["score"] - weighted_score(data)) > 1e-9:
        raise Failure(f"grade: score {data['score']:.6g} is not the weighted total of partial_scores ({weighted_score(data):.6g})")
    data["score"] = weighted_score(data)  # as PrairieLearn does after grade()
    return data
