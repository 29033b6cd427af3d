"""How a note names a workbook cell: by its problem and answer variable, as the student sees the workbook.

Jupyter shows no cell numbers, so "cell 14: SyntaxError" (counting the Markdown cells) pointed at
nothing. :func:`cell_labels` names each code cell from what the student can see: the answer variable
it assigns (``problem 2, p2_J_s``), the given data of a problem, the imports, or a cell of the
student's own after one of those. Labels come from the cells' source and the Markdown headings,
never from cell metadata (a student can edit it), and a label never quotes a student's text beyond
a variable name the key knows.
"""

from __future__ import annotations

import re

_HEADING = re.compile(r"^#{1,3}\s*Problem\s+(\d{1,3})\b", re.M)
_GIVEN = re.compile(r"^# Given data for problem (\d{1,3})\b")
_ASSIGN = re.compile(r"^\s*(p\d{1,3}_[A-Za-z0-9_]{1,40})\s*=", re.M)
_LINE = re.compile(r"\bline (\d{1,6})\b")


def cell_labels(cells, variables) -> dict:
    """Cell index → how a note names it, for every code cell of ``cells`` (nbformat cells, in order).

    Examples
    --------
    >>> cells = [{"cell_type": "code", "source": "import numpy as np"}, {"cell_type": "markdown", "source": "## Problem 2: J"},
    ...          {"cell_type": "code", "source": "p2_J_s = None"}, {"cell_type": "code", "source": "x = 1"}]
    >>> cell_labels(cells, ["p2_J_s"])
    {0: 'the imports cell', 2: 'problem 2, p2_J_s', 3: 'your cell after problem 2, p2_J_s'}
    """
    known = set(variables)
    labels, problem, last, first_code = {}, None, None, True
    for k, cell in enumerate(cells):
        source = cell.get("source", "") if isinstance(cell, dict) else ""
        source = source if isinstance(source, str) else ""
        if cell.get("cell_type") == "markdown":
            m = _HEADING.search(source)
            if m:
                problem, last = int(m.group(1)), f"problem {m.group(1)}'s statement"
            continue
        if cell.get("cell_type") != "code":
            continue
        assigned = next((v for v in _ASSIGN.findall(source) if v in known), None)
        given = _GIVEN.match(source)
        if source.startswith("def check_answers():"):
            label = "the answer check"
        elif assigned:
            label = f"problem {int(assigned[1:assigned.index('_')])}, {assigned}"
        elif given:
            label = f"problem {int(given.group(1))}'s given data"
        elif first_code and problem is None:
            label = "the imports cell"
        else:
            label = f"your cell after {last}" if last else "your cell before problem 1"
        first_code = False
        labels[k] = label
        if assigned or given or label == "the imports cell":
            last = label
    return labels


def error_line(traceback) -> str:
    """" on line N" for the innermost line of the cell a kernel's traceback points at, or "" (only a number is read)."""
    if not isinstance(traceback, list):
        return ""
    text = re.sub(r"\x1b\[[0-9;]*m", "", "\n".join(str(t) for t in traceback[-3:]))[-4000:]
    found = _LINE.findall(text)
    return f" on line {found[-1]}" if found else ""
