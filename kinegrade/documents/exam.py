"""Printable exams (from student views only) and their LaTeX/PDF answer keys.

    kinegrade exam SPEC --versions N --out DIR
        DIR/version-<k>/exam.tex, exam.pdf, key.tex, key.pdf (figures drawn in TikZ, inside); DIR/versions.csv

Exam versions have their own seeds (``exam_instances``), apart from the students' homework
variants. The exam document is built from :class:`~kinegrade.problems.instance.StudentView`
objects, so it cannot print an answer; the key from the matching key views.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..files import atomic_write
from ..progress import Progress
from ..render.figures.tikz import render_tikz
from ..problems.instance import KeyView, StudentView
from ..problems.model import Kind
from ..problems.spec import Spec, exam_instances
from ..render.answers import answer_latex
from ..render.latex import fit, inline_latex, markdown_latex, steps_latex, text
from ..render.sheet import CONVENTIONS, points_text, problem_sheet
from ..templating import render
from .pdf import build_pdfs

INSTRUCTIONS = ("Show your working in the space under each part and write your final answer in its box. "
                "Give numbers to at least three significant figures.")


def working_space(slot, cm=None) -> float:
    """Room for working (cm) before a part's answer box: ``cm`` if given, else sized by the answer.

    Examples
    --------
    >>> from kinegrade.problems.instance import Kind, Slot, Tolerance
    >>> working_space(Slot("T", "", Kind.MATRIX, 4, 4, 1.0, Tolerance())), working_space(Slot("c", "", Kind.CHOICE, 1, 1, 1.0, Tolerance()))
    (4.0, 0.0)
    """
    if cm is not None:
        return float(cm)
    if slot.kind == Kind.CHOICE:
        return 0.0
    if slot.kind == Kind.COUNT:
        return 1.0
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return 2.0
    if slot.columns == 1:
        return 3.0
    return 4.0


#: Text width (cm) of the A4 page with 2 cm margins, and the share of it a box beside the working space may take.
TEXT_WIDTH, SIDE_SHARE = 17.0, 0.44
#: Boxes with at most this many columns sit beside the working space (the part's height is the larger of the two).
SIDE_COLUMNS = 4


def box_columns(slot) -> int:
    """Columns of a part's box: a set's box has room for the largest set of its type, whatever this variant's count."""
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return 1
    if slot.kind == Kind.JOINT_ANGLE_SET:
        return 2 if slot.rows <= 3 else 8
    return slot.columns


def beside(slot) -> bool:
    """Whether the box sits to the right of the working space (narrow boxes) rather than below it."""
    return box_columns(slot) <= SIDE_COLUMNS


def answer_box(slot, tag: str = "") -> str:
    """An empty box shaped like the answer (one cell per entry; a line for a number), headed "Answer ``tag``".

    Sized to fit beside the working space when :func:`beside`, else the text width.
    """
    head = r"{\footnotesize\sffamily Answer %s}\\[2pt]" % tag
    room = TEXT_WIDTH * (SIDE_SHARE if beside(slot) else 1.0) - 1.0
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return head + r"\fbox{\rule{0pt}{0.9cm}\rule{%.2fcm}{0pt}}" % min(5.0, room)
    n, m = slot.rows, box_columns(slot)
    width = min(1.7, (room - 0.45 * m) / m)  # cells plus their padding fit the room
    row = " & ".join([""] * m) + r" \\[0.25cm] \hline"
    return (head + "\n\\begin{tabular}{|" + ("p{%.2fcm}|" % width) * m + "}\\hline\n" + "\n".join([row] * n) +
            "\n\\end{tabular}")


def _part(sheet, part, body, space=0.0, side=False) -> dict:
    return {"tag": sheet.label(part), "points": part.points, "prompt": inline_latex(part.body),
            "graded": text(f"graded {part.graded}") if part.graded else "",
            "choices": [{"number": c.number, "text": text(c.text)} for c in part.choices], "body": body,
            "space": f"{space:g}cm" if space else "", "side": side}


def _problem(sheet, figure, parts, steps="") -> dict:
    return {"number": sheet.number, "title": text(sheet.title), "points": sheet.points,
            "statement": markdown_latex(sheet.statement), "figure": figure, "parts": parts, "steps": steps,
            "credit": text(f"Credit for named mistakes, as the course set it: {sheet.credit}.") if sheet.credit and steps else ""}


