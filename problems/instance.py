"""A problem's variant and its two views.

An :class:`Instance` is one variant of a problem type: the given data, the
statement, the answer parts (each with its key, tolerance and named mistakes),
the worked steps and a figure. Writers never walk it directly:

- :meth:`Instance.student_view` is what a student may receive: the statement, the
  given data, the figure and the answer slots (name, prompt, kind, shape, points,
  choices). It is built *by construction* without answers, mistakes or steps, and
  every student-facing writer (notebook workbooks, the PrairieLearn question panel,
  exams, handouts) takes only a :class:`StudentView`.
- :meth:`Instance.key_view` adds the answers and the worked steps, for keys.

Like the parts (:mod:`.model`), an instance has a plain-JSON round trip with canonical bytes.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

from .figures.scene import Scene, scene
from .model import Figure, Kind, Part, Step, Tolerance, plain
from .points import split_points


def _named(items, name: str, what: str):
    """The item called ``name`` (a part or a slot); a KeyError naming the ones there are."""
    for item in items:
        if item.name == name:
            return item
    raise KeyError(f"no {what} named {name!r}; {what}s are {[item.name for item in items]}")


@dataclass(frozen=True)
class Slot:
    """An answer blank as a student sees it: no key, no mistakes.

    ``rows`` and ``columns`` give the answer's shape; ``columns`` is None for a set of
    solutions (their number is part of the answer).
    """

    name: str
    prompt: str
    kind: Kind
    rows: int
    columns: int | None
    points: float
    tolerance: Tolerance
    choices: tuple = ()

    def to_dict(self) -> dict:
        return {"name": self.name, "prompt": self.prompt, "kind": self.kind.value, "rows": self.rows,
                "columns": self.columns, "points": self.points, "tolerance": self.tolerance.to_dict(),
                "choices": [c.to_dict() for c in self.choices]}


@dataclass(frozen=True)
class StudentView:
    """What a student may receive of an instance: statement, given data, figure and answer slots.

    It holds no answer, mistake, step, seed or option: nothing from which the key follows. Its figure is
    the drawn :class:`~kinegrade.problems.figures.scene.Scene` (lines, markers and labels in canvas
    pixels), not the robot: a robot's home pose or joint axes may be what the problem asks.
    """

    type: str
    title: str
    topic: str
    statement: str
    given: dict
    figure: Scene | None
    slots: tuple

    def slot(self, name: str) -> Slot:
        return _named(self.slots, name, "slot")

    @property
    def points(self) -> float:
        return float(sum(s.points for s in self.slots))

    def to_dict(self) -> dict:
        return {"type": self.type, "title": self.title, "topic": self.topic, "statement": self.statement,
                "given": plain(self.given), "figure": self.figure.to_dict() if self.figure else None,
                "slots": [s.to_dict() for s in self.slots]}


@dataclass(frozen=True)
class KeyView:
    """What a key shows: the student view, and for each slot its part (answer, mistakes), and the steps."""

    student: StudentView
    parts: tuple
    steps: tuple
    seed: int

    def part(self, name: str) -> Part:
        return _named(self.parts, name, "part")


@dataclass(frozen=True)
class Instance:
    """One generated variant of a problem type.

    Attributes
    ----------
    type : str
        The problem type id (``"jacobian-space"``).
    seed : int
    options : dict
        The options it was generated with (after defaults).
    given : dict
        The given data, exactly what a student receives, JSON-safe, with frame-named keys
        (``S``, ``M``, ``theta``, ``theta_dot``, ``theta0``, ``T_sd``, ``dh``, ...). Never an
        asked part: generation refuses a variant whose given data equals an answer.
    statement : str
        The problem text: Markdown with LaTeX math (:mod:`kinegrade.problems.text`).
    parts : tuple of Part
    steps : tuple of Step
        The worked solution.
    figure : Figure or None
    title : str
    topic : str
    """

    type: str
    seed: int
    options: dict
    given: dict
    statement: str
    parts: tuple
    steps: tuple = ()
    figure: Figure | None = None
    title: str = ""
    topic: str = ""

    def part(self, name: str) -> Part:
        return _named(self.parts, name, "part")

    @property
    def points(self) -> float:
        return float(sum(p.points for p in self.parts))

    def with_points(self, points: float) -> "Instance":
        """The instance worth ``points`` in all, shared among its parts by :func:`~.points.split_points`.

        Every output that scores a problem (notebooks, Gradescope, PrairieLearn, ``grade-answers``,
        Moodle, paper) takes its instance from here, so a part is worth the same everywhere.

        Examples
        --------
        >>> from kinegrade.problems import generate
        >>> [p.points for p in generate("workspace-planar", 1).with_points(5).parts]
        [2.0, 1.5, 1.5]
        """
        shares = split_points(points, len(self.parts))
        return replace(self, parts=tuple(replace(p, points=x) for p, x in zip(self.parts, shares)))

    def student_view(self) -> StudentView:
        """The statement, given data, figure and answer slots; nothing of the key."""
        slots = tuple(
            Slot(p.name, p.prompt, p.kind, p.answer.shape[0],
                 None if p.kind == Kind.JOINT_ANGLE_SET else p.answer.shape[1], p.points, p.tolerance, p.choices)
            for p in self.parts)
        figure = None if self.figure is None else scene(self.figure)
        return StudentView(self.type, self.title, self.topic, self.statement, dict(self.given), figure, slots)

    def key_view(self) -> KeyView:
        """The student view with the answers, their mistakes and the worked steps."""
        return KeyView(self.student_view(), self.parts, self.steps, self.seed)

    def to_dict(self) -> dict:
        return {
            "type": self.type,
            "seed": self.seed,
            "options": plain(self.options),
            "given": plain(self.given),
            "statement": self.statement,
            "parts": [p.to_dict() for p in self.parts],
            "steps": [s.to_dict() for s in self.steps],
            "figure": self.figure.to_dict() if self.figure is not None else None,
            "title": self.title,
            "topic": self.topic,
        }

    def to_json(self) -> str:
        """Canonical JSON: sorted keys, so the same instance always gives the same bytes."""
        return json.dumps(self.to_dict(), sort_keys=True, ensure_ascii=False, allow_nan=False, indent=1)

    @classmethod
    def from_dict(cls, d: dict) -> "Instance":
        return cls(
            d["type"], int(d["seed"]), dict(d["options"]), dict(d["given"]), d["statement"],
            tuple(Part.from_dict(p) for p in d["parts"]),
            tuple(Step.from_dict(s) for s in d.get("steps", ())),
            Figure.from_dict(d["figure"]) if d.get("figure") else None, d.get("title", ""), d.get("topic", ""),
        )
