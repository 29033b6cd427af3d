"""Printable exams (from student views only) and their LaTeX/PDF answer keys.

    kinegrade exam SPEC --versions N --out DIR
        DIR/version-<k>/exam.tex, exam.pdf, key.tex, key.pdf, figures; DIR/versions.csv

Exam versions have their own seeds (``exam_instances``), apart from the students' homework
variants. The exam document is built from :class:`~kinegrade.problems.model.StudentView`
objects, so it cannot print an answer; the key from the matching key views.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..files import atomic_write
from ..problems.figures.mpl import render as render_figure
from ..problems.model import KeyView, Kind, StudentView
from ..problems.spec import Spec, exam_instances
from ..render.answers import answer_latex, symbol
from ..render.latex import fit, inline_latex, markdown_latex, points, steps_latex, text
from ..templating import render
from .pdf import build_pdf

CONVENTIONS = r"Twists and screws are $[\omega; v]$; vectors are columns; angles in radians unless stated."


def answer_box(slot) -> str:
    """An empty box shaped like the answer: one cell per entry (a line for a number)."""
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return r"\fbox{\rule{0pt}{0.9cm}\rule{4cm}{0pt}}"
    n, m = slot.rows, slot.columns
    if slot.kind == Kind.JOINT_ANGLE_SET:
        m = 2 if n <= 3 else 8  # room for every solution there can be, whatever this variant's count
    width = min(1.7, (15.5 - 0.45 * m) / m)  # cells plus their padding fit the 17 cm text width
    row = " & ".join([""] * m) + r" \\[0.55cm] \hline"
    return ("\\begin{center}\\begin{tabular}{|" + ("p{%.2fcm}|" % width) * m + "}\\hline\n" + "\n".join([row] * n) +
            "\n\\end{tabular}\\end{center}")


def _part(slot, body) -> dict:
    return {"label": f"${symbol(slot.name)}$", "points": points(slot.points), "prompt": inline_latex(slot.prompt),
            "choices": [{"number": c.number, "text": text(c.text)} for c in slot.choices], "body": body}


def exam_problem(view: StudentView, number: int, title: str, figure: str | None) -> dict:
    """One exam problem's data for the template: statement, figure and answer boxes; no key."""
    if not isinstance(view, StudentView):
        raise TypeError("exam_problem takes a StudentView: the exam is built from the student view only")
    return {"number": number, "title": text(title), "points": points(view.points), "statement": markdown_latex(view.statement),
            "figure": figure, "parts": [_part(s, answer_box(s)) for s in view.slots], "steps": ""}


def key_problem(kv: KeyView, number: int, title: str, figure: str | None) -> dict:
    """One key problem's data: the statement, each part's answer, and the worked steps."""
    view = kv.student
    parts = [_part(s, fit(f"{symbol(s.name)} = {answer_latex(kv.part(s.name))}")) for s in view.slots]
    return {"number": number, "title": text(title), "points": points(view.points), "statement": markdown_latex(view.statement),
            "figure": figure, "parts": parts, "steps": steps_latex(kv.steps)}


def document_latex(spec: Spec, problems: list, heading: str, key: bool, total: float) -> str:
    """The whole document: a cover page (name, ID, points per problem), then the problems."""
    return render("latex", "exam/document.tex.j2", title=text(spec.title), course=text(spec.course), heading=text(heading),
                  key=key, problems=problems, total=points(total), conventions=CONVENTIONS)


def write_exam(spec: Spec, versions: int, out_dir, pdf=True) -> dict:
    """Exam versions with answer keys, and versions.csv mapping version to seeds."""
    if versions < 1:
        raise ValueError(f"--versions: expected a positive integer; got {versions}")
    out = Path(out_dir)
    rows, messages, overfull = [], [], []
    for v in range(1, versions + 1):
        label = f"version-{v}"
        instances = exam_instances(spec, v)
        vdir = out / label
        figures = {}
        for k, inst in enumerate(instances, 1):
            if inst.figure is not None:
                atomic_write(vdir / f"figure-{k}.pdf", render_figure(inst.figure, "pdf"))
                figures[k] = f"figure-{k}.pdf"
            rows.append({"version": v, "problem": k, "id": spec.problems[k - 1].id, "type": inst.type, "seed": inst.seed})
        exam = [exam_problem(i.student_view(), k, p.title, figures.get(k)) for k, (i, p) in enumerate(zip(instances, spec.problems), 1)]
        key = [key_problem(i.key_view(), k, p.title, figures.get(k)) for k, (i, p) in enumerate(zip(instances, spec.problems), 1)]
        for name, problems, is_key in (("exam", exam, False), ("key", key, True)):
            tex = vdir / f"{name}.tex"
            total = sum(i.points for i in instances)
            atomic_write(tex, document_latex(spec, problems, f"{'Answer key, ' if is_key else ''}version {v}", is_key, total))
            if pdf:
                built = build_pdf(tex)
                messages.append(built.message)
                overfull += [f"{label}/{name}: {o}" for o in built.overfull]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["version", "problem", "id", "type", "seed"])
    w.writeheader()
    w.writerows(rows)
    atomic_write(out / "versions.csv", buf.getvalue())
    return {"out": out, "versions": versions, "pdf": pdf and all(m == "ok" for m in messages),
            "message": next((m for m in messages if m != "ok"), "ok"), "overfull": overfull}
