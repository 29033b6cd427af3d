"""``kinegrade notebooks assign``: a Jupyter workbook per student, its solution, and the key.

    DIR/students/<id>.ipynb     statement (Markdown, math, embedded figure), a parameters cell,
                                one marked answer cell per part; ikin_api.py beside them
    DIR/solutions/<id>.ipynb    answers and worked steps filled in, executed
    DIR/key/key.json            what the grader needs (mode 0600, never in students/)

A workbook is built from the student view of each instance only: its parameters cell
holds the given data, which never equals an asked part.
"""

from __future__ import annotations

import base64
import json
import os
import re
from importlib.resources import files
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from ..files import atomic_write, validate_ids
from ..problems.figures.mpl import render as render_figure
from ..problems.model import StudentView
from ..problems.spec import Spec, instances_for
from ..render.answers import python_literal, shape_words
from ..render.markdown import inline_markdown, markdown_text, steps_markdown
from ..templating import render

IMPORTS = "import numpy as np\nfrom scipy.linalg import expm, logm\nfrom ikin_api import IKinBody, IKinSpace"


def variable(problem: int, part: str) -> str:
    """The notebook variable of a part: p1_J_s, p2_theta, ..."""
    return f"p{problem + 1}_{re.sub(r'[^0-9A-Za-z_]', '_', part)}"


def parameter_code(k: int, given: dict) -> str:
    """The given data as Python assignments with frame-named variables (S, M, theta, T_sd, ...)."""
    lines = [f"# Given data for problem {k + 1} (radians; vectors are 1-D here, answers are columns)"]
    for name, value in given.items():
        if not re.fullmatch(r"[A-Za-z_]\w*", name):
            continue
        if isinstance(value, (str, bool)):
            lines.append(f"{name} = {value!r}")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            lines.append(f"{name} = {float(value)!r}")
        else:
            lines.append(f"{name} = {python_literal(value)}")
    return "\n".join(lines)


def ikin_api() -> bytes:
    """The ``ikin_api.py`` beside every workbook (IKinBody/IKinSpace with Modern Robotics' semantics)."""
    return files("kinegrade.templates").joinpath("notebooks", "ikin_api.py").read_bytes()


def _choices_md(slot) -> str:
    return "\n\n" + "\n".join(f"{c.number}. {inline_markdown(c.text)}" for c in slot.choices) if slot.choices else ""


def workbook(spec: Spec, student: str, views, keys=None):
    """A student's workbook from their student views; with ``keys`` (key views) the solution notebook."""
    solution = keys is not None
    nb = new_notebook()
    nb.metadata["kinegrade"] = {"assignment": spec.slug, "student": student, "solution": solution}
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells.append(new_markdown_cell(render("markdown", "notebooks/intro.md.j2", title=spec.title, student=student).strip()))
    nb.cells.append(new_code_cell(IMPORTS))
    for k, view in enumerate(views):
        if not isinstance(view, StudentView):
            raise TypeError("workbook takes StudentViews: a workbook is built from the student view only")
        md = new_markdown_cell(f"## Problem {k + 1}: {spec.problems[k].title} ({view.points:g} points)\n\n{markdown_text(view.statement)}")
        if view.figure is not None:
            md.attachments = {"figure.png": {"image/png": base64.b64encode(render_figure(view.figure, "png")).decode()}}
            md.source += "\n\n![figure](attachment:figure.png)"
        nb.cells.append(md)
        nb.cells.append(new_code_cell(parameter_code(k, view.given)))
        for slot in view.slots:
            var = variable(k, slot.name)
            if solution:
                part = keys[k].part(slot.name)
                value = part.answer if not part.kind.is_number else float(part.answer[0, 0])
                source = f"{var} = {python_literal(value)}"
            else:
                source = f"{var} = None  # your answer: {shape_words(slot)}"
            cell = new_code_cell(source)
            cell.metadata["kinegrade"] = {"problem": k, "part": slot.name, "variable": var}
            nb.cells.append(new_markdown_cell(f"**`{var}`** ({slot.points:g} pt): {inline_markdown(slot.prompt)}{_choices_md(slot)}"))
            nb.cells.append(cell)
        if solution:
            nb.cells.append(new_markdown_cell(f"### Worked solution\n\n{steps_markdown(keys[k].steps)}"))
    for k, cell in enumerate(nb.cells):  # nbformat draws random ids; ours are stable, so the output is reproducible
        cell.id = f"cell-{k}"
    nbformat.validate(nb)
    return nb


def student_notebook(spec: Spec, student: str, instances):
    """The workbook a student receives (from the student views of ``instances``)."""
    return workbook(spec, student, [i.student_view() for i in instances])


def solution_notebook(spec: Spec, student: str, instances):
    """The filled-in, worked solution of a student's workbook."""
    return workbook(spec, student, [i.student_view() for i in instances], [i.key_view() for i in instances])


def key_record(spec: Spec, students, instances_by_student) -> dict:
    """What the grader needs, per student: the instances and the variable of each part."""
    return {"assignment": spec.slug, "title": spec.title, "roster": list(students), "students": {
        sid: {"instances": [i.to_dict() for i in insts],
              "variables": [[variable(k, p.name), k, p.name] for k, i in enumerate(insts) for p in i.parts]}
        for sid, insts in instances_by_student.items()},
        "problems": [{"id": p.id, "type": p.type, "title": p.title, "points": p.points} for p in spec.problems]}


def assign(spec: Spec, roster, out_dir, execute_solutions=True) -> dict:
    """Write students/, solutions/ and key/ under ``out_dir``; return the paths."""
    out = Path(out_dir)
    students = validate_ids(list(roster))
    ikin = ikin_api()
    by_student = {}
    for sid in students:
        instances = instances_for(spec, sid)
        by_student[sid] = instances
        atomic_write(out / "students" / f"{sid}.ipynb", nbformat.writes(student_notebook(spec, sid, instances)))
        sol = solution_notebook(spec, sid, instances)
        if execute_solutions:
            sol = _execute_trusted(sol, ikin)
        atomic_write(out / "solutions" / f"{sid}.ipynb", nbformat.writes(sol))
    atomic_write(out / "students" / "ikin_api.py", ikin)
    atomic_write(out / "solutions" / "ikin_api.py", ikin)
    keydir = out / "key"
    keydir.mkdir(parents=True, exist_ok=True)
    os.chmod(keydir, 0o700)
    atomic_write(keydir / "key.json", json.dumps(key_record(spec, students, by_student), sort_keys=True, allow_nan=False) + "\n",
                 mode=0o600)
    atomic_write(keydir / "ikin_api.py", ikin, mode=0o600)
    return {"students": out / "students", "solutions": out / "solutions", "key": keydir}


def _execute_trusted(nb, ikin: bytes):
    """Run a solution notebook (our own code) with nbclient in a scratch folder."""
    import tempfile

    from nbclient import NotebookClient

    with tempfile.TemporaryDirectory() as tmp:
        Path(tmp, "ikin_api.py").write_bytes(ikin)
        NotebookClient(nb, timeout=120, kernel_name="python3", record_timing=False,
                       resources={"metadata": {"path": tmp}}).execute()
    return nb

