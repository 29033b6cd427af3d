"""The gradebook of a notebook batch: grades.csv and report.html.

grades.csv has one row per roster student, with the roster's own columns (name, e-mail,
section...) kept beside the grade. The class report counts diagnoses with
:func:`kinegrade.grader.summarize`, the same analytics any other grader output uses, as
shares of the students who handed something in; missing students are listed apart. The
documents come from ``templates/gradebook/``.
"""

from __future__ import annotations

import base64
import csv
import io
from pathlib import Path

from ..files import atomic_write
from ..grader import summarize
from ..templating import render
from .results import Status
from .sandbox import describe_sandbox
from .untrusted import terminal_safe


def key_points(key: dict) -> float:
    """The assignment's total points, from its key record."""
    return float(sum(p["points"] for p in key["problems"]))


def _variables(key) -> list:
    return [v for v, _, _ in key["students"][key["roster"][0]]["variables"]] if key["roster"] else []


def grades_csv(key: dict, rows: dict) -> str:
    """The CSV text: student, the roster's other columns, total, max, status, then points and diagnosis per part.

    ``rows`` holds a :class:`~.results.StudentResult` for every roster student.
    """
    variables = _variables(key)
    extra = [c for c in key.get("roster_fields", []) if c != "student"]
    columns = key.get("roster_columns", {})
    header = ["student", *extra, "total", "max", "status"]
    for v in variables:
        header += [f"{v}_points", f"{v}_diagnosis"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for sid in key["roster"]:
        r = rows[sid]
        line = [sid, *[columns.get(sid, {}).get(c, "") for c in extra], f"{r.total:g}", f"{r.max:g}", r.text]
        for v in variables:
            p = r.parts.get(v)
            line += [f"{p.points:g}", p.grade.diagnosis or ""] if p else ["0", ""]
        w.writerow(line)
    return buf.getvalue()


def write_gradebook(out: Path, key: dict, rows: dict, kind: str, strangers, weak_allowed: bool = False) -> None:
    """grades.csv (one row per roster student) and report.html, from the finished rows."""
    atomic_write(out / "grades.csv", grades_csv(key, rows))
    atomic_write(out / "report.html", report_html(key, rows, _variables(key), kind, strangers, weak_allowed))


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None}, bbox_inches="tight", pad_inches=0.1)
    return base64.b64encode(buf.getvalue()).decode()


def diagnosis_chart(variable: str, counts: dict, handed_in: int):
    """A horizontal bar chart of the share of each diagnosis (a matplotlib Figure; long names are not clipped)."""
    from matplotlib.figure import Figure

    names = sorted(counts, key=lambda c: (counts[c], c))
    fig = Figure(figsize=(7, 1.0 + 0.38 * len(counts)), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    ax.barh(names, [100 * counts[c] / handed_in for c in names], color="#ff7f0e")
    ax.set_xlim(0, 100)
    ax.set_xlabel(f"% of the {handed_in} students who handed in")
    ax.set_title(variable)
    return fig


def report_html(key, rows, variables, kind, strangers, weak_allowed=False) -> str:
    """The class report: score histogram, the share of each diagnosis per part, every student's status."""
    from matplotlib.figure import Figure

    roster = key["roster"]
    graded = [rows[s] for s in roster if rows[s].status != Status.MISSING]
    missing = [s for s in roster if rows[s].status == Status.MISSING]
    top = key_points(key) or 1.0
    fig = Figure(figsize=(6, 3), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    ax.hist([r.total for r in graded], bins=10, range=(0, top), color="#1f77b4", edgecolor="white")
    ax.set_xlabel("total points")
    ax.set_ylabel("students")
    ax.set_title(f"{key['title']}: scores of the {len(graded)} who handed in")
    summary = summarize({v: p.grade for v, p in r.parts.items()} for r in graded)
    n = max(1, len(graded))
    parts = []
    for v in variables:
        counts = summary.get(v, {}).get("diagnoses", {})
        parts.append({"variable": v, "chart": _png(diagnosis_chart(v, counts, n)) if counts else None,
                      "diagnoses": [{"code": d, "share": f"{100 * c / n:.0f}", "count": c}
                                    for d, c in sorted(counts.items(), key=lambda x: (-x[1], x[0]))]})
    students = [{"student": s, "total": f"{rows[s].total:g}", "status": rows[s].text, "notes": rows[s].notes[:3]}
                for s in roster]
    sandbox = describe_sandbox(kind)
    if weak_allowed:
        sandbox += ". The instructor allowed this weak sandbox with --allow-weak-sandbox"
    return render("html", "gradebook/report.html.j2", title=key["title"], sandbox=sandbox, weak=weak_allowed,
                  histogram=_png(fig), parts=parts, students=students, handed_in=len(graded), missing=missing,
                  strangers=[terminal_safe(s, 200) for s in strangers])
