"""How answers are written and how their shape is described, in every output.

- :func:`shown`: a key as an online form compares it (float noise removed);
- :func:`typed`: the PrairieLearn list form a student types (``[[0.1], [0.2]]``);
- :func:`python_literal`: a numpy literal for notebooks (``np.array([[0.1], [0.2]])``);
- :func:`answer_latex`: the key in LaTeX (a ``bmatrix``, a number, or a choice's number and text);
- :func:`symbol`: a part's name as a math symbol (``J_s`` → ``J_{s}``);
- :func:`shape_help` (online forms), :func:`cloze_help` (Moodle's Cloze blanks) and :func:`shape_words`
  (notebooks, paper): what to give.

numpy only (the PrairieLearn runtime ships this module).
"""

from __future__ import annotations

import json
import keyword

import numpy as np

from ..problems.model import Kind
from ..problems.text import num, tex

#: Part names whose symbol is not ``base_{rest}``.
SYMBOLS = {
    "V_mat": r"[\mathcal V]", "V_prime": r"\mathcal V'", "V_s": r"\mathcal V_s", "V_b": r"\mathcal V_b",
    "V_b_prime": r"\mathcal V_b'", "F_a": r"\mathcal F_a", "B": r"\mathcal B", "theta": r"\theta", "theta1": r"\theta^1",
    "theta_dot": r"\dot\theta", "T_0n": r"{}^0T_n", "T": r"T", "v_max": r"v_{\max}", "tau": r"\tau", "w": "w",
    "v_tip": r"v_{\mathrm{tip}}", "v_base": r"{}^0v_{\mathrm{tip}}", "det": r"\det J", "r_max": r"r_{\max}", "r_min": r"r_{\min}",
    "d_max": r"d_{\max}", "d_min": r"d_{\min}", "T_space": r"T", "T_body": r"T",
}


def shown(a) -> np.ndarray:
    """A key as an online form shows and compares it: float noise removed (5.5e-16 is 0), 12 decimals.

    Examples
    --------
    >>> shown([[1.0, 5.5e-17]]).tolist()
    [[1.0, 0.0]]
    """
    a = np.asarray(a, dtype=float)
    a = np.where(np.abs(a) < 1e-12 * max(1.0, float(np.abs(a).max(initial=0.0))), 0.0, a)
    return np.round(a, 12) + 0.0


def typed(a, digits=None) -> str:
    """A 2-D array as a student types it in PrairieLearn's Python form.

    With ``digits`` the entries are rounded (trailing zeros dropped); else written exactly.

    Examples
    --------
    >>> typed([[0.5], [-1e-17]], 4), typed([[1.0, 2.5]])
    ('[[0.5], [0]]', '[[1.0, 2.5]]')
    """
    a = np.atleast_2d(np.asarray(a, dtype=float))
    if a.size == 0:
        return "none"  # an empty solution set, as the grader reads it
    fmt = (lambda x: num(x, digits)) if digits is not None else (lambda x: repr(float(x) + 0.0))
    return "[" + ", ".join("[" + ", ".join(fmt(x) for x in r) + "]" for r in a) + "]"


def python_literal(value) -> str:
    """A value as Python source for a notebook: a number, or ``np.array([...])`` (12 decimals).

    Examples
    --------
    >>> python_literal(2.0), python_literal([[1.0], [0.5]])
    ('2.0', 'np.array([[1.0], [0.5]])')
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return repr(float(arr))
    return "np.array(" + json.dumps((np.round(arr, 12) + 0.0).tolist()) + ")"


def parameter_code(k: int, given: dict) -> str:
    """The given data of problem ``k`` (0-based) as Python assignments with frame-named variables (S, M, theta, T_sd, ...).

    Examples
    --------
    >>> print(parameter_code(0, {"theta": [0.5, 1.0], "convention": "standard", "bad name": 1}))
    # Given data for problem 1 (radians; vectors are 1-D here, answers are columns)
    theta = np.array([0.5, 1.0])
    convention = 'standard'
    """
    lines = [f"# Given data for problem {k + 1} (radians; vectors are 1-D here, answers are columns)"]
    for name, value in given.items():
        if not (name.isidentifier() and name.isascii()) or keyword.iskeyword(name):
            continue
        if isinstance(value, (str, bool)):
            lines.append(f"{name} = {value!r}")
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            lines.append(f"{name} = {float(value)!r}")
        else:
            lines.append(f"{name} = {python_literal(value)}")
    return "\n".join(lines)


def answer_latex(part) -> str:
    """The key of a part in LaTeX: a matrix, a number, or a choice's number with its text."""
    a = part.answer
    if part.kind == Kind.CHOICE:
        choice = part.choice(a[0, 0])
        return f"{int(a[0, 0])}" + (r"\ \text{(" + choice.text.replace("_", r"\_") + ")}" if choice else "")
    if a.size == 1:
        return num(a[0, 0])
    return tex(a)


