"""The one Jupyter workbook builder: problem sheets as notebook cells (nbformat 4, as plain dicts).

``notebooks assign`` (a workbook per student, and its worked solution) and the PrairieLearn
workspace (a workbook per variant) both lay their problems out here:

- an introduction (Markdown) and one imports cell;
- per problem: its heading, statement and figure (embedded as an attachment, or a pointer to
  the page that shows it), a cell tagged ``parameters`` with the given data, then per part its
  prompt and an answer cell ``p1_J_s = None  # your answer: a 6×4 matrix`` (the key's values in a
  solution) marked with the problem, part and variable it answers;
- in a solution, the worked steps; with ``self_check``, a last cell the student runs that says
  whether each answer is set and has its part's form (knowing no answer); for an online form,
  a last cell that prints what to type into each box.

Cells carry stable ids (``cell-<k>``), so the same sheets give the same bytes. numpy only (the
PrairieLearn runtime ships this module): callers validate with nbformat where they have it.
"""

from __future__ import annotations

import json
import re

from ..problems.model import Kind
from .answers import parameter_code, python_literal
from .markdown import inline_markdown, markdown_text, steps_markdown
from .plain import plain_text

IMPORTS = "import numpy as np\nfrom scipy.linalg import expm, logm\nfrom ikin_api import IKinBody, IKinSpace"
KERNELSPEC = {"name": "python3", "display_name": "Python 3", "language": "python"}

PRINT_HELPER = '''def what_to_type(x, whole=False):
    """What to type into the question's box for the answer x: a whole number (a count, a choice's number),
    a number, a column for a vector, rows for a matrix."""
    if x is None:
        return "(not answered yet)"
    a = np.asarray(x, dtype=float)
    if a.ndim == 0 or a.size == 1:
        v = float(a.ravel()[0])
        return str(int(round(v))) if whole else repr(v)
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    return str(a.tolist())

'''


SELF_CHECK = '''def check_answers():
    """Says, for each answer variable, whether it is set and has the form its part asks (shape, a whole number, a
    choice's number, finite entries). It knows no answer and grades nothing: it only points out what to fix."""
    said, fix = [], 0
    for name, kind, rows, cols, choices in ANSWER_FORMS:
        value = globals().get(name)
        if value is None:
            said.append(f"{name}: not set yet"); fix += 1; continue
        if kind == "set" and (isinstance(value, str) and value.strip().lower() == "none" or np.size(value) == 0):
            said.append(f"{name}: ok (no solution)"); continue
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            said.append(f"{name}: not numbers ({type(value).__name__}); give {'a number' if rows == 0 else 'a numpy array'}"); fix += 1; continue
        if not np.isfinite(a).all():
            said.append(f"{name}: has NaN or infinite entries"); fix += 1; continue
        if rows == 0:
            if a.size != 1:
                said.append(f"{name}: give one number; got shape {a.shape}"); fix += 1; continue
            x = float(a.ravel()[0])
            if kind == "count" and (x < 0 or x != int(x)):
                said.append(f"{name}: a count is a whole number >= 0; got {x:g}"); fix += 1; continue
            if kind == "choice" and x not in choices:
                said.append(f"{name}: give the number of your choice, one of {choices}; got {x:g}"); fix += 1; continue
            said.append(f"{name}: ok"); continue
        shape = a.shape if a.ndim == 2 else ((a.size, 1) if a.ndim == 1 else a.shape)
        if kind == "set":
            ok = len(shape) == 2 and shape[0] == rows
            want = f"{rows} rows, one column per solution"
        else:
            ok = tuple(shape) == (rows, cols)
            want = f"{rows}x{cols}"
        if not ok:
            flipped = len(shape) == 2 and (shape[1] == rows if kind == "set" else tuple(shape) == (cols, rows))
            said.append(f"{name}: expected {want}; got {'x'.join(map(str, shape))}" + (" (transposed?)" if flipped else "")); fix += 1; continue
        said.append(f"{name}: ok ({'x'.join(map(str, shape))})")
    said.append("Every answer has the form its part asks." if not fix else f"{fix} answer(s) to fix before you hand in.")
    import sys
    sys.stdout.write("\\n".join(said) + "\\n")  # one write: one output, the same bytes every run


'''


def self_check_source(sheets) -> str:
    """The workbook's last cell: :data:`SELF_CHECK` with each answer's form (its variable, kind, rows, columns, choices).

    Examples
    --------
    >>> from kinegrade.problems import generate
    >>> from kinegrade.render.sheet import problem_sheet
    >>> src = self_check_source([problem_sheet(generate("ik-planar-2r", 1).student_view(), 1)])
    >>> "('p1_count', 'count', 0, 0, [])" in src and "('p1_solutions', 'set', 2, 0, [])" in src
    True
    """
    forms = []
    for sheet in sheets:
        for part in sheet.parts:
            slot = part.slot
            kind = {Kind.JOINT_ANGLE_SET: "set", Kind.COUNT: "count", Kind.CHOICE: "choice", Kind.SCALAR: "scalar"}.get(slot.kind, "matrix")
            rows, cols = (0, 0) if slot.kind.is_number else (slot.rows, slot.columns or 0)
            forms.append(repr((variable(sheet.number - 1, part.name), kind, rows, cols, [int(c.number) for c in slot.choices])))
    return SELF_CHECK + "ANSWER_FORMS = [\n    " + ",\n    ".join(forms) + ",\n]\ncheck_answers()"


