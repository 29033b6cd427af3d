"""PrairieLearn Jupyter workspaces: the files each variant's JupyterLab opens with.

A workspace question (``kinegrade export prairielearn SPEC --workspace``, or ``workspace = true``
on a problem) opens a JupyterLab beside the question. Its home holds ``Workbook.ipynb``, built
here from the variant's student view (statement, the given data as a parameters cell, one answer
cell per part, a cell that prints what to type into each box), and ``ikin_api.py`` (IKinBody and
IKinSpace). ``server.py`` sets them as ``data["params"]["_workspace_files"]`` (PrairieLearn's
dynamic workspace files, which take precedence over ``workspace/`` and ``workspaceTemplates/``).
The inputs are graded by the question's ``grade()`` as in every question; the workbook is saved
with each submission (``gradedFiles``) for review.

numpy only: this module ships in the PrairieLearn runtime.
"""

from __future__ import annotations

import json

from ..problems.instance import StudentView
from ..problems.model import Kind
from ..render.answers import parameter_code, shape_words
from ..render.markdown import inline_markdown, markdown_text

WORKBOOK = "Workbook.ipynb"
IKIN_API = "ikin_api.py"
#: Where ``ikin_api.py`` lives in the course (exported with the runtime, under serverFilesCourse/).
IKIN_API_COURSE_FILE = "kinegrade_pl/templates/notebooks/ikin_api.py"
#: PrairieLearn's maintained JupyterLab image with Python (its labels: home /home/jovyan, port 8080).
WORKSPACE_OPTIONS = {"image": "prairielearn/workspace-jupyterlab-python", "port": 8080, "home": "/home/jovyan",
                     "gradedFiles": [WORKBOOK]}
#: The workspace files of one variant stay well under this many bytes (they are stored in the variant's params).
MAX_BYTES = 200_000

HOW_TO = ("Work in this notebook, then type your answers into the boxes of the question beside it: the boxes are "
          "what is graded. Run the cells from the top (the first defines the given data); `ikin_api.py` next to this "
          "notebook has `IKinBody` and `IKinSpace` (Modern Robotics' conventions: screws $[\\omega; v]$ as columns, "
          "radians). The last cell prints what to type into each box. This notebook is saved with each submission, "
          "for your instructor to see.")

PRINT_HELPER = '''def what_to_type(x):
    """What to type into the question's box for the answer x: a column for a vector, rows for a matrix."""
    if x is None:
        return "(not answered yet)"
    a = np.asarray(x, dtype=float)
    if a.ndim == 0 or a.size == 1:
        return repr(float(a.ravel()[0]))
    if a.ndim == 1:
        a = a.reshape(-1, 1)
    return str(a.tolist())

'''


def answer_variable(slot_name: str) -> str:
    """The workbook variable of a part: ``answer_J_s``, ``answer_theta`` (never a given name)."""
    return "answer_" + "".join(c if c.isalnum() or c == "_" else "_" for c in slot_name)


def _cell(kind: str, k: int, source: str, tags=()) -> dict:
    cell = {"id": f"cell-{k}", "cell_type": kind, "metadata": {"tags": list(tags)} if tags else {}, "source": source}
    if kind == "code":
        cell |= {"execution_count": None, "outputs": []}
    return cell


def workbook(view: StudentView, title: str) -> dict:
    """The variant's workbook as an nbformat 4 notebook (a dict), from the student view only.

    Examples
    --------
    >>> from kinegrade import problems
    >>> nb = workbook(problems.generate("poe-fk", seed=1).student_view(), "FK")
    >>> [c["cell_type"] for c in nb["cells"]][:3], "parameters" in nb["cells"][1]["metadata"]["tags"]
    (['markdown', 'code', 'markdown'], True)
    """
    if not isinstance(view, StudentView):
        raise TypeError("workbook takes a StudentView: a workspace is built from the student view only")
    given = parameter_code(0, view.given).replace("for problem 1 ", "")
    cells = [("markdown", f"# {title}\n\n{HOW_TO}", ()),
             ("code", "import numpy as np\nfrom ikin_api import IKinBody, IKinSpace\n\n" + given, ("parameters",)),
             ("markdown", markdown_text(view.statement) + ("\n\n(The figure is on the question's page.)" if view.figure else ""), ())]
    for slot in view.slots:
        choices = "".join(f"\n{c.number}. {inline_markdown(c.text)}" for c in slot.choices)
        what = "the number of your choice" if slot.kind == Kind.CHOICE else shape_words(slot)
        cells.append(("markdown", f"**{inline_markdown(slot.prompt)}**" + (f"\n{choices}" if choices else ""), ()))
        cells.append(("code", f"{answer_variable(slot.name)} = None  # your answer: {what}", ()))
    prints = "".join(f"print({json.dumps(_label(slot))}, what_to_type({answer_variable(slot.name)}))\n" for slot in view.slots)
    cells.append(("markdown", "What to type into each box of the question:", ()))
    cells.append(("code", PRINT_HELPER + prints.rstrip("\n"), ()))
    return {"nbformat": 4, "nbformat_minor": 5,
            "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
                         "language_info": {"name": "python"}},
            "cells": [_cell(kind, k, source, tags) for k, (kind, source, tags) in enumerate(cells)]}


def _label(slot) -> str:
    prompt = slot.prompt
    return (prompt[:3] if prompt.startswith("(") and prompt[2:3] == ")" else slot.name.replace("_", " ")) + ":"


def workspace_files(view: StudentView, title: str) -> list:
    """``data["params"]["_workspace_files"]`` for a variant: the workbook (UTF-8 text) and ikin_api.py (a course file)."""
    text = json.dumps(workbook(view, title), indent=1, ensure_ascii=False) + "\n"
    if len(text.encode()) > MAX_BYTES:
        raise ValueError(f"workspace: the workbook is {len(text.encode())} bytes; at most {MAX_BYTES} fit in a variant's params")
    return [{"name": WORKBOOK, "contents": text, "mode": 0o644},
            {"name": IKIN_API, "serverFilesCourseFile": IKIN_API_COURSE_FILE}]
