"""The gradebook of a notebook batch: grades.csv, item-stats.csv and report.html.

grades.csv has one row per roster student, with the roster's own columns (name, e-mail,
section...) kept beside the grade. item-stats.csv and the class report give, per part, the
statistics of :func:`kinegrade.grader.analytics.item_statistics` (mean, % full marks, % attempted,
the discrimination index, each diagnosis as a share of the students who handed something in; a
note on full marks is no mistake); missing students are listed apart. The
documents come from ``templates/gradebook/``.
"""

from __future__ import annotations

import base64
import csv
import io
from pathlib import Path

from ..files import atomic_write, csv_text
from ..grader.analytics import item_statistics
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
    """The CSV text: student, the roster's other columns, total (in force), max, status, the total as graded, the days
    late (:mod:`.late`) and the instructor's adjustments (:mod:`.overrides`), then points and diagnosis per part.

    ``rows`` holds a :class:`~.results.StudentResult` for every roster student.
    """
    variables = _variables(key)
    extra = [c for c in key.get("roster_fields", []) if c != "student"]
    columns = key.get("roster_columns", {})
    header = ["student", *extra, "total", "max", "status", "graded_total", "days_late", "adjusted"]
    for v in variables:
        header += [f"{v}_points", f"{v}_diagnosis"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for sid in key["roster"]:
        r = rows[sid]
        graded = r.graded_total if r.graded_total is not None else r.total
        adjusted = "; ".join(n[len("adjusted by the instructor: "):] for n in r.notes if n.startswith("adjusted by the instructor: "))
        late = "" if r.days_late is None else str(r.days_late)
        line = [sid, *[columns.get(sid, {}).get(c, "") for c in extra], f"{r.total:g}", f"{r.max:g}", r.text, f"{graded:g}", late,
                adjusted]
        for v in variables:
            p = r.parts.get(v)
            line += [f"{p.points:g}", p.grade.diagnosis or ""] if p else ["0", ""]
        w.writerow(line)
    return buf.getvalue()


def item_stats(key: dict, rows: dict) -> list:
    """Per part (in the workbook's order), over the students who handed in: its problem and title, points, mean,
    % full marks, % attempted, discrimination index and each diagnosis's share (:func:`~kinegrade.grader.analytics.item_statistics`)."""
    graded = [rows[s] for s in key["roster"] if rows[s].status != Status.MISSING]
    stats = item_statistics([{v: (p.points, p.max, p.grade) for v, p in r.parts.items()} for r in graded],
                            [r.total for r in graded])
    out = []
    for v, k, part in (key["students"][key["roster"][0]]["variables"] if key["roster"] else []):
        st = stats.get(v, {"n": 0, "mean": 0.0, "full": 0.0, "attempted": 0.0, "discrimination": None, "diagnoses": {}})
        top = next((p.max for r in graded for name, p in r.parts.items() if name == v), 0.0)
        out.append({"problem": k + 1, "title": key["problems"][k]["title"], "part": part, "variable": v, "points": f"{top:g}",
                    "n": st["n"], "mean": f"{st['mean'] * top:.2f}", "full_marks_pct": f"{100 * st['full']:.0f}",
                    "attempted_pct": f"{100 * st['attempted']:.0f}",
                    "discrimination": "" if st["discrimination"] is None else f"{st['discrimination']:.2f}",
                    "diagnoses": "; ".join(f"{c} {100 * x:.0f}%" for c, x in st["diagnoses"].items()),
                    "shares": st["diagnoses"]})
    return out


ITEM_COLUMNS = ("problem", "title", "part", "variable", "points", "n", "mean", "full_marks_pct", "attempted_pct",
                "discrimination", "diagnoses")


def write_gradebook(out: Path, key: dict, rows: dict, kind: str, strangers, weak_allowed: bool = False) -> None:
    """grades.csv (one row per roster student), item-stats.csv (one row per part) and report.html, from the finished rows."""
    items = item_stats(key, rows)
    atomic_write(out / "grades.csv", grades_csv(key, rows))
    atomic_write(out / "item-stats.csv", csv_text([{c: i[c] for c in ITEM_COLUMNS} for i in items], ITEM_COLUMNS))
    atomic_write(out / "report.html", report_html(key, rows, _variables(key), kind, strangers, weak_allowed, items))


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


def _histogram(title: str, totals, top: float) -> str:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 3), dpi=100, layout="constrained")
    ax = fig.add_subplot()
    ax.hist(totals, bins=10, range=(0, top), color="#1f77b4", edgecolor="white")
    ax.set_xlabel("total points")
    ax.set_ylabel("students")
    ax.set_title(title)
    return _png(fig)


def _section_column(key) -> str | None:
    return next((c for c in key.get("roster_fields", []) if c.strip().lower() == "section"), None)


def report_html(key, rows, variables, kind, strangers, weak_allowed=False, items=None) -> str:
    """The class report: score histogram (and one per section, when the roster has a section column), each part's
    statistics beside its problem's title, the share of each diagnosis per part, every student's status."""
    roster = key["roster"]
    graded = [rows[s] for s in roster if rows[s].status != Status.MISSING]
    missing = [s for s in roster if rows[s].status == Status.MISSING]
    top = key_points(key) or 1.0
    histogram = _histogram(f"{key['title']}: scores of the {len(graded)} who handed in", [r.total for r in graded], top)
    section = _section_column(key)
    sections = []
    if section:
        by = {}
        for r in graded:
            by.setdefault(key.get("roster_columns", {}).get(r.student, {}).get(section, "") or "(none)", []).append(r.total)
        sections = [{"name": name, "n": len(t), "chart": _histogram(f"section {name}: {len(t)} students", t, top)}
                    for name, t in sorted(by.items())]
    items = items if items is not None else item_stats(key, rows)
    n = max(1, len(graded))
    parts = []
    for item in items:
        counts = {c: round(x * n) for c, x in item["shares"].items()}
        parts.append({"variable": item["variable"], "title": item["title"], "problem": item["problem"],
                      "chart": _png(diagnosis_chart(item["variable"], counts, n)) if counts else None,
                      "diagnoses": [{"code": d, "share": f"{100 * c / n:.0f}", "count": c}
                                    for d, c in sorted(counts.items(), key=lambda x: (-x[1], x[0]))]})
    students = [{"student": s, "total": f"{rows[s].total:g}", "status": rows[s].text, "notes": rows[s].notes[:3]}
                for s in roster]
    sandbox = describe_sandbox(kind)
    if weak_allowed:
        sandbox += ". The instructor allowed this weak sandbox with --allow-weak-sandbox"
    return render("html", "gradebook/report.html.j2", title=key["title"], sandbox=sandbox, weak=weak_allowed,
                  histogram=histogram, parts=parts, students=students, handed_in=len(graded), missing=missing,
                  strangers=[terminal_safe(s, 200) for s in strangers], items=items, sections=sections)
