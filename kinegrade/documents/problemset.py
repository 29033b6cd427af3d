"""Problem sets for instructors: instances as JSON, figures, and a Markdown problem set with answers and steps."""

from __future__ import annotations

import json
from pathlib import Path

from ..files import atomic_write
from ..render.figures.svg import render_svg
from ..render.figures.mpl import render as render_figure
from ..problems.instance import Instance
from ..problems.model import Kind
from ..render.answers import answer_latex, typed
from ..render.markdown import inline_markdown, markdown_text, steps_markdown
from ..render.sheet import CONVENTIONS, problem_sheet
from ..templating import render


def _answer(p) -> str:
    if p.kind == Kind.CHOICE:
        return f"{int(p.answer[0, 0])} ({p.choice(p.answer[0, 0]).text})"
    return f"$${answer_latex(p)}$$ (typed `{typed(p.answer, 6)}`)" if p.answer.size > 1 else f"${answer_latex(p)}$"


def instance_markdown(inst: Instance, number: int, figure: str | None, answers=True, policy=None,
                      conventions_stated: bool = False) -> str:
    """One problem as Markdown: statement, figure, parts (with their numbered choices), and the key (with what the
    course's grading ``policy`` sets, if given)."""
    sheet = problem_sheet(inst.key_view(), number, policy=policy, conventions_stated=conventions_stated)
    parts = [{"label": f"${p.symbol}$", "points": p.points, "prompt": inline_markdown(p.prompt), "choices": p.choices,
              "answer": _answer(p.answer) + (f" (graded {p.graded})" if p.graded else "")} for p in sheet.parts]
    return render("markdown", "problemset/problem.md.j2", number=number, title=sheet.title, type=sheet.type, seed=sheet.seed,
                  points=f"{sheet.points} point{'' if sheet.points == '1' else 's'}", figure=figure,
                  figure_alt=sheet.figure_alt, statement=markdown_text(sheet.statement), parts=parts, answers=answers,
                  steps=steps_markdown(sheet.steps), credit=sheet.credit)


def write_figures(inst: Instance, out_dir: Path, stem: str):
    """``stem``.svg and ``stem``.png for an instance with a figure; returns the PNG path (or None)."""
    if inst.figure is None:
        return None
    atomic_write(out_dir / f"{stem}.svg", render_svg(inst.figure))
    atomic_write(out_dir / f"{stem}.png", render_figure(inst.figure, "png"))
    return out_dir / f"{stem}.png"


def write_problem_set(instances, out_dir, title="Problem set") -> Path:
    """OUT/instances/*.json, OUT/all.json, OUT/figures/*.svg|png and OUT/problem-set.md; returns the Markdown path."""
    out = Path(out_dir)
    records = []
    body = [f"# {title}", "", inline_markdown(CONVENTIONS), ""]
    for k, inst in enumerate(instances, 1):
        stem = f"{k:02d}-{inst.type}"
        atomic_write(out / "instances" / f"{stem}.json", inst.to_json() + "\n")
        records.append(inst.to_dict())
        png = write_figures(inst, out / "figures", stem)
        body.append(instance_markdown(inst, k, f"figures/{stem}.png" if png else None, conventions_stated=True))
    atomic_write(out / "all.json", json.dumps(records, sort_keys=True, ensure_ascii=False, indent=1, allow_nan=False) + "\n")
    md = out / "problem-set.md"
    atomic_write(md, "\n".join(body))
    return md
