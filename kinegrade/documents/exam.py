"""Printable exams (from student views only) and their LaTeX/PDF answer keys.

    kinegrade exam SPEC --versions N --out DIR
        DIR/version-<k>/exam.tex, exam.pdf, key.tex, key.pdf, figures.pdf (a page per figure); DIR/versions.csv

Exam versions have their own seeds (``exam_instances``), apart from the students' homework
variants. The exam document is built from :class:`~kinegrade.problems.instance.StudentView`
objects, so it cannot print an answer; the key from the matching key views.
"""

from __future__ import annotations

import csv
import io
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from ..files import atomic_write
from ..progress import Progress
from ..render.figures.mpl import render_pages
from ..problems.instance import KeyView, StudentView
from ..problems.model import Kind
from ..problems.spec import Spec, exam_instances
from ..render.answers import answer_latex
from ..render.latex import fit, inline_latex, markdown_latex, steps_latex, text
from ..render.sheet import CONVENTIONS, points_text, problem_sheet
from ..templating import render
from .pdf import build_pdf

INSTRUCTIONS = ("Show your working in the space under each part and write your final answer in its box. "
                "Give numbers to at least three significant figures.")


def working_space(slot, cm=None) -> float:
    """Room for working (cm) before a part's answer box: ``cm`` if given, else sized by the answer.

    Examples
    --------
    >>> from kinegrade.problems.instance import Kind, Slot, Tolerance
    >>> working_space(Slot("T", "", Kind.MATRIX, 4, 4, 1.0, Tolerance())), working_space(Slot("c", "", Kind.CHOICE, 1, 1, 1.0, Tolerance()))
    (5.0, 0.0)
    """
    if cm is not None:
        return float(cm)
    if slot.kind == Kind.CHOICE:
        return 0.0
    if slot.kind == Kind.COUNT:
        return 1.5
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return 2.5
    if slot.columns == 1:
        return 3.5
    return 5.0


def answer_box(slot, tag: str = "") -> str:
    """An empty box shaped like the answer (one cell per entry; a line for a number), headed "Answer ``tag``"."""
    head = r"{\footnotesize\sffamily Answer %s}\\[2pt]" % tag
    if slot.kind.is_number or (slot.rows, slot.columns) == (1, 1):
        return head + r"\fbox{\rule{0pt}{0.9cm}\rule{5cm}{0pt}}"
    n, m = slot.rows, slot.columns
    if slot.kind == Kind.JOINT_ANGLE_SET:
        m = 2 if n <= 3 else 8  # room for every solution there can be, whatever this variant's count
    width = min(1.7, (15.5 - 0.45 * m) / m)  # cells plus their padding fit the 17 cm text width
    row = " & ".join([""] * m) + r" \\[0.3cm] \hline"
    return (head + "\n\\begin{tabular}{|" + ("p{%.2fcm}|" % width) * m + "}\\hline\n" + "\n".join([row] * n) +
            "\n\\end{tabular}")


def _part(sheet, part, body, space=0.0) -> dict:
    return {"tag": sheet.label(part), "points": part.points, "prompt": inline_latex(part.body),
            "graded": text(f"graded {part.graded}") if part.graded else "",
            "choices": [{"number": c.number, "text": text(c.text)} for c in part.choices], "body": body,
            "space": f"{space:g}cm" if space else ""}


def _problem(sheet, figure, parts, steps="") -> dict:
    return {"number": sheet.number, "title": text(sheet.title), "points": sheet.points,
            "statement": markdown_latex(sheet.statement), "figure": figure, "parts": parts, "steps": steps,
            "credit": text(f"Credit for named mistakes, as the course set it: {sheet.credit}.") if sheet.credit and steps else ""}


def exam_problem(view: StudentView, number: int, title: str, figure: dict | None, space=None, policy=None) -> dict:
    """One exam problem's data for the template: statement, figure, working space and answer boxes; no key.

    ``figure``: its page in a PDF of figures, ``{"file": ..., "page": ...}`` (see :func:`figure_pages`).
    ``space``: cm of working space before each box (None: sized by each answer).
    """
    if not isinstance(view, StudentView):
        raise TypeError("exam_problem takes a StudentView: the exam is built from the student view only")
    sheet = problem_sheet(view, number, title, policy, conventions_stated=True)
    return _problem(sheet, figure, [_part(sheet, p, answer_box(p.slot, sheet.label(p)), working_space(p.slot, space))
                                    for p in sheet.parts])


