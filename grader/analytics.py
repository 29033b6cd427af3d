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


#: The share of a class in each of the groups the discrimination index compares (Kelley's 27 %).
GROUP_SHARE = 0.27


def item_statistics(results, totals) -> dict:
    """Per part, across students: mean share of its points, % full marks, % attempted, the discrimination index,
    and the share of the students whose answer lost points with each diagnosis.

    Parameters
    ----------
    results : sequence of mappings part → (points, max, Grade), one per student who handed in
    totals : sequence of float, each student's total (the same order)

    Returns
    -------
    dict
        ``{part: {"n", "mean", "full", "attempted", "discrimination" (None under 2 students a group),
        "diagnoses" {code: share}}}``; the discrimination index is the mean share of the part's points in
        the top 27 % of the class by total minus that in the bottom 27 %. A diagnosis on full marks (a row
        read as a column, with full credit) is a note, not a mistake, and is not counted.

    Examples
    --------
    >>> from kinegrade.grader.grading import Grade
    >>> rows = [{"J": (1.0, 1.0, Grade(1.0, ""))}, {"J": (0.0, 1.0, Grade(0.0, "", "transposed"))},
    ...         {"J": (1.0, 1.0, Grade(1.0, "", "row-vector"))}, {"J": (0.0, 1.0, Grade(0.0, "No answer.", None, None, {"missing": True}))}]
    >>> s = item_statistics(rows, [5, 1, 4, 0])["J"]
    >>> s["mean"], s["full"], s["attempted"], s["discrimination"], s["diagnoses"]
    (0.5, 0.5, 0.75, None, {'transposed': 0.25})
    """
    results, totals = list(results), np.asarray(list(totals), dtype=float)
    n = len(results)
    order = np.argsort(-totals, kind="stable")
    k = int(round(GROUP_SHARE * n))
    upper, lower = set(order[:k].tolist()), set(order[n - k:].tolist()) if k else set()
    names = list(dict.fromkeys(name for r in results for name in r))
    out = {}
    for name in names:
        shares, full, attempted, codes = [], 0, 0, Counter()
        for r in results:
            points, top, g = r.get(name, (0.0, 1.0, None))
            share = points / top if top else 0.0
            shares.append(share)
            full += share >= 1 - 1e-9
            attempted += g is not None and not g.details.get("missing")
            if share < 1 - 1e-9 and g is not None and g.diagnosis:
                codes[g.diagnosis] += 1
        shares = np.array(shares)
        disc = (float(shares[sorted(upper)].mean() - shares[sorted(lower)].mean()) if k >= 2 else None)
        out[name] = {"n": n, "mean": float(shares.mean()) if n else 0.0, "full": full / n if n else 0.0,
                     "attempted": attempted / n if n else 0.0, "discrimination": disc,
                     "diagnoses": {c: v / n for c, v in codes.most_common()}}
    return out
