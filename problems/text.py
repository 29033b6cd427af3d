"""The statement dialect, defined once: Markdown with LaTeX math, and how numbers are written in it.

Statements, prompts and step titles are written in a small Markdown dialect:

- blocks separated by blank lines: paragraphs, ``- `` lists, ``1. `` lists, ``|`` tables
  (a header row, a ``|---|`` rule, body rows) and display math (a block that is ``$$...$$``);
- inline: ``$math$``, ``$$display math$$``, ```code```, ``**bold**`` and ``*emphasis*``.

:func:`blocks` and :func:`spans` are the one reader of it; the writers in
``kinegrade.render`` (HTML, LaTeX, Markdown) only walk what they return. The number
formatters (:func:`num`, :func:`tex`, :func:`row`) are the one place that decides how
a value is printed in a statement, a step or a key.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

CONVENTION_NOTE = "Twists and screws are written $[\\omega; v]$ (angular part first); vectors are columns."

#: Decimals of given data in statements: every given number is exact at this many (tested), so what a
#: statement prints is exactly what the key is computed from. Computed values (steps, keys) show 4.
GIVEN_DIGITS = 6


class BlockKind(StrEnum):
    PARAGRAPH = "p"
    BULLETS = "ul"
    NUMBERED = "ol"
    TABLE = "table"
    MATH = "math"


class SpanKind(StrEnum):
    TEXT = "text"
    MATH = "math"
    DISPLAY_MATH = "display-math"
    CODE = "code"
    STRONG = "strong"
    EMPHASIS = "em"


@dataclass(frozen=True)
class Block:
    """One block: a paragraph's text, list items, table rows (header first) or display math."""

    kind: BlockKind
    body: object
    start: int = 1  # the first number of a numbered list


@dataclass(frozen=True)
class Span:
    kind: SpanKind
    text: str


_MATH = re.compile(r"(\$\$.+?\$\$|\$[^$]+?\$)", re.S)
_INLINE = re.compile(r"`([^`]+)`|\*\*([^*]+)\*\*|(?<![*\w])\*([^*\n]+)\*(?!\w)")
_RULE = re.compile(r"\s*\|[-:\s|]+\|\s*$")
_NUMBERED = re.compile(r"\s*(\d+)\. ")


def blocks(md: str) -> list:
    """The blocks of a statement, in order.

    Examples
    --------
    >>> [(b.kind.value, b.body) for b in blocks("Find $T$:\\n\\n- a\\n- b\\n\\n$$x = 1$$")]
    [('p', 'Find $T$:'), ('ul', ['a', 'b']), ('math', 'x = 1')]
    >>> blocks("0. no\\n1. yes")[0].start
    0
    """
    out = []
    for block in re.split(r"\n\s*\n", md.strip()):
        lines = block.splitlines()
        if not lines:
            continue
        if all(ln.lstrip().startswith("- ") for ln in lines):
            out.append(Block(BlockKind.BULLETS, [ln.lstrip()[2:] for ln in lines]))
        elif all(_NUMBERED.match(ln) for ln in lines):
            start = int(_NUMBERED.match(lines[0]).group(1))
            out.append(Block(BlockKind.NUMBERED, [_NUMBERED.sub("", ln, count=1) for ln in lines], start))
        elif len(lines) >= 2 and all(ln.strip().startswith("|") for ln in lines):
            rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines if not _RULE.match(ln)]
            out.append(Block(BlockKind.TABLE, rows))
        elif block.strip().startswith("$$") and block.strip().endswith("$$") and block.strip().count("$$") == 2:
            out.append(Block(BlockKind.MATH, block.strip()[2:-2].strip()))
        else:
            out.append(Block(BlockKind.PARAGRAPH, " ".join(ln.strip() for ln in lines)))
    return out


