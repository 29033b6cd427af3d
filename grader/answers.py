"""Typed answers graded against a key file: what ``kinegrade grade-answers KEY.json ANSWERS.json`` does.

A key is what ``kinegrade generate --json`` writes (a list of instances, or one); the answers are,
per instance, an object of part name → the answer as typed (a string, or a JSON list).
"""

from __future__ import annotations

import json

from ..problems.instance import Instance
from .grading import grade_instance


def grade_answers(key, answers) -> list:
    """One row per part of every instance: instance (from 1), type, seed, part, score, points, diagnosis, format error, feedback.

    Raises ValueError naming KEY or ANSWERS when either is not what it should be.

    Examples
    --------
    >>> from kinegrade.problems import generate
    >>> inst = generate("screw-axis", 1)
    >>> rows = grade_answers([inst.to_dict()], [{"S": inst.part("S").answer.tolist()}])
    >>> [(r["part"], r["score"], r["points"]) for r in rows]
    [('S', 1.0, 1.0)]
    """
    instances = key if isinstance(key, list) else [key]
    if not instances or not all(isinstance(i, dict) and "parts" in i for i in instances):
        raise ValueError("KEY: expected instances as written by `kinegrade generate --json` (a list of objects with 'parts')")
    if isinstance(answers, dict):
        answers = [answers] if len(instances) == 1 else None
    if not isinstance(answers, list) or len(answers) != len(instances) or not all(isinstance(a, dict) for a in answers):
        raise ValueError(f"ANSWERS: expected one object of part name → typed answer per instance of KEY "
                         f"({len(instances)} instance{'s' if len(instances) != 1 else ''}), as a list, or one object for one instance")
    rows = []
    for k, (inst, ans) in enumerate(zip(instances, answers), 1):
        unknown = sorted(set(ans) - {p.get("name") for p in inst["parts"] if isinstance(p, dict)})
        if unknown:
            raise ValueError(f"ANSWERS: instance {k} has no part named {unknown[0]!r}")
        try:
            instance = Instance.from_dict(inst)
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"KEY: instance {k} is not an instance written by `kinegrade generate --json` ({exc})") from None
        result = grade_instance(instance, {n: (v if isinstance(v, str) else json.dumps(v)) for n, v in ans.items()})
        for r in result.rows():
            rows.append({"instance": k, "type": instance.type, "seed": instance.seed, "part": r["part"], "score": r["score"],
                         "points": r["points"], "diagnosis": r["diagnosis"], "format_error": r["format_error"],
                         "feedback": r["feedback"]})
    return rows