def key_problem(kv: KeyView, number: int, title: str, figure: dict | None, policy=None) -> dict:
    """One key problem's data: the statement, each part's answer, and the worked steps."""
    sheet = problem_sheet(kv, number, title, policy, conventions_stated=True)
    parts = [_part(sheet, p, fit(f"{p.symbol} = {answer_latex(p.answer)}")) for p in sheet.parts]
    return _problem(sheet, figure, parts, steps_latex(sheet.steps))


def figure_pages(figures, path: Path, root: Path) -> dict:
    """Write the figures that are not None to ``path``, a PDF with a page each; return where each is.

    ``figures`` is one per problem (None: no figure); the result maps problem numbers (from 1)
    to ``{"file": <path from root, the LaTeX file's folder>, "page": n}``. One PDF embeds each
    font once for all its figures.
    """
    drawn = {k: f for k, f in enumerate(figures, 1) if f is not None}
    if drawn:
        atomic_write(path, render_pages(drawn.values()))
    return {k: {"file": path.relative_to(root).as_posix(), "page": n} for n, k in enumerate(drawn, 1)}


def document_latex(spec: Spec, problems: list, heading: str, key: bool, total: float, cover: bool = True) -> str:
    """The whole document: a cover page (name, ID, points per problem), then the problems.

    Problems flow from page to page (``spec.paper["page_break"] == "none"``) or each starts a
    new page (``"problem"``); a part's label, working space and box never split across pages.
    Each PDF of figures is opened once at the start, so its fonts are embedded once, not per page.
    """
    figure_files = sorted({p["figure"]["file"] for p in problems if p["figure"]})
    return render("latex", "exam/document.tex.j2", title=text(spec.title), course=text(spec.course), heading=text(heading),
                  key=key, problems=problems, total=points_text(total), conventions=inline_latex(CONVENTIONS),
                  instructions=INSTRUCTIONS,
                  page_break=spec.paper["page_break"] == "problem", cover=cover, figure_files=figure_files)


def space_asked(spec: Spec, k: int):
    """The working space asked for problem ``k`` (0-based): its own, else the spec's, else None (auto)."""
    own = spec.problems[k].working_space
    if own is not None:
        return own
    return None if spec.paper["working_space"] == "auto" else spec.paper["working_space"]


def write_exam(spec: Spec, versions: int, out_dir, pdf=True, progress=False, jobs: int | None = None) -> dict:
    """Exam versions with answer keys, and versions.csv mapping version to seeds (``progress``: a bar on stderr).

    Each document's PDF is built (latexmk, ``jobs`` at a time; default: the cores, at most 4)
    while the next version is drawn and written; the files do not depend on the order.
    """
    if versions < 1:
        raise ValueError(f"--versions: expected a positive integer; got {versions}")
    out = Path(out_dir)
    rows, messages, overfull, builds = [], [], [], []
    with Progress("exam", versions * (4 if pdf else 2), progress) as bar, \
            ThreadPoolExecutor(max_workers=jobs or min(4, os.cpu_count() or 1)) as pool:
        for v in range(1, versions + 1):
            label = f"version-{v}"
            instances = exam_instances(spec, v)
            vdir = out / label
            figures = figure_pages([i.figure for i in instances], vdir / "figures.pdf", vdir)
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
                if pdf:
                    builds.append((f"{label}/{name}", pool.submit(build_pdf, tex)))
                bar.step()
        for where, future in builds:  # in the order written; a LaTeX error is raised here
            built = future.result()
            messages.append(built.message)
            overfull += [f"{where}: {o}" for o in built.overfull]
            bar.step()
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["version", "problem", "id", "type", "seed"])
    w.writeheader()
    w.writerows(rows)
    atomic_write(out / "versions.csv", buf.getvalue())
    return {"out": out, "versions": versions, "pdf": pdf and all(m == "ok" for m in messages),
            "message": next((m for m in messages if m != "ok"), "ok"), "overfull": overfull}
