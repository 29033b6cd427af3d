"""The gradebook of a notebook batch: grades.csv, report.html, and each student's feedback.

The class report counts diagnoses with :func:`kinegrade.grader.summarize`, the same
analytics any other grader output uses; documents come from ``templates/gradebook/``.
"""

from __future__ import annotations

import base64
import csv
import io
from pathlib import Path

from ..files import atomic_write
from ..grader import Grade, summarize
from ..templating import render
from .sandbox import describe_sandbox


def feedback(nb, row) -> tuple:
    """(HTML, Markdown): the executed notebook with a feedback cell after each answer cell, and a summary."""
    parts = [{"variable": v, "points": f"{r['points']:g}", "max": f"{r['max']:g}", "feedback": r["feedback"]}
             for v, r in row["parts"].items()]
    md = render("markdown", "gradebook/feedback.md.j2", student=row["student"], total=f"{row['total']:g}",
                max=f"{row['max']:g}", status=row["status"], notes=row["notes"], parts=parts)
    if nb is None:
        from html import escape

        return f"<html><body><pre>{escape(md)}</pre></body></html>", md
    import nbformat

    out = nbformat.v4.new_notebook(metadata=nb.metadata)
    out.cells.append(nbformat.v4.new_markdown_cell(md.replace("# Feedback", "## Feedback", 1)))
    for cell in nb.cells:
        out.cells.append(cell)
        meta = cell.get("metadata", {}).get("kinegrade")
        if isinstance(meta, dict) and meta.get("variable") in row["parts"]:
            r = row["parts"][meta["variable"]]
            out.cells.append(nbformat.v4.new_markdown_cell(f"> **Feedback on `{meta['variable']}`: {r['points']:g}/{r['max']:g}.** {r['feedback']}"))
    try:
        html, _ = _html_exporter().from_notebook_node(out)
    except Exception:
        from html import escape

        html = f"<html><body><pre>{escape(md)}</pre></body></html>"
    return html, md


_EXPORTER = None


def _html_exporter():
    """One nbconvert exporter per process (building one loads its templates: slow)."""
    global _EXPORTER
    if _EXPORTER is None:
        from nbconvert import HTMLExporter

        _EXPORTER = HTMLExporter(template_name="classic")
    return _EXPORTER


def write_gradebook(out: Path, key: dict, rows: dict, kind: str, strangers) -> None:
    """grades.csv (one row per roster student) and report.html, from the finished rows."""
    variables = [v for v, _, _ in key["students"][key["roster"][0]]["variables"]] if key["roster"] else []
    header = ["student", "total", "max", "status"]
    for v in variables:
        header += [f"{v}_points", f"{v}_diagnosis"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for sid in key["roster"]:
        r = rows.get(sid, {"total": 0, "max": 0, "status": "not graded", "parts": {}})
        line = [sid, f"{r['total']:g}", f"{r['max']:g}", r["status"]]
        for v in variables:
            p = r["parts"].get(v, {})
            line += [f"{p.get('points', 0):g}", p.get("diagnosis") or ""]
        w.writerow(line)
    atomic_write(out / "grades.csv", buf.getvalue())
    atomic_write(out / "report.html", report_html(key, rows, variables, kind, strangers))


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return base64.b64encode(buf.getvalue()).decode()


def report_html(key, rows, variables, kind, strangers) -> str:
    """The class report: score histogram, the share of each diagnosis per part, every student's status."""
    from matplotlib.figure import Figure

    roster = key["roster"]
    graded = [rows[s] for s in roster if s in rows]
    top = float(sum(p["points"] for p in key["problems"])) or 1.0
    fig = Figure(figsize=(6, 3), dpi=100)
    ax = fig.add_subplot()
    ax.hist([r["total"] for r in graded], bins=10, range=(0, top), color="#1f77b4", edgecolor="white")
    ax.set_xlabel("total points")
    ax.set_ylabel("students")
    ax.set_title(f"{key['title']}: scores")
    fig.tight_layout()
    summary = summarize({v: Grade(r["parts"][v]["score"], "", r["parts"][v].get("diagnosis"))
                         for v in variables if v in r["parts"]} for r in graded)
    n = max(1, len(roster))
    parts = []
    for v in variables:
        counts = summary.get(v, {}).get("diagnoses", {})
        chart = None
        if counts:
            f2 = Figure(figsize=(6, 0.9 + 0.35 * len(counts)), dpi=100)
            a2 = f2.add_subplot()
            names = sorted(counts, key=counts.get)
            a2.barh(names, [100 * counts[c] / n for c in names], color="#ff7f0e")
            a2.set_xlabel("% of students")
            a2.set_title(v)
            f2.tight_layout()
            chart = _png(f2)
        parts.append({"variable": v, "chart": chart,
                      "diagnoses": [{"code": d, "share": f"{100 * c / n:.0f}"} for d, c in sorted(counts.items(), key=lambda x: -x[1])]})
    students = [{"student": s, "total": f"{rows[s]['total']:g}", "status": rows[s]["status"]} for s in roster if s in rows]
    return render("html", "gradebook/report.html.j2", title=key["title"], sandbox=describe_sandbox(kind),
                  histogram=_png(fig), parts=parts, students=students, strangers=strangers)