def symbol(name: str) -> str:
    """A part's name as a math symbol.

    Examples
    --------
    >>> symbol("J_s"), symbol("T_sb"), symbol("theta_dot"), symbol("count")
    ('J_{s}', 'T_{sb}', '\\\\dot\\\\theta', '\\\\mathrm{count}')
    """
    if name in SYMBOLS:
        return SYMBOLS[name]
    if "_" in name:
        base, rest = name.split("_", 1)
        return f"{base}_{{{rest}}}"
    return name if len(name) == 1 else rf"\mathrm{{{name}}}"


def shape_words(slot) -> str:
    """What the answer is, in words, for notebooks and paper: "a 6×4 matrix", "a number"."""
    if slot.kind == Kind.CHOICE:
        return "the number of your choice"
    if slot.kind.is_number:
        return "a number"
    if slot.kind == Kind.JOINT_ANGLE_SET:
        return f"a matrix with {slot.rows} rows, one column per solution (none if there are none)"
    if slot.columns == 1:
        return f"a {slot.rows}×1 column"
    return f"a {slot.rows}×{slot.columns} matrix"


def shape_help(slot) -> str:
    """The one typing rule of an online form (PrairieLearn), for this slot, with the tolerance it is graded to."""
    if slot.kind == Kind.CHOICE:
        return "Choose one option."
    if slot.kind == Kind.COUNT:
        return "A whole number."
    graded = f"Graded {slot.tolerance.words()} ({'each angle, modulo 2π' if slot.kind.is_angles else 'each entry'})."
    if slot.kind == Kind.SCALAR:
        return f"A number; arithmetic such as pi/2 or sqrt(3)/2 is fine. Graded {slot.tolerance.words()}."
    rule = f"Arithmetic such as pi/2 or sqrt(3)/2 is fine in entries. {graded}"
    if slot.kind == Kind.JOINT_ANGLE_SET:
        return (f"One solution per column: {slot.rows} rows, as many columns as solutions, e.g. [[a1, b1], [a2, b2], ...] "
                f"or [a1 b1; a2 b2; ...]; type none if there is no solution. {rule}")
    if slot.columns == 1:
        return f"A column vector ({slot.rows}×1), typed [[a], [b], ...] or [a; b; ...]. {rule}"
    return f"A {slot.rows}×{slot.columns} matrix, typed [[a, b, ...], [c, d, ...], ...] or [a b ...; c d ...; ...]. {rule}"


def cloze_help(slot) -> str:
    """The typing rule of a Moodle Cloze blank (decimals only, each entry marked on its own), with its tolerance.

    Examples
    --------
    >>> from kinegrade.problems.instance import Kind, Slot, Tolerance
    >>> cloze_help(Slot("J_s", "?", Kind.JACOBIAN, 6, 3, 2.0, Tolerance("relabs", 1e-2, 5e-3)))
    'Decimal numbers, each entry graded within 1% or ±0.005 and marked on its own.'
    """
    if slot.kind == Kind.CHOICE:
        return "Choose the number of your answer."
    if slot.kind == Kind.COUNT:
        return "A whole number."
    rule = f"graded {slot.tolerance.words()}"
    if slot.kind.is_number:
        return f"A decimal number, {rule}."
    return f"Decimal numbers, each entry {rule} and marked on its own."
