"""A problem laid out once for every output: the format-neutral sheet each writer puts into its own format.

:func:`problem_sheet` decides, for one problem of a document, everything that is not format:
its number, title and points as printed, its statement and figure, and per part its tag
(``(a)``), its symbol (``J_{s}``), its prompt with and without the tag, its points as printed,
its numbered choices, what to give in words (``a 6×4 matrix``) and how to type it online, and
the answer only when the sheet is built from a key view. Exams, keys, problem sets, handouts,
workbooks, the PrairieLearn panel and Moodle questions walk these sheets; only the text of
the dialect (statement, prompt) is rendered by each writer (:mod:`.html`, :mod:`.latex`,
:mod:`.markdown`).

numpy only (the PrairieLearn runtime ships this module).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..problems.instance import KeyView, StudentView
from ..problems.model import Figure, Kind, Part
from ..problems.text import CONVENTION_NOTE
from .answers import shape_help, shape_words, symbol

#: The conventions, stated once in a document (a cover, a header), in the dialect.
CONVENTIONS = r"Twists and screws are $[\omega; v]$ (angular part first); vectors are columns; angles in radians unless stated."

_LETTER = re.compile(r"^\(([a-z])\)\s*")


def points_text(x: float) -> str:
    """Points as printed everywhere: whole numbers bare, else the printable amount (halves, tenths).

    Examples
    --------
    >>> points_text(5), points_text(2.5), points_text(0.3), points_text(10 / 3)
    ('5', '2.5', '0.3', '3.33')
    """
    return f"{round(float(x), 2):g}"


@dataclass(frozen=True)
class PartSheet:
    """One part as every output shows it.

    Attributes
    ----------
    name : str
        The part's name, which graders key on (``J_s``).
    letter : str
        Its letter: the prompt's own "(b)", else its place (``"b"``).
    lettered : bool
        Whether the prompt starts with its letter.
    tag : str
        ``"(b)"`` in a problem of several parts, ``""`` in a one-part problem.
    symbol : str
        The answer's math symbol (LaTeX).
    prompt : str
        The prompt as written (dialect), letter included; ``body`` is the prompt without it.
    slot : Slot
        Kind, shape, points, tolerance and choices, as the student view has them.
    answer : Part or None
        The key, only on a sheet built from a key view.
    """

    name: str
    letter: str
    lettered: bool
    tag: str
    symbol: str
    prompt: str
    body: str
    slot: object
    answer: Part | None = None
    graded: str = ""  # the tolerance the course set for this part, in words ("to 3 significant figures"), else ""

    @property
    def points(self) -> str:
        return points_text(self.slot.points)

    @property
    def choices(self) -> tuple:
        return self.slot.choices

    @property
    def shape_words(self) -> str:
        """What to give, in words (notebooks, paper)."""
        return shape_words(self.slot)

    @property
    def typing_help(self) -> str:
        """How to type it into an online box, with the tolerance it is graded to."""
        return shape_help(self.slot)


@dataclass(frozen=True)
class ProblemSheet:
    """One problem as every output shows it: numbered from 1, its parts in order."""

    number: int
    title: str
    statement: str
    given: dict
    figure: Figure | None
    parts: tuple
    points_value: float
    type: str
    steps: tuple = ()
    seed: int | None = None
    keyed: bool = False  # built from a key view: parts carry their answers, and the steps are the worked solution
    credit: str = ""  # the course's credit for named mistakes, in words ("transposed 50%, degrees 50%"), else ""

    @property
    def points(self) -> str:
        return points_text(self.points_value)

    def label(self, part: PartSheet) -> str:
        """A part's printed label: ``"3(b)"``, or ``"3"`` in a one-part problem."""
        return f"{self.number}{part.tag}"

    @property
    def figure_alt(self) -> str:
        """What the figure shows, in words (for screen readers and broken images): the robot and its pose, each
        joint as the legend gives it, the frames drawn and a force arrow. No more than the picture prints.

        >>> from kinegrade.problems import generate
        >>> problem_sheet(generate("dh-to-poe", 1).student_view(), 1).figure_alt
        'Figure: RRP arm at home. J1: revolute; J2: revolute; J3: prismatic; frame 3 (home). Frames {0}, {1}, {2}, {3} drawn with their labelled axes.'
        """
        if self.figure is None:
            return ""
        from ..problems.figures.scene import scene

        sc = scene(self.figure)
        names = [label.sub for label in sc.labels if label.text in ("x", "y", "z") and label.sub]
        frames = list(dict.fromkeys(names))  # in drawing order, once each
        out = [f"Figure: {sc.title}", "; ".join(sc.key)]
        if frames:
            out.append("Frames " + ", ".join("{%s}" % f for f in frames) + " drawn with their labelled axes")
        if any(label.text == "F" for label in sc.labels):
            out.append("The tip force F is drawn as an arrow")
        return ". ".join(x for x in out if x) + "."


def without_conventions(statement: str) -> str:
    """``statement`` without the conventions sentence a problem carries (for a document whose cover states them).

    >>> without_conventions("Find S.\\n\\n" + CONVENTION_NOTE)
    'Find S.'
    """
    return re.sub(r"\s*" + re.escape(CONVENTION_NOTE) + r"\s*", "\n\n", statement).strip()


def problem_sheet(view, number: int, title: str | None = None, policy=None, conventions_stated: bool = False) -> ProblemSheet:
    """The sheet of one problem from a :class:`StudentView` (no answers) or a :class:`KeyView` (answers and steps).

    With the problem's :class:`~kinegrade.problems.policy.GradingPolicy`, the sheet says what the course set:
    each part's tolerance where the policy sets one (``graded``), and the credit for named mistakes. With
    ``conventions_stated`` (the document's cover or header states :data:`CONVENTIONS`), the statement leaves
    out the conventions sentence each problem otherwise carries.

    Examples
    --------
    >>> from kinegrade.problems import generate
    >>> sheet = problem_sheet(generate("workspace-planar", 1).with_points(5).student_view(), 2)
    >>> [(sheet.label(p), p.points, p.answer) for p in sheet.parts]
    [('2(a)', '2', None), ('2(b)', '1.5', None), ('2(c)', '1.5', None)]
    """
    key = view if isinstance(view, KeyView) else None
    if key is None and not isinstance(view, StudentView):
        raise TypeError(f"view: expected a StudentView or a KeyView; got {type(view).__name__}")
    student = key.student if key is not None else view
    parts = []
    several = len(student.slots) > 1
    for k, slot in enumerate(student.slots):
        m = _LETTER.match(slot.prompt)
        letter = m.group(1) if m else "abcdefghijklmnopqrstuvwxyz"[k]
        set_tolerance = (policy is not None and bool(set(policy.tolerance) & {slot.name, "*"})
                         and slot.kind not in (Kind.COUNT, Kind.CHOICE))
        parts.append(PartSheet(slot.name, letter, m is not None, f"({letter})" if several else "", symbol(slot.name),
                               slot.prompt, _LETTER.sub("", slot.prompt, count=1), slot,
                               key.part(slot.name) if key is not None else None,
                               slot.tolerance.words() if set_tolerance else ""))
    credit = ", ".join(f"{code} {share * 100:g}%" for code, share in sorted(policy.credit.items())) if policy else ""
    statement = without_conventions(student.statement) if conventions_stated else student.statement
    return ProblemSheet(number, title if title is not None else student.title, statement, dict(student.given),
                        student.figure, tuple(parts), student.points, student.type,
                        key.steps if key is not None else (), key.seed if key is not None else None, key is not None, credit)
