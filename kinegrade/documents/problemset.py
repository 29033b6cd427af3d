"""Problem sets for instructors: instances as JSON, figures, and a Markdown problem set with answers and steps."""

from __future__ import annotations

import json
from pathlib import Path

from ..files import atomic_write
from ..problems.figures import render_svg
from ..problems.figures.mpl import render as render_figure
from ..problems.instance import Instance
from ..problems.model import Kind
from ..render.answers import answer_latex, symbol, typed
from ..render.markdown import inline_markdown, markdown_text, steps_markdown
from ..templating import render

CONVENTIONS = "Conventions: twists and screws are $[\\omega; v]$; vectors are columns; angles in radians."


def _points(x: float) -> str:
    return f"{x:g} point{'' if x == 1 else 's'}"


def instance_markdown(inst: Instance, number: int, figure: str | None, answers=True) -> str:
    """One problem as Markdown: statement, figure, parts (with their numbered choices), and the key."""
    view = inst.key_view()
    parts = []
    for slot in view.student.slots:
        p = view.part(slot.name)
        if p.kind == Kind.CHOICE:
            shown = f"{int(p.answer[0, 0])} ({p.choice(p.answer[0, 0]).text})"
        else:
            a = p.answer
            shown = f"$${answer_latex(p)}$$ (typed `{typed(a, 6)}`)" if a.size > 1 else f"${answer_latex(p)}$"
        parts.append({"label": f"${symbol(slot.name)}$", "points": f"{slot.points:g}", "prompt": inline_markdown(slot.prompt),
                      "choices": slot.choices, "answer": shown})
    return render("markdown", "problemset/problem.md.j2", number=number, title=inst.title, type=inst.type, seed=inst.seed,
                  points=_points(inst.points), figure=figure, figure_alt=f"figure of problem {number}",
                  statement=markdown_text(inst.statement), parts=parts, answers=answers, steps=steps_markdown(inst.steps))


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
    body = [f"# {title}", "", CONVENTIONS, ""]
    for k, inst in enumerate(instances, 1):
        stem = f"{k:02d}-{inst.type}"
        atomic_write(out / "instances" / f"{stem}.json", inst.to_json() + "\n")
        records.append(inst.to_dict())
        png = write_figures(inst, out / "figures", stem)
        body.append(instance_markdown(inst, k, f"figures/{stem}.png" if png else None))
    atomic_write(out / "all.json", json.dumps(records, sort_keys=True, ensure_ascii=False, indent=1, allow_nan=False) + "\n")
    md = out / "problem-set.md"
    atomic_write(md, "\n".join(body))
    return md