def variable(problem: int, part: str) -> str:
    """The workbook variable of a part of problem ``problem`` (0-based): ``p1_J_s``, ``p2_theta``.

    Examples
    --------
    >>> variable(0, "J_s"), variable(2, "V_b'")
    ('p1_J_s', 'p3_V_b_')
    """
    return f"p{problem + 1}_{re.sub(r'[^0-9A-Za-z_]', '_', part)}"


def _markdown(source: str, attachments=None) -> dict:
    cell = {"cell_type": "markdown", "metadata": {}, "source": source}
    if attachments:
        cell["attachments"] = attachments
    return cell


def _code(source: str, metadata=None) -> dict:
    return {"cell_type": "code", "metadata": metadata or {}, "execution_count": None, "source": source, "outputs": []}


def _choices(part) -> str:
    return "\n\n" + "\n".join(f"{c.number}. {inline_markdown(c.text)}" for c in part.choices) if part.choices else ""


def _label(part) -> str:
    """The box's own label, as the question shows its prompt: "(a) θ¹:"."""
    label = plain_text(part.prompt)
    return label if label.endswith(("?", ":")) else label + ":"


def _answer_source(var: str, part) -> str:
    if part.answer is None:
        words = part.shape_words
        if part.slot.kind == Kind.JOINT_ANGLE_SET:  # "none" on paper; in Python, None is an answer not given
            words = words.replace("(none if there are none)", f"(np.zeros(({part.slot.rows}, 0)) if there are none)")
        return f"{var} = None  # your answer: {words}"
    value = part.answer.answer if not part.answer.kind.is_number else float(part.answer.answer[0, 0])
    return f"{var} = {python_literal(value)}"


def workbook(sheets, *, intro: str, metadata=None, figure_png=None, figure_note: str = "", what_to_type: bool = False,
             self_check: bool = False) -> dict:
    """A workbook (an nbformat 4 notebook, as a dict) of ``sheets``, problem sheets numbered from 1.

    Parameters
    ----------
    sheets : list of ProblemSheet
        From student views (answer cells to fill), or from key views (the solution: answers and steps).
    intro : str
        The first cell (Markdown).
    metadata : dict, optional
        Notebook metadata besides the kernel spec (the assignment, the student, a fingerprint).
    figure_png : callable, optional
        A figure → its PNG as base64, embedded in the problem's cell; without it ``figure_note``
        says where the figure is.
    what_to_type : bool
        End with a cell that prints what to type into each box of an online form.

    Examples
    --------
    >>> from kinegrade.problems import generate
    >>> from kinegrade.render.sheet import problem_sheet
    >>> nb = workbook([problem_sheet(generate("poe-fk", 1).student_view(), 1)], intro="# FK")
    >>> [c["cell_type"] for c in nb["cells"]][:4], nb["cells"][3]["metadata"]
    (['markdown', 'code', 'markdown', 'code'], {'tags': ['parameters']})
    """
    cells = [_markdown(intro.strip()), _code(IMPORTS)]
    for sheet in sheets:
        k = sheet.number - 1
        head = f"## Problem {sheet.number}: {sheet.title} ({sheet.points} points)\n\n{markdown_text(sheet.statement)}"
        attachments = None
        if sheet.figure is not None and figure_png is not None:
            attachments = {"figure.png": {"image/png": figure_png(sheet.figure)}}
            alt = sheet.figure_alt.replace("[", "(").replace("]", ")")  # what the figure shows, as its alt text
            head += f"\n\n![{alt}](attachment:figure.png)"
        elif sheet.figure is not None and figure_note:
            head += f"\n\n{figure_note}"
        cells += [_markdown(head, attachments), _code(parameter_code(k, sheet.given), {"tags": ["parameters"]})]
        for part in sheet.parts:
            var = variable(k, part.name)
            cells.append(_markdown(f"**`{var}`** ({part.points} pt): {inline_markdown(part.prompt)}{_choices(part)}"))
            cells.append(_code(_answer_source(var, part), {"kinegrade": {"problem": k, "part": part.name, "variable": var}}))
        if sheet.keyed:
            cells.append(_markdown(f"### Worked solution\n\n{steps_markdown(sheet.steps)}"))
    if self_check:
        cells += [_markdown("## Before you hand in\n\nRun the cell below: it says, for each answer variable, whether it is "
                            "set and has the form its part asks. It knows no answer and grades nothing."),
                  _code(self_check_source(sheets), {"tags": ["self-check"]})]
    if what_to_type:
        prints = "".join(f"print({json.dumps(_label(p), ensure_ascii=False)}, what_to_type({variable(s.number - 1, p.name)}"
                         f"{', whole=True' if p.slot.kind in (Kind.COUNT, Kind.CHOICE) else ''}))\n"
                         for s in sheets for p in s.parts)
        cells += [_markdown("What to type into each box of the question:"), _code(PRINT_HELPER + prints.rstrip("\n"))]
    for k, cell in enumerate(cells):
        cell["id"] = f"cell-{k}"
    return {"nbformat": 4, "nbformat_minor": 5, "metadata": dict(metadata or {}) | {"kernelspec": dict(KERNELSPEC)},
            "cells": cells}