def spans(text: str) -> list:
    """The inline pieces of a line: text, math, display math, code, bold and emphasis.

    Examples
    --------
    >>> [(s.kind.value, s.text) for s in spans("The **pose** $T_{sb}$ of `robot_1`")]
    [('text', 'The '), ('strong', 'pose'), ('text', ' '), ('math', 'T_{sb}'), ('text', ' of '), ('code', 'robot_1')]
    """
    out = []
    for k, chunk in enumerate(_MATH.split(text)):
        if not chunk:
            continue
        if k % 2:
            if chunk.startswith("$$"):
                out.append(Span(SpanKind.DISPLAY_MATH, chunk[2:-2].strip()))
            else:
                out.append(Span(SpanKind.MATH, chunk[1:-1]))
            continue
        pos = 0
        for m in _INLINE.finditer(chunk):
            if m.start() > pos:
                out.append(Span(SpanKind.TEXT, chunk[pos:m.start()]))
            if m.group(1) is not None:
                out.append(Span(SpanKind.CODE, m.group(1)))
            elif m.group(2) is not None:
                out.append(Span(SpanKind.STRONG, m.group(2)))
            else:
                out.append(Span(SpanKind.EMPHASIS, m.group(3)))
            pos = m.end()
        if pos < len(chunk):
            out.append(Span(SpanKind.TEXT, chunk[pos:]))
    return out


# --- numbers -----------------------------------------------------------------------------------

def num(x, digits=4) -> str:
    """A number rounded to ``digits`` decimals, trailing zeros and −0 removed.

    Examples
    --------
    >>> num(0.50000001), num(-1e-17), num(2.0), num(-2.00004)
    ('0.5', '0', '2', '-2')
    """
    x = float(x)
    text = f"{x:.{digits}f}".rstrip("0").rstrip(".")
    if text in ("-0", ""):
        text = "0"
    return text


def tex(A, digits=4) -> str:
    """A number, or a vector (as a column) or matrix as a LaTeX ``bmatrix``.

    Examples
    --------
    >>> tex([1, 0.25])
    '\\\\begin{bmatrix} 1 \\\\\\\\ 0.25 \\\\end{bmatrix}'
    >>> tex(3.0)
    '3'
    """
    A = np.asarray(A, dtype=float)
    if A.ndim == 0:
        return num(A, digits)
    if A.size == 0:
        return r"\text{none}"  # an empty solution set
    if A.ndim == 1:
        A = A.reshape(-1, 1)
    rows = [" & ".join(num(x, digits) for x in r) for r in A]
    return r"\begin{bmatrix} " + r" \\ ".join(rows) + r" \end{bmatrix}"


def row(v, digits=4) -> str:
    """A small vector inline, as a tuple: (0, 0, −1).

    Examples
    --------
    >>> row([0, 0.5, -1])
    '(0, 0.5, -1)'
    """
    return "(" + ", ".join(num(x, digits) for x in np.asarray(v, dtype=float).ravel()) + ")"


def degrees(angle, digits=2) -> str:
    """An angle in radians written in degrees, with the degree sign (LaTeX).

    Examples
    --------
    >>> degrees(np.pi / 4)
    '45^\\\\circ'
    """
    return f"{num(np.degrees(angle), digits)}^\\circ"


def radians(angle) -> str:
    """An angle in radians as LaTeX: a multiple of π/12 exactly (a fraction of π), else its decimals.

    Examples
    --------
    >>> radians(np.pi / 2), radians(-np.pi / 4), radians(2 * np.pi / 3), radians(0.5)
    ('\\\\frac{\\\\pi}{2}', '-\\\\frac{\\\\pi}{4}', '\\\\frac{2\\\\pi}{3}', '0.5')
    """
    from fractions import Fraction

    k = float(angle) * 12 / np.pi
    if abs(k - round(k)) > 1e-9 or round(k) == 0:
        return num(angle, GIVEN_DIGITS)
    f = Fraction(int(round(k)), 12)
    sign = "-" if f < 0 else ""
    top = abs(f.numerator)
    head = "\\pi" if top == 1 else f"{top}\\pi"
    return f"{sign}{head}" if f.denominator == 1 else f"{sign}\\frac{{{head}}}{{{f.denominator}}}"


# --- robots and tables ---------------------------------------------------------------------------

