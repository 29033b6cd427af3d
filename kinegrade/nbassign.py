"""``kinegrade notebooks assign``: a Jupyter workbook per student, its solution, and the key.

    DIR/students/<id>.ipynb     statement (Markdown, math, embedded figure), a parameters cell,
                                one marked answer cell per part; ikin_api.py beside them
    DIR/solutions/<id>.ipynb    answers and worked steps filled in, executed
    DIR/key/key.json            what the grader needs (mode 0600, never in students/)
"""

from __future__ import annotations

import base64
import csv
import json
import os
import re
from importlib.resources import files
from pathlib import Path

import nbformat
import numpy as np
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from .problems.figures import render_instance
from .problems.spec import Spec, instances_for
from .problemset import atomic_write

STUDENT_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}\Z")
IMPORTS = "import numpy as np\nfrom scipy.linalg import expm, logm\nfrom ikin_api import IKinBody, IKinSpace"


def read_roster(path) -> list:
    """Student ids from a CSV with a ``student`` column, validated as safe file names."""
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None or "student" not in reader.fieldnames:
                raise ValueError(f"--roster: {str(path)!r} needs a 'student' column; got columns {reader.fieldnames}")
            ids = [(row.get("student") or "").strip() for row in reader]
    except FileNotFoundError:
        raise ValueError(f"--roster: no such file {str(path)!r}") from None
    return validate_ids(ids)


def validate_ids(ids) -> list:
    seen = set()
    for k, sid in enumerate(ids, 2):
        if not STUDENT_ID.match(sid):
            raise ValueError(f"--roster: line {k}: student id {sid!r} is not a safe file name "
                             "(letters, digits, '.', '_' and '-', at most 64, not starting with '.' or '-')")
        if sid in seen:
            raise ValueError(f"--roster: line {k}: student id {sid!r} appears twice")
        seen.add(sid)
    if not ids:
        raise ValueError("--roster: no students")
    return list(ids)


def variable(problem: int, part: str) -> str:
    """The notebook variable of a part: p1_J_s, p2_theta, ..."""
    return f"p{problem + 1}_{re.sub(r'[^0-9A-Za-z_]', '_', part)}"


def _literal(value) -> str:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return repr(float(arr))
    return "np.array(" + json.dumps(np.round(arr, 12).tolist()) + ")"


def parameter_code(k: int, params: dict) -> str:
    """Assignments of the given data, with frame-named variables (S, M, theta, T_sd, ...)."""
    lines = [f"# Given data for problem {k + 1} (radians; vectors are 1-D here, answers are columns)"]

    def emit(name, value):
        if isinstance(value, str):
            lines.append(f"{name} = {value!r}")
        elif isinstance(value, bool):
            lines.append(f"{name} = {value}")
        else:
            try:
                lines.append(f"{name} = {_literal(value)}")
            except (TypeError, ValueError):
                return

    rename = {"T_target": "T_sd"}
    for key, value in params.items():
        if key == "robot" and isinstance(value, dict):
            for rk, rv in value.items():
                if rk in ("name",):
                    continue
                emit(rk if rk != "joints" else "joints", rv)
        elif re.fullmatch(r"[A-Za-z_]\w*", key):
            emit(rename.get(key, key), value)
    return "\n".join(lines)


def _shape_text(part) -> str:
    n, m = part.answer.shape
    if part.kind in ("scalar", "choice"):
        return "a number"
    if part.kind == "joint-angle-set":
        return f"a numpy array with {n} rows, one column per solution"
    return f"a {n}×1 numpy column" if m == 1 else f"a {n}×{m} numpy array"


def student_notebook(spec: Spec, student: str, instances, solution=False):
    nb = new_notebook()
    nb.metadata["kinegrade"] = {"assignment": spec.slug, "student": student, "solution": bool(solution)}
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    intro = (f"# {spec.title}\n\nStudent: `{student}`. Fill in every answer cell below (keep the variable names). "
             "Answers are numpy arrays; vectors are columns of shape (n, 1), e.g. `np.array([[1], [2], [3]])`. "
             "Twists and screws are $[\\omega; v]$. `IKinBody` and `IKinSpace` are imported from `ikin_api.py`.")
    nb.cells.append(new_markdown_cell(intro))
    nb.cells.append(new_code_cell(IMPORTS))
    for k, inst in enumerate(instances):
        points = sum(p.points for p in inst.parts)
        md = new_markdown_cell(f"## Problem {k + 1}: {spec.problems[k].title} ({points:g} points)\n\n{inst.statement}")
        png = render_instance(inst, "png")
        if png is not None:
            md.attachments = {"figure.png": {"image/png": base64.b64encode(png).decode()}}
            md.source += "\n\n![figure](attachment:figure.png)"
        nb.cells.append(md)
        nb.cells.append(new_code_cell(parameter_code(k, inst.params)))
        for p in inst.parts:
            var = variable(k, p.name)
            if solution:
                value = p.answer if p.kind not in ("scalar", "choice") else float(p.answer[0, 0])
                source = f"{var} = {_literal(value)}"
            else:
                source = f"{var} = None  # your answer: {_shape_text(p)} ({p.prompt})"
            cell = new_code_cell(source)
            cell.metadata["kinegrade"] = {"problem": k, "part": p.name, "variable": var}
            nb.cells.append(new_markdown_cell(f"**{p.name}** ({p.points:g} pt): {p.prompt}"))
            nb.cells.append(cell)
        if solution:
            steps = "\n".join(f"1. {s.title}: $${s.latex}$$" for s in inst.steps)
            nb.cells.append(new_markdown_cell(f"### Worked solution\n\n{steps}"))
    for k, cell in enumerate(nb.cells):  # nbformat draws random ids; ours are stable, so the output is reproducible
        cell.id = f"cell-{k}"
    nbformat.validate(nb)
    return nb


def assign(spec: Spec, roster, out_dir, execute_solutions=True) -> dict:
    """Write students/, solutions/ and key/ under ``out_dir``; return the paths."""
    out = Path(out_dir)
    students = validate_ids(list(roster))
    ikin = files("kinegrade.templates").joinpath("notebooks", "ikin_api.py").read_bytes()
    key = {"assignment": spec.slug, "title": spec.title, "roster": students, "students": {},
           "problems": [{"id": p.id, "type": p.type, "title": p.title, "points": p.points} for p in spec.problems]}
    for sid in students:
        instances = instances_for(spec, sid)
        atomic_write(out / "students" / f"{sid}.ipynb", nbformat.writes(student_notebook(spec, sid, instances)))
        sol = student_notebook(spec, sid, instances, solution=True)
        if execute_solutions:
            sol = _execute_trusted(sol, ikin)
        atomic_write(out / "solutions" / f"{sid}.ipynb", nbformat.writes(sol))
        key["students"][sid] = {
            "instances": [i.to_dict() for i in instances],
            "variables": [[variable(k, p.name), k, p.name] for k, i in enumerate(instances) for p in i.parts],
        }
    atomic_write(out / "students" / "ikin_api.py", ikin)
    atomic_write(out / "solutions" / "ikin_api.py", ikin)
    keydir = out / "key"
    keydir.mkdir(parents=True, exist_ok=True)
    os.chmod(keydir, 0o700)
    atomic_write(keydir / "key.json", json.dumps(key, sort_keys=True, allow_nan=False) + "\n", mode=0o600)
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
