"""PrairieLearn Jupyter workspaces: the files each variant's JupyterLab opens with.

A workspace question (``kinegrade export prairielearn SPEC --workspace``, or ``workspace = true``
on a problem) opens a JupyterLab beside the question. Its home holds ``Workbook.ipynb``, built
here from the variant's student view (statement, the given data as a parameters cell, one answer
cell per part, a cell that prints what to type into each box), and ``ikin_api.py`` (IKinBody and
IKinSpace). ``server.py`` sets them as ``data["params"]["_workspace_files"]`` (PrairieLearn's
dynamic workspace files, which take precedence over ``workspace/`` and ``workspaceTemplates/``).
The inputs are graded by the question's ``grade()`` as in every question; the workbook is saved
with each submission for review. Its graded-file name is a pattern (``Workbook.ipyn[b]``), which
PrairieLearn treats as optional: a student who works on paper, or PrairieLearn's own question tester,
submits the boxes without ever opening the workspace (a plain name would be a required file, and every
such submission invalid). ``ikin_api.py`` ships in the variant's files (contents), since a workspace
starts with the question's files only, not the course's.

numpy only: this module ships in the PrairieLearn runtime.
"""

from __future__ import annotations

import json

from ..problems.instance import StudentView
from ..render.sheet import problem_sheet
from ..render.workbook import workbook as build_workbook

WORKBOOK = "Workbook.ipynb"
IKIN_API = "ikin_api.py"
#: Where ``ikin_api.py`` lives in the course (exported with the runtime, under serverFilesCourse/).
IKIN_API_COURSE_FILE = "kinegrade_pl/templates/notebooks/ikin_api.py"
#: PrairieLearn's maintained JupyterLab image with Python (its labels: home /home/jovyan, port 8080); it opens
#: LAUNCH_FILE_NAME, and the graded file is a pattern so that it is optional (see the module docstring).
#: With ``workbook = "variables"`` the workbook is what is graded: a required file (a plain name).
WORKBOOK_REQUIRED = ["Workbook.ipynb"]
WORKSPACE_OPTIONS = {"image": "prairielearn/workspace-jupyterlab-python", "port": 8080, "home": "/home/jovyan",
                     "gradedFiles": ["Workbook.ipyn[b]"], "environment": {"LAUNCH_FILE_NAME": WORKBOOK}}
#: The most of a submitted workbook that is read (a notebook of ours is well under 1 MB).
MAX_WORKBOOK_BYTES = 5 * 1024 ** 2
#: The workspace files of one variant stay well under this many bytes (they are stored in the variant's params).
MAX_BYTES = 200_000

#: The introduction when the workbook's answer variables are what is graded (``workbook = "variables"``).
HOW_TO_VARIABLES = ("Work in this notebook and set each answer variable (the cells marked for it): they are what is "
                    "graded. Run the cells from the top (the cell tagged `parameters` defines the given data); "
                    "`ikin_api.py` next to this notebook has `IKinBody` and `IKinSpace` (Modern Robotics' conventions: "
                    "screws $[\\omega; v]$ as columns, radians). Save the notebook and submit: the grader runs its code "
                    "cells from the top and grades the answer variables.")
HOW_TO = ("Work in this notebook, then type your answers into the boxes of the question beside it: the boxes are "
          "what is graded. Run the cells from the top (the cell tagged `parameters` defines the given data); "
          "`ikin_api.py` next to this notebook has `IKinBody` and `IKinSpace` (Modern Robotics' conventions: screws "
          "$[\\omega; v]$ as columns, radians). The last cell prints what to type into each box. This notebook is saved "
          "with each submission, for your instructor to see.")


def workbook(view: StudentView, title: str, boxes: bool = True) -> dict:
    """The variant's workbook as an nbformat 4 notebook (a dict), from the student view only (the one workbook
    builder's layout, :mod:`kinegrade.render.workbook`, with the workspace's introduction and a last cell that
    prints what to type into each box).

    Examples
    --------
    >>> from kinegrade import problems
    >>> nb = workbook(problems.generate("poe-fk", seed=1).student_view(), "FK")
    >>> [c["cell_type"] for c in nb["cells"]][:4], "parameters" in nb["cells"][3]["metadata"]["tags"]
    (['markdown', 'code', 'markdown', 'code'], True)
    """
    if not isinstance(view, StudentView):
        raise TypeError("workbook takes a StudentView: a workspace is built from the student view only")
    return build_workbook([problem_sheet(view, 1, title)], intro=f"# {title}\n\n{HOW_TO if boxes else HOW_TO_VARIABLES}",
                          figure_note="(The figure is on the question's page.)", what_to_type=boxes)


def workspace_files(view: StudentView, title: str, boxes: bool = True) -> list:
    """``data["params"]["_workspace_files"]`` for a variant: the workbook and ikin_api.py, both as UTF-8 contents
    (``boxes``: the boxes are graded and the workbook's last cell prints what to type into them)."""
    text = json.dumps(workbook(view, title, boxes), indent=1, ensure_ascii=False) + "\n"
    if len(text.encode()) > MAX_BYTES:
        raise ValueError(f"workspace: the workbook is {len(text.encode())} bytes; at most {MAX_BYTES} fit in a variant's params")
    return [{"name": WORKBOOK, "contents": text, "mode": 0o644},
            {"name": IKIN_API, "contents": ikin_api_text(), "mode": 0o644}]


def ikin_api_text() -> str:
    """``ikin_api.py``, read from the templates beside this package (in a course: the runtime's copy, under serverFilesCourse/)."""
    import importlib
    from pathlib import Path

    templates = importlib.import_module(__name__.rsplit(".", 2)[0] + ".templates")  # kinegrade.templates, or the runtime's
    return (Path(list(templates.__path__)[0]) / "notebooks" / IKIN_API).read_text(encoding="utf-8")


def notebook_problem(raw: bytes):
    """``(notebook, None)`` for a workbook's bytes, or ``(None, what is wrong)``; nothing of the file is quoted.

    Examples
    --------
    >>> notebook_problem(b'{"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": []}')[1] is None
    True
    >>> notebook_problem(b"not json")
    (None, 'it is not JSON')
    """
    if len(raw) > MAX_WORKBOOK_BYTES:
        return None, "it is larger than 5 MB"
    try:
        nb = json.loads(raw.decode("utf-8"))
    except (ValueError, UnicodeDecodeError):
        return None, "it is not JSON"
    except RecursionError:
        return None, "it is nested too deeply"
    if not isinstance(nb, dict) or nb.get("nbformat") != 4 or not isinstance(nb.get("cells"), list) \
            or not all(isinstance(c, dict) and c.get("cell_type") in ("code", "markdown", "raw") for c in nb["cells"]):
        return None, "it is not a notebook in nbformat 4"
    return nb, None
