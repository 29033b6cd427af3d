"""Writing problem sets: instances as JSON, figures, and a Markdown problem set with answers."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from .problems.figures import render_instance
from .problems.model import Instance
from .reference.steps import latex_matrix
from .solve import format_prairielearn


def atomic_write(path: Path, data, mode: int = 0o644) -> None:
    """Write bytes or text to ``path`` via a temporary file and a rename (so a reader never sees half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    binary = isinstance(data, bytes)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def instance_markdown(inst: Instance, number: int, figure: str | None, answers=True) -> str:
    lines = [f"## Problem {number}: {inst.title}", ""]
    total = sum(p.points for p in inst.parts)
    lines += [f"*Type `{inst.type}`, seed {inst.seed}, {total:g} point{'' if total == 1 else 's'}.*", ""]
    if figure:
        lines += [f"![{inst.title}]({figure})", ""]
    lines += [inst.statement, ""]
    for p in inst.parts:
        lines.append(f"- **{p.name}** ({p.points:g} pt): {p.prompt}")
    lines.append("")
    if answers:
        lines += ["### Answer", ""]
        for p in inst.parts:
            value = p.answer
            if p.kind == "choice":
                shown = p.choices[int(value[0, 0])] if p.choices else format_prairielearn(value)
                lines.append(f"- **{p.name}** = {int(value[0, 0])} ({shown})")
            else:
                lines.append(f"- **{p.name}** = $${latex_matrix(value if value.size > 1 else value[0, 0])}$$ "
                             f"(typed `{format_prairielearn(value, 6)}`)")
        lines += ["", "### Worked solution", ""]
        for s in inst.steps:
            lines.append(f"1. {s.title}: $${s.latex}$$")
        lines.append("")
    return "\n".join(lines)


def write_problem_set(instances, out_dir, title="Problem set") -> Path:
    """OUT/instances/*.json, OUT/all.json, OUT/figures/*.svg|png and OUT/problem-set.md.

    Returns the path of the Markdown file.
    """
    out = Path(out_dir)
    records = []
    body = [f"# {title}", "", "Conventions: twists and screws are $[\\omega; v]$; vectors are columns; angles in radians.", ""]
    for k, inst in enumerate(instances, 1):
        stem = f"{k:02d}-{inst.type}"
        atomic_write(out / "instances" / f"{stem}.json", inst.to_json() + "\n")
        records.append(inst.to_dict())
        figure = None
        svg = render_instance(inst, "svg")
        if svg is not None:
            atomic_write(out / "figures" / f"{stem}.svg", svg)
            atomic_write(out / "figures" / f"{stem}.png", render_instance(inst, "png"))
            figure = f"figures/{stem}.png"
        body.append(instance_markdown(inst, k, figure))
    atomic_write(out / "all.json", json.dumps(records, sort_keys=True, ensure_ascii=False, indent=1, allow_nan=False) + "\n")
    md = out / "problem-set.md"
    atomic_write(md, "\n".join(body))
    return md