def exam_problem(view: StudentView, number: int, title: str, figure: dict | None, space=None, policy=None) -> dict:
    """One exam problem's data for the template: statement, figure, working space and answer boxes; no key.

    ``figure``: the figure drawn, ``{"tikz": ...}`` (see :func:`figure_sources`), or None.
    ``space``: cm of working space before each box (None: sized by each answer).
    """
    if not isinstance(view, StudentView):
        raise TypeError("exam_problem takes a StudentView: the exam is built from the student view only")
    sheet = problem_sheet(view, number, title, policy, conventions_stated=True)
    return _problem(sheet, figure, [_part(sheet, p, answer_box(p.slot, sheet.label(p)), working_space(p.slot, space), beside(p.slot))
                                    for p in sheet.parts])


def key_problem(kv: KeyView, number: int, title: str, figure: dict | None, policy=None) -> dict:
    """One key problem's data: the statement, each part's answer, and the worked steps."""
    sheet = problem_sheet(kv, number, title, policy, conventions_stated=True)
    parts = [_part(sheet, p, fit(f"{p.symbol} = {answer_latex(p.answer)}")) for p in sheet.parts]
    return _problem(sheet, figure, parts, steps_latex(sheet.steps))


def figure_sources(figures) -> dict:
    """Problem number (from 1) -> ``{"tikz": source}`` for each figure that is not None (one per problem, in order).

    The figures are drawn in the document (TikZ, its own fonts): nothing to write beside it.
    """
    return {k: {"tikz": render_tikz(f)} for k, f in enumerate(figures, 1) if f is not None}


def document_latex(spec: Spec, problems: list, heading: str, key: bool, total: float, cover: bool = True) -> str:
    """The whole document: a cover page (name, ID, points per problem), then the problems.

    Problems flow from page to page (``spec.paper["page_break"] == "none"``) or each starts a
    new page (``"problem"``); a part's label, working space and box never split across pages, and a
    statement is kept with its first part.
    """
    return render("latex", "exam/document.tex.j2", title=text(spec.title), course=text(spec.course), heading=text(heading),
                  key=key, problems=problems, total=points_text(total), conventions=inline_latex(CONVENTIONS),
                  instructions=INSTRUCTIONS,
                  page_break=spec.paper["page_break"] == "problem", cover=cover)


def space_asked(spec: Spec, k: int):
    """The working space asked for problem ``k`` (0-based): its own, else the spec's, else None (auto)."""
    own = spec.problems[k].working_space
    if own is not None:
        return own
    return None if spec.paper["working_space"] == "auto" else spec.paper["working_space"]


def write_exam(spec: Spec, versions: int, out_dir, pdf=True, progress=False, jobs: int | None = None) -> dict:
    """Exam versions with answer keys, and versions.csv mapping version to seeds (``progress``: a bar on stderr).

    The documents are written, then built to PDF ``jobs`` at a time (default: the cores, at most 4), their
    shared preamble compiled once (:func:`~kinegrade.documents.pdf.build_pdfs`).
    """
    if versions < 1:
        raise ValueError(f"--versions: expected a positive integer; got {versions}")
    out = Path(out_dir)
    rows, texs = [], []
    with Progress("exam", versions * (4 if pdf else 2), progress) as bar:
        for v in range(1, versions + 1):
            label = f"version-{v}"
            instances = exam_instances(spec, v)
            vdir = out / label
            figures = figure_sources([i.student_view().figure for i in instances])
            for k, inst in enumerate(instances, 1):
                rows.append({"version": v, "problem": k, "id": spec.problems[k - 1].id, "type": inst.type, "seed": inst.seed})
            exam = [exam_problem(i.student_view(), k, p.title, figures.get(k), space_asked(spec, k - 1), p.grading)
                    for k, (i, p) in enumerate(zip(instances, spec.problems), 1)]
            key = [key_problem(i.key_view(), k, p.title, figures.get(k), p.grading)
                   for k, (i, p) in enumerate(zip(instances, spec.problems), 1)]
            for name, problems, is_key in (("exam", exam, False), ("key", key, True)):
                tex = vdir / f"{name}.tex"
                total = sum(i.points for i in instances)
                atomic_write(tex, document_latex(spec, problems, f"{'Answer key, ' if is_key else ''}version {v}", is_key, total))
                texs.append((f"{label}/{name}", tex))
                bar.step()
        built = build_pdfs([t for _, t in texs], jobs, on_done=bar.step) if pdf else []  # a LaTeX error is raised here
    messages = [b.message for b in built]
    overfull = [f"{where}: {o}" for (where, _), b in zip(texs, built) for o in b.overfull]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["version", "problem", "id", "type", "seed"])
    w.writeheader()
    w.writerows(rows)
    atomic_write(out / "versions.csv", buf.getvalue())
    return {"out": out, "versions": versions, "pdf": pdf and all(m == "ok" for m in messages),
            "message": next((m for m in messages if m != "ok"), "ok"), "overfull": overfull}
