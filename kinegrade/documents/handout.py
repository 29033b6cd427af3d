"""Student handouts: each student's variants with room to work, and no answer (PDF and Markdown).

    kinegrade handout SPEC [--roster ROSTER.csv] --out DIR
        DIR/<student>.pdf, <student>.tex, <student>.md, DIR/figures/ (the Markdown's SVGs; the PDF draws
        its figures itself); one sample variant without a roster

Built from :class:`~kinegrade.problems.instance.StudentView` objects only: statements, figures,
given data and answer space. The sample variant is the one ``kinegrade key`` writes without a
roster, so a handout and its key match.
"""

from __future__ import annotations

from pathlib import Path

from ..files import atomic_write
from ..progress import Progress
from ..render.figures.svg import render_svg
from ..problems.instance import StudentView
from ..problems.spec import Spec, instances_for
from ..render.markdown import inline_markdown, markdown_text
from ..render.sheet import CONVENTIONS, problem_sheet
from ..templating import render
from .exam import document_latex, exam_problem, figure_sources, space_asked
from .keys import SAMPLE
from .pdf import build_pdfs


def handout_markdown(spec: Spec, student: str, views, figures: dict) -> str:
    """One student's handout as Markdown: per problem its statement, figure and parts (what to give, points)."""
    if not all(isinstance(v, StudentView) for v in views):
        raise TypeError("handout_markdown takes StudentViews: a handout is built from the student view only")
    problems = []
    for k, (view, p) in enumerate(zip(views, spec.problems), 1):
        sheet = problem_sheet(view, k, p.title, conventions_stated=True)
        parts = [{"prompt": inline_markdown(s.prompt), "points": s.points, "shape": s.shape_words, "choices": s.choices}
                 for s in sheet.parts]
        problems.append({"number": k, "title": sheet.title, "points": sheet.points, "statement": markdown_text(sheet.statement),
                         "figure": figures.get(k), "figure_alt": sheet.figure_alt, "parts": parts})
    return render("markdown", "handout/handout.md.j2", title=spec.title, course=spec.course, student=student, problems=problems,
                  conventions=inline_markdown(CONVENTIONS))


def write_handouts(spec: Spec, students, out_dir, pdf: bool = True, jobs: int | None = None, progress=False) -> dict:
    """Each student's handout (or the sample variant's) as Markdown, LaTeX and PDF (``progress``: a bar on stderr)."""
    out = Path(out_dir)
    students = list(students)
    texs = []
    messages = []
    with Progress("handout", len(students) * (2 if pdf else 1), progress) as bar:
        for sid in students:
            views = [i.student_view() for i in instances_for(spec, sid)]
            images = {}
            for k, view in enumerate(views, 1):  # SVG for the Markdown (the PDF draws its own, in TikZ)
                if view.figure is not None:
                    images[k] = f"figures/{sid}-{k}.svg"
                    atomic_write(out / images[k], render_svg(view.figure))
            pdfs = figure_sources([v.figure for v in views])
            atomic_write(out / f"{sid}.md", handout_markdown(spec, sid, views, images))
            problems = [exam_problem(v, k, p.title, pdfs.get(k), space_asked(spec, k - 1), p.grading)
                        for k, (v, p) in enumerate(zip(views, spec.problems), 1)]
            tex = out / f"{sid}.tex"
            atomic_write(tex, document_latex(spec, problems, f"Handout for {sid}", False, sum(v.points for v in views), cover=False))
            texs.append(tex)
            bar.step()
        if pdf:
            messages = [r.message for r in build_pdfs(texs, jobs, on_done=bar.step)]
    built = pdf and bool(messages) and all(m == "ok" for m in messages)
    return {"out": out, "handouts": len(students), "pdf": built, "message": next((m for m in messages if m != "ok"), "ok")}


__all__ = ["SAMPLE", "handout_markdown", "write_handouts"]
