"""Instructor answer keys with worked steps: standalone HTML (MathML, no network), Markdown and LaTeX.

    kinegrade key SPEC [--roster ROSTER.csv] --out DIR
        DIR/<id>.html, <id>.md, <id>.tex per student (or one sample variant); DIR/index.html
"""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path

from markupsafe import Markup

from ..files import atomic_write, read_json
from ..progress import Progress
from ..render.figures.svg import render_svg
from ..problems.spec import Spec, instances_for
from ..render.answers import answer_latex
from ..render.html import escape, inline_html, markdown_html, mathml, steps_html
from ..render.markdown import inline_markdown
from ..render.sheet import CONVENTIONS, problem_sheet
from ..templating import render
from .exam import document_latex, figure_sources, key_problem
from .problemset import instance_markdown

SAMPLE = "sample-student"
MANIFEST = ".kinegrade-keys.json"


def _css() -> Markup:
    return Markup(files("kinegrade.templates").joinpath("keys", "key.css").read_text(encoding="utf-8"))


def key_html(spec: Spec, student: str, instances) -> str:
    """One student's key as a standalone HTML page (math as MathML)."""
    problems = []
    for k, (inst, p) in enumerate(zip(instances, spec.problems), 1):
        sheet = problem_sheet(inst.key_view(), k, p.title, p.grading, conventions_stated=True)
        parts = [{"label": Markup(mathml(part.symbol)), "points": part.points, "prompt": Markup(inline_html(part.prompt, mathml)),
                  "choices": part.choices, "answer": Markup(mathml(f"{part.symbol} = {answer_latex(part.answer)}")),
                  "graded": f"graded {part.graded}" if part.graded else ""}
                 for part in sheet.parts]
        svg = render_svg(sheet.figure) if sheet.figure is not None else None
        if svg:  # the inline picture is an image to a screen reader, named by what it shows
            svg = svg.replace("<svg ", f'<svg role="img" aria-label="{escape(sheet.figure_alt)}" ', 1)
        problems.append({"number": k, "title": sheet.title, "points": sheet.points, "type": sheet.type, "seed": sheet.seed,
                         "statement": Markup(markdown_html(sheet.statement, mathml)), "figure": Markup(svg) if svg else None,
                         "parts": parts, "steps": Markup(steps_html(sheet.steps, mathml)), "credit": sheet.credit})
    return render("html", "keys/key.html.j2", title=spec.title, student=student, css=_css(), problems=problems,
                  conventions=Markup(inline_html(CONVENTIONS, mathml)))


def key_markdown(spec: Spec, student: str, instances) -> str:
    head = f"# {spec.title}: key for {student}\n\n{inline_markdown(CONVENTIONS)}\n\n"
    return head + "\n".join(instance_markdown(i, k, None, policy=p.grading, conventions_stated=True)
                             for k, (i, p) in enumerate(zip(instances, spec.problems), 1))


def key_latex(spec: Spec, student: str, instances) -> str:
    figures = figure_sources([i.student_view().figure for i in instances])
    problems = [key_problem(i.key_view(), k, p.title, figures.get(k), p.grading) for k, (i, p) in enumerate(zip(instances, spec.problems), 1)]
    return document_latex(spec, problems, f"Answer key for {student}", True, sum(i.points for i in instances))


def write_keys(spec: Spec, students, out_dir, progress=False) -> dict:
    """One key per student (or variant) as HTML, Markdown and LaTeX, and an index page.

    Keys that an earlier run wrote into ``out_dir`` (listed in its ``.kinegrade-keys.json``)
    for students no longer listed are removed, so the folder and its index always agree;
    no other file is touched.
    """
    out = Path(out_dir)
    students = list(students)
    manifest = out / MANIFEST
    before = set(read_json("--out", manifest)) if manifest.is_file() else set()
    written = []
    with Progress("key", len(students), progress) as bar:
        for sid in students:
            instances = instances_for(spec, sid)
            for suffix, text in (("html", key_html(spec, sid, instances)), ("md", key_markdown(spec, sid, instances)),
                                 ("tex", key_latex(spec, sid, instances))):
                atomic_write(out / f"{sid}.{suffix}", text)
                written.append(f"{sid}.{suffix}")
            bar.step()
    stale = sorted(before - set(written) - {"index.html"})
    for name in stale:
        if "/" not in name and (out / name).is_file():
            (out / name).unlink()
    atomic_write(out / "index.html", render("html", "keys/index.html.j2", title=spec.title, css=_css(), students=students))
    atomic_write(manifest, json.dumps(written, indent=0) + "\n")
    return {"out": out, "keys": len(students), "removed": stale}
