"""Class-wide analytics: score distributions and how often each mistake was made, per part."""

from __future__ import annotations

from collections import Counter

import numpy as np


def summarize(grades) -> dict:
    """Per part: count, mean score, a histogram, and the frequency of each diagnosis.

    Parameters
    ----------
    grades : iterable of InstanceGrade, or of mappings part name → Grade

    Returns
    -------
    dict
        ``{part: {"n", "mean", "histogram" (10 bins over [0, 1]), "diagnoses" {code: count},
        "diagnosis_share" {code: fraction}, "format_errors", "missing"}}``

    Examples
    --------
    >>> from kinegrade.grader.grading import Grade
    >>> s = summarize([{"J_s": Grade(1.0, "")}, {"J_s": Grade(0.0, "", "space-body-swapped")}])
    >>> s["J_s"]["mean"], s["J_s"]["diagnosis_share"]
    (0.5, {'space-body-swapped': 0.5})
    """
    scores, diagnoses, format_errors, missing = {}, {}, Counter(), Counter()
    for item in grades:
        mapping = item.grades if hasattr(item, "grades") else item
        for name, g in mapping.items():
            scores.setdefault(name, []).append(g.score)
            diagnoses.setdefault(name, Counter())
            if g.diagnosis:
                diagnoses[name][g.diagnosis] += 1
            if g.format_error:
                format_errors[name] += 1
            if g.details.get("missing"):
                missing[name] += 1
    out = {}
    for name, s in scores.items():
        arr = np.array(s, dtype=float)
        hist, _ = np.histogram(arr, bins=10, range=(0.0, 1.0))
        n = len(s)
        out[name] = {
            "n": n,
            "mean": float(arr.mean()),
            "histogram": hist.tolist(),
            "diagnoses": dict(diagnoses[name].most_common()),
            "diagnosis_share": {k: v / n for k, v in diagnoses[name].most_common()},
            "format_errors": format_errors[name],
            "missing": missing[name],
        }
    return out
