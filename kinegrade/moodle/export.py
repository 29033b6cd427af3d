"""``kinegrade export moodle SPEC --variants N --out quiz.xml``: a Moodle XML question bank.

One question category per problem of the spec, holding N variants of it (each drawn from a
quiz seed of its own, :func:`kinegrade.problems.spec.quiz_instance`), the pattern of
R/exams' ``exams2moodle``: a quiz then draws one random question from each category.
Each variant is one Cloze (embedded answers) question built from the student view:

- the statement and prompts as HTML, math as ``\\( \\)`` and ``\\[ \\]`` for Moodle's MathJax
  or TeX filter, the figure embedded as a PNG file of the question (``@@PLUGINFILE@@``);
- a number or a matrix entry is a ``NUMERICAL`` blank whose tolerance is the part's own
  (relabs: atol + rtol·|key| for that entry), so what Moodle accepts is what the page states;
- a count is exact; a choice is a ``MULTICHOICE`` blank whose options are the numbers
  printed beside the choices in the text;
- the worked steps are the question's general feedback (set the quiz's review options to
  show it only once the quiz has closed).

Moodle marks every blank on its own, so a part's points are shared among its entries
(integer Cloze weights in proportion), and the question says so. Joint angles are graded
by forward kinematics (any IK branch, modulo 2π), which a Cloze number cannot express:
problems with such parts are left out, and :func:`write_moodle` says which.
"""

from __future__ import annotations

import base64
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..files import atomic_write
from ..render.figures.mpl import render as render_figure
from ..problems.model import Kind
from ..problems.points import integer_weights
from ..problems.spec import Spec, quiz_instance
from ..render.answers import cloze_help, shown
from ..render.html import escape, inline_html, markdown_html, steps_html
from ..render.sheet import problem_sheet

MAX_VARIANTS = 500


def moodle_math(tex: str, display: bool = False) -> str:
    r"""Math for Moodle's filters (MathJax or TeX notation), escaped for HTML.

    Examples
    --------
    >>> moodle_math("T_{sb}"), moodle_math("a<b", True)
    ('\\(T_{sb}\\)', '\\[a&lt;b\\]')
    """
    body = escape(tex)
    return rf"\[{body}\]" if display else rf"\({body}\)"


def number_text(x: float) -> str:
    """A number as a Cloze answer: plain decimal notation (no exponent), up to 12 significant digits.

    Examples
    --------
    >>> number_text(0.5), number_text(-1e-8), number_text(3.0), number_text(2 / 3)
    ('0.5', '-0.00000001', '3', '0.666666666667')
    """
    x = 0.0 if x == 0 else float(x)
    return np.format_float_positional(x, precision=12, unique=False, fractional=False, trim="-")


def unsupported(part) -> str | None:
    """Why a part cannot be a Cloze blank, or None."""
    if part.kind.is_angles or part.check is not None:
        return ("joint angles are graded by forward kinematics (any IK branch, modulo 2π), "
                "which a Moodle Cloze number cannot express")
    return None


def asked(part) -> np.ndarray:
    """Which entries of a part are blanks: all but a transform's constant bottom row [0, 0, 0, 1], which is printed
    (a blank for it would give a quarter of the part for nothing).

    Examples
    --------
    >>> from kinegrade.problems.model import Part
    >>> int(asked(Part("T", "?", "transform", np.eye(4) + np.diag([0, 0, 0, 0.0]))).sum())
    12
    """
    mask = np.ones(part.answer.shape, bool)
    if part.kind == Kind.TRANSFORM and part.answer.shape == (4, 4):
        mask[3] = False
    return mask


def _weights(parts) -> list:
    """Integer Cloze weights per blank of each part, in proportion to the part's points over its blanks."""
    return integer_weights([Fraction(str(p.points)) / max(1, int(asked(p).sum())) for p in parts])


def unexpressed(part) -> list:
    """The course's credit a Cloze question cannot give: Moodle marks each blank on its own, so a whole
    matrix answered as a named mistake (transposed, in degrees, ...) earns nothing for that mistake."""
    return sorted(code for code, share in part.credit.items() if share > 0)


def _numerical(weight: int, value: float, tol: float) -> str:
    return f"{{{weight}:NUMERICAL:={number_text(value)}:{number_text(tol)}}}"


def _blank(part, slot, weight: int) -> str:
    """The Cloze markup of one part (HTML): a number, a choice, or a bracketed table of entries."""
    key = shown(part.answer)
    if slot.kind == Kind.CHOICE:
        right = int(round(key[0, 0]))
        options = "~".join(f"{'%100%' if c.number == right else '%0%'}{c.number}" for c in slot.choices)
        return f"{{{weight}:MULTICHOICE:{options}}}"
    if slot.kind == Kind.COUNT:
        return _numerical(weight, float(round(key[0, 0])), 0.0)
    if slot.kind.is_number:
        return _numerical(weight, key[0, 0], float(slot.tolerance.bound(key[0, 0])))
    blanks = asked(part)
    rows = "".join("<tr>" + "".join(f'<td style="padding:2px 4px">{_numerical(weight, v, float(slot.tolerance.bound(v)))}</td>'
                                    if blanks[i, j] else f'<td style="padding:2px 4px;text-align:center">{number_text(v)}</td>'
                                    for j, v in enumerate(row)) + "</tr>" for i, row in enumerate(key))
    return ('<table style="border-left:2px solid #333;border-right:2px solid #333;border-collapse:separate;'
            f'display:inline-table;vertical-align:middle"><tbody>{rows}</tbody></table>')