def robot_text(robot) -> str:
    """A robot's joints as a list: type, axis ŝ and a point q on it, in {s} at home."""
    lines = []
    for i, j in enumerate(robot.joints, 1):
        if j.type == "R":
            pitch = f", pitch $h = {num(j.pitch, GIVEN_DIGITS)}$" if j.pitch else ""
            lines.append(f"- Joint {i}: revolute about $\\hat s_{i} = {row(j.axis, GIVEN_DIGITS)}$ through "
                         f"$q_{i} = {row(j.point, GIVEN_DIGITS)}${pitch}")
        else:
            lines.append(f"- Joint {i}: prismatic along $\\hat s_{i} = {row(j.axis, GIVEN_DIGITS)}$")
    return "\n".join(lines)


def home_text(robot) -> str:
    """The home pose M as a sentence with display math."""
    return f"At the home position ($\\theta = 0$) the tool frame is\n\n$$M = {tex(robot.M, GIVEN_DIGITS)}$$"


def angles_text(q, joints=None, symbol="\\theta") -> str:
    """Joint values as inline math: revolute in degrees, prismatic as lengths.

    Examples
    --------
    >>> angles_text([np.pi / 2, 0.3], "RP")
    '$\\\\theta_1 = 90^\\\\circ,\\\\ d_2 = 0.3$'
    """
    joints = joints or "R" * len(q)
    items = [f"{symbol}_{i + 1} = {degrees(v)}" if k == "R" else f"d_{i + 1} = {num(v, GIVEN_DIGITS)}"
             for i, (k, v) in enumerate(zip(joints, np.asarray(q, dtype=float)))]
    return "$" + ",\\ ".join(items) + "$"


def dh_text(chain, tool_name: str = "t") -> str:
    """A DH table as a Markdown table, angles in degrees, the joint variables marked (a tool frame, if any, is
    ``{tool_name}``)."""
    if chain.convention == "standard":
        head = "| $i$ | $a_i$ | $\\alpha_i$ | $d_i$ | $\\theta_i$ |"
        name = "standard (Denavit–Hartenberg, ${}^{i-1}T_i = R_z(\\theta_i) T_z(d_i) T_x(a_i) R_x(\\alpha_i)$)"
    else:
        head = "| $i$ | $a_{i-1}$ | $\\alpha_{i-1}$ | $d_i$ | $\\theta_i$ |"
        name = "modified (Craig, ${}^{i-1}T_i = R_x(\\alpha_{i-1}) T_x(a_{i-1}) R_z(\\theta_i) T_z(d_i)$)"
    rows = [head, "|---|---|---|---|---|"]
    for i, ((a, al, d, th), kind) in enumerate(zip(np.asarray(chain.dh).tolist(), chain.joints), 1):
        al_s = f"${degrees(al)}$"
        th_c = f"${degrees(th)}$"
        theta_s = f"$\\theta_{i}$" if kind == "R" and th == 0 else (f"$\\theta_{i}$ + {th_c}" if kind == "R" else th_c)
        d_s = f"$d_{i}$" if kind == "P" and d == 0 else (f"$d_{i}$ + {num(d, GIVEN_DIGITS)}" if kind == "P" else num(d, GIVEN_DIGITS))
        rows.append(f"| {i} | {num(a, GIVEN_DIGITS)} | {al_s} | {d_s} | {theta_s} |")
    text = f"DH table, {name} convention:\n\n" + "\n".join(rows)
    if chain.tool is not None:
        n = len(chain.joints)
        text += (f"\n\nThe tool frame $\\{{{tool_name}\\}}$ is fixed to frame {n} by "
                 f"$${{}}^{{{n}}}T_{{{tool_name}}} = {tex(chain.tool, GIVEN_DIGITS)}$$")
    return text


def end_frame(chain) -> tuple:
    """How a statement names the frame a DH key is about: ``(subscript, words)``.

    With a tool (:attr:`~kinegrade.reference.DHChain.tool`, which the key includes) it is the tool
    frame ``{t}``; otherwise the last link frame.

    Examples
    --------
    >>> from kinegrade.reference import DHChain
    >>> end_frame(DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard"))
    ('2', 'frame 2')
    >>> print(*end_frame(DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard").with_convention("modified")))
    t the tool frame $\\{t\\}$
    """
    if chain.tool is not None:
        return "t", "the tool frame $\\{t\\}$"
    n = len(chain.joints)
    return str(n), f"frame {n}"