def question_html(inst, weights) -> str:
    """The Cloze question text of one variant (HTML with the blanks): its student view's sheet, and each part's blanks."""
    sheet = problem_sheet(inst.student_view(), 1)
    out = [markdown_html(sheet.statement, math=moodle_math, table_attrs='style="border-collapse:collapse"')]
    if sheet.figure is not None:
        out.append(f'<p><img src="@@PLUGINFILE@@/figure.png" alt="{escape(sheet.figure_alt)}" style="max-width:100%"></p>')
    for p, w in zip(sheet.parts, weights):
        text = f"<p>{inline_html(p.prompt, moodle_math)} ({p.points} pt)</p>"
        if p.choices:
            text += "<ol>" + "".join(f'<li value="{c.number}">{inline_html(c.text, moodle_math)}</li>' for c in p.choices) + "</ol>"
        text += f"<div>{_blank(inst.part(p.name), p.slot, w)}</div><p><small>{escape(cloze_help(p.slot))}</small></p>"
        out.append(text)
    return "\n".join(out)


def _text(parent, tag, value, **attrs):
    el = ET.SubElement(parent, tag, attrs)
    ET.SubElement(el, "text").text = value
    return el


def _category(quiz, path: str):
    q = ET.SubElement(quiz, "question", {"type": "category"})
    _text(q, "category", f"$course$/top/{path}")


def _clean(title: str) -> str:
    return " ".join(title.replace("/", "-").split())


@dataclass(frozen=True)
class MoodleReport:
    """What :func:`write_moodle` wrote: the file, the categories, the questions, the problems left out, and
    the course's credit for named mistakes that Cloze cannot give, as (problem number, type, codes)."""

    out: Path
    categories: int
    questions: int
    skipped: tuple
    unexpressed: tuple = ()


def quiz_xml(spec: Spec, variants: int) -> tuple:
    """(XML text, skipped problems as (number, type, reason)) for ``variants`` variants of each problem."""
    if not isinstance(variants, int) or not 1 <= variants <= MAX_VARIANTS:
        raise ValueError(f"--variants: expected a whole number from 1 to {MAX_VARIANTS}; got {variants!r}")
    quiz = ET.Element("quiz")
    skipped = []
    for k, p in enumerate(spec.problems):
        first = quiz_instance(spec, k, 1)
        reason = next((r for r in map(unsupported, first.parts) if r), None)
        if reason:
            skipped.append((k + 1, p.type, reason))
            continue
        title = _clean(f"{k + 1}. {first.title}")
        _category(quiz, f"{_clean(spec.title)}/{title}")
        for v in range(1, variants + 1):
            inst = first if v == 1 else quiz_instance(spec, k, v)
            reason = next((r for r in map(unsupported, inst.parts) if r), None)
            if reason:
                raise ValueError(f"problem {k + 1} ({p.type}): variant {v}: {reason}")
            weights = _weights(inst.parts)
            q = ET.SubElement(quiz, "question", {"type": "cloze"})
            _text(q, "name", f"{title} (variant {v:0{len(str(variants))}d})")
            qt = _text(q, "questiontext", question_html(inst, weights), format="html")
            if inst.figure is not None:
                f = ET.SubElement(qt, "file", {"name": "figure.png", "path": "/", "encoding": "base64"})
                f.text = base64.b64encode(render_figure(inst.figure, "png")).decode()
            steps = inst.key_view().steps
            _text(q, "generalfeedback", steps_html(steps, math=moodle_math) if steps else "", format="html")
            ET.SubElement(q, "penalty").text = "0"
            ET.SubElement(q, "hidden").text = "0"
            ET.SubElement(q, "idnumber").text = f"{spec.slug}-{p.id}-{v}"
    ET.indent(quiz)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(quiz, encoding="unicode") + "\n", tuple(skipped)


def write_moodle(spec: Spec, variants: int, out) -> MoodleReport:
    """Write the question bank to ``out`` (a ``.xml`` file); see the module docstring."""
    out = Path(out)
    if out.suffix.lower() != ".xml":
        raise ValueError(f"--out: expected a file name ending in .xml (Moodle XML); got {str(out)!r}")
    text, skipped = quiz_xml(spec, variants)
    lost = tuple((k + 1, p.type, codes) for k, p in enumerate(spec.problems)
                 if (codes := sorted({c for q in quiz_instance(spec, k, 1).parts for c in unexpressed(q)}))
                 and not any(k + 1 == s[0] for s in skipped))
    if len(skipped) == len(spec.problems):
        raise ValueError("spec: no problem can be a Moodle Cloze question: " + "; ".join(
            f"problem {k} ({t}): {r}" for k, t, r in skipped))
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out, text, mode=0o600)  # it holds every variant's answers
    n = len(spec.problems) - len(skipped)
    return MoodleReport(out, n, n * variants, skipped, lost)
