"""The pieces of a generated problem: answer parts, their mistakes and checks, steps, figures, points.

A problem's variant is an :class:`~kinegrade.problems.instance.Instance` made of these: each
:class:`Part` carries its key, :class:`~kinegrade.problems.tolerance.Tolerance`, named
:class:`Mistake` s, an :class:`IKCheck` for joint angles, and its points (a problem's points are
shared among its parts by :func:`~kinegrade.problems.points.split_points`, the one rule every output uses).

Everything is a frozen dataclass with a plain-JSON round trip (``to_dict`` /
``from_dict``): no NaN, no numpy scalars, arrays as nested lists. Answers are
2-D arrays; vectors are columns of shape (n, 1), as PrairieLearn expects.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from .diagnoses import DEFAULT_CREDIT, MISTAKE_CODES, check_credit
from .plain import array2d, plain
from .robots import Robot
from .tolerance import Tolerance, ToleranceMode


class Kind(StrEnum):
    """What an answer part is; the JSON form is the value (``"jacobian"``)."""

    MATRIX = "matrix"
    VECTOR = "vector"
    TRANSFORM = "transform"
    SCREW = "screw"
    TWIST = "twist"
    JACOBIAN = "jacobian"
    JOINT_ANGLES = "joint-angles"
    JOINT_ANGLE_SET = "joint-angle-set"
    SCALAR = "scalar"
    COUNT = "count"
    CHOICE = "choice"

    @property
    def is_number(self) -> bool:
        """Answered with one number (a scalar, a count or a choice's number)."""
        return self in (Kind.SCALAR, Kind.COUNT, Kind.CHOICE)

    @property
    def has_twist_rows(self) -> bool:
        """Six rows ordered [ω; v] (or [v; ω] for a geometric Jacobian)."""
        return self in (Kind.SCREW, Kind.TWIST, Kind.JACOBIAN)

    @property
    def is_angles(self) -> bool:
        """Joint values graded by forward kinematics."""
        return self in (Kind.JOINT_ANGLES, Kind.JOINT_ANGLE_SET)


KINDS = tuple(k.value for k in Kind)


class Frame(StrEnum):
    """The frame a screw, twist or Jacobian is expressed in."""

    SPACE = "space"
    BODY = "body"


@dataclass(frozen=True)
class Mistake:
    """A plausible wrong answer built from the instance, with its code and credit."""

    code: str
    answer: np.ndarray
    feedback: str = ""
    credit: float = 0.0

    def __post_init__(self):
        if self.code not in MISTAKE_CODES:
            raise ValueError(f"code: unknown mistake code {self.code!r}")
        object.__setattr__(self, "answer", array2d(self.answer))
        if not self.feedback:
            object.__setattr__(self, "feedback", MISTAKE_CODES[self.code])

    def to_dict(self) -> dict:
        return {"code": self.code, "answer": plain(self.answer), "feedback": self.feedback, "credit": self.credit}

    @classmethod
    def from_dict(cls, d: dict) -> "Mistake":
        return cls(d["code"], np.array(d["answer"], dtype=float), d["feedback"], float(d["credit"]))


@dataclass(frozen=True)
class Choice:
    """One option of a choice part. ``number`` is what is printed beside it and what the grader accepts."""

    number: int
    text: str

    def to_dict(self) -> dict:
        return {"number": self.number, "text": self.text}

    @classmethod
    def from_dict(cls, d: dict) -> "Choice":
        return cls(int(d["number"]), str(d["text"]))


def numbered(*texts, start=1) -> tuple:
    """Choices numbered from ``start``, in order.

    Examples
    --------
    >>> numbered("no", "yes", start=0)
    (Choice(number=0, text='no'), Choice(number=1, text='yes'))
    """
    return tuple(Choice(start + k, t) for k, t in enumerate(texts))


@dataclass(frozen=True, eq=False)
class IKCheck:
    """How joint angles are graded: by forward kinematics against a target pose.

    Attributes
    ----------
    S : ndarray, shape (6, n), space screws [ω; v]
    M : ndarray, shape (4, 4), home pose
    T_target : ndarray, shape (4, 4), the pose to reach
    revolute : tuple of bool, which joints wrap modulo 2π
    position_only : bool, grade the tool position only (planar position targets)
    omega_tol, position_tol : float, rotation error (rad) and position error accepted
    """

    S: np.ndarray
    M: np.ndarray
    T_target: np.ndarray
    revolute: tuple
    position_only: bool = False
    omega_tol: float = 1e-2
    position_tol: float = 1e-2

    def __post_init__(self):
        for name in ("S", "M", "T_target"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "revolute", tuple(bool(x) for x in self.revolute))
        if self.S.ndim != 2 or self.S.shape[0] != 6 or len(self.revolute) != self.S.shape[1]:
            raise ValueError(f"IKCheck: S must be 6×n with one revolute flag per column; got {self.S.shape}, {len(self.revolute)} flags")

    @property
    def n(self) -> int:
        return self.S.shape[1]

    def to_dict(self) -> dict:
        return {"type": "ik-fk", "S": plain(self.S), "M": plain(self.M), "T_target": plain(self.T_target),
                "revolute": list(self.revolute), "position_only": self.position_only,
                "tolerance": {"omega": self.omega_tol, "position": self.position_tol}}

    @classmethod
    def from_dict(cls, d: dict) -> "IKCheck":
        if d.get("type") != "ik-fk":
            raise ValueError(f"check: expected an 'ik-fk' check; got {d.get('type')!r}")
        tol = d.get("tolerance", {})
        return cls(d["S"], d["M"], d["T_target"], tuple(d["revolute"]), bool(d.get("position_only", False)),
                   float(tol.get("omega", 1e-2)), float(tol.get("position", 1e-2)))


@dataclass(frozen=True)
class Step:
    """One named step of a worked solution.

    Attributes
    ----------
    title : str
        What the step computes, in words ("Joint 2: screw axis").
    latex : str
        The step as display math.
    value : ndarray or float or None
        The exact value shown (not serialized; for tests and ``kinegrade solve``).
    """

    title: str
    latex: str
    value: object = field(default=None, compare=False)

    def to_dict(self) -> dict:
        return {"title": self.title, "latex": self.latex}

    @classmethod
    def from_dict(cls, d: dict) -> "Step":
        return cls(d["title"], d["latex"])


@dataclass(frozen=True)
class Part:
    """One answer blank of a problem.

    Attributes
    ----------
    name : str
        Identifier, a frame-named variable where there is one (``T_sb``, ``J_s``).
    prompt : str
        What the student is asked, with LaTeX math.
    kind : Kind
    answer : ndarray, 2-D
        The key; vectors are (n, 1); a joint-angle-set holds one solution per column;
        a choice holds the number of the right :class:`Choice`.
    tolerance : Tolerance
    mistakes : tuple of Mistake
    points : float
    check : IKCheck or None
        Joint angles are graded by forward kinematics against it.
    shape_policy : str
        What to do with a row typed for a column: ``"accept"``, ``"feedback"`` or ``"reject"``.
    choices : tuple of Choice
        For ``Kind.CHOICE``: the options, each with the number printed beside it.
    partial : str
        Partial credit: ``"none"``, per ``"column"`` or per ``"entry"``.
    credit : dict
        The share of the points each diagnosis earns, as the course set it (mistake code → share in [0, 1]);
        a diagnosis not named earns its :data:`DEFAULT_CREDIT` (nothing, for most).
    periodic : tuple of bool
        Which rows are joint angles, right modulo 2π (``angle-wrapped``), for a vector that is not an IK answer.
    """

    name: str
    prompt: str
    kind: Kind
    answer: np.ndarray
    tolerance: Tolerance = field(default_factory=Tolerance)
    mistakes: tuple = ()
    points: float = 1.0
    check: IKCheck | None = None
    shape_policy: str = "feedback"
    choices: tuple = ()
    partial: str = "none"
    credit: dict = field(default_factory=dict)
    periodic: tuple = ()

    def __post_init__(self):
        try:
            object.__setattr__(self, "kind", Kind(self.kind))
        except ValueError:
            raise ValueError(f"kind: expected one of {KINDS}; got {self.kind!r}") from None
        if self.shape_policy not in ("accept", "feedback", "reject"):
            raise ValueError(f"shape_policy: expected accept, feedback or reject; got {self.shape_policy!r}")
        if self.partial not in ("none", "column", "entry"):
            raise ValueError(f"partial: expected none, column or entry; got {self.partial!r}")
        if self.check is not None and not isinstance(self.check, IKCheck):
            raise ValueError(f"check: expected an IKCheck; got {type(self.check).__name__}")
        object.__setattr__(self, "answer", array2d(self.answer))
        object.__setattr__(self, "mistakes", tuple(self.mistakes))
        choices = tuple(c if isinstance(c, Choice) else Choice.from_dict(c) for c in self.choices)
        object.__setattr__(self, "choices", choices)
        if self.kind == Kind.CHOICE:
            numbers = [c.number for c in choices]
            if not choices or len(set(numbers)) != len(numbers):
                raise ValueError(f"choices: a choice part needs options with distinct numbers; got {numbers}")
            if self.answer.shape != (1, 1) or self.answer[0, 0] not in numbers:
                raise ValueError(f"answer: a choice part's answer is the number of one of its choices {numbers}; got {self.answer.tolist()}")
        elif choices:
            raise ValueError(f"choices: only choice parts have choices; {self.name} is a {self.kind.value}")
        object.__setattr__(self, "credit", check_credit("credit", self.credit))
        object.__setattr__(self, "periodic", tuple(bool(x) for x in self.periodic))
        if self.periodic and (len(self.periodic) != self.answer.shape[0] or self.answer.shape[1] != 1):
            raise ValueError(f"periodic: expected one flag per row of a column answer ({self.answer.shape[0]}); "
                             f"got {len(self.periodic)}")

    def credit_for(self, code: str) -> float:
        """The share of the points the diagnosis ``code`` earns (the course's, else the default)."""
        return self.credit.get(code, DEFAULT_CREDIT.get(code, 0.0))

    def choice(self, number) -> Choice | None:
        """The choice printed with ``number``, or None."""
        return next((c for c in self.choices if c.number == number), None)

    def to_dict(self) -> dict:
        d = {
            "name": self.name,
            "prompt": self.prompt,
            "kind": self.kind.value,
            "answer": plain(self.answer),
            "tolerance": self.tolerance.to_dict(),
            "mistakes": [m.to_dict() for m in self.mistakes],
            "points": self.points,
            "check": self.check.to_dict() if self.check is not None else None,
            "shape_policy": self.shape_policy,
            "choices": [c.to_dict() for c in self.choices],
            "partial": self.partial,
        }
        if self.credit:  # written only when set, so a part without a course policy keeps its bytes
            d["credit"] = dict(sorted(self.credit.items()))
        if self.periodic:
            d["periodic"] = list(self.periodic)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Part":
        check = IKCheck.from_dict(d["check"]) if d.get("check") else None
        return cls(
            d["name"], d["prompt"], Kind(d["kind"]), np.array(d["answer"], dtype=float),
            Tolerance.from_dict(d["tolerance"]), tuple(Mistake.from_dict(m) for m in d["mistakes"]),
            float(d["points"]), check, d.get("shape_policy", "feedback"),
            tuple(Choice.from_dict(c) for c in d.get("choices", ())), d.get("partial", "none"), dict(d.get("credit", {})),
            tuple(d.get("periodic", ())),
        )


@dataclass(frozen=True, eq=False)
class Figure:
    """What to draw: a :class:`~kinegrade.problems.robots.Robot` at joint values ``q`` (home when None).

    ``force`` is a tip force to draw, [fx, fy, fz] in the frame named by ``force_frame``. With
    ``coordinates=False`` the legend names joints and frames but prints no axis, point or position: for
    types where the geometry is asked (the screws and home pose of ``dh-to-poe``, a workspace radius) or
    where the forward kinematics at the drawn configuration is a step (``joint-rates``, ...).
    """

    robot: Robot
    q: tuple | None = None
    force: tuple | None = None
    force_frame: str = ""
    coordinates: bool = True
    tool_name: str = "t"  # the name the statement gives a DH chain's tool frame ({3} in Craig's planar examples)

    def __post_init__(self):
        if not isinstance(self.robot, Robot):
            raise ValueError(f"robot: expected a Robot (Robot.from_dict reads its JSON); got {type(self.robot).__name__}")
        if self.q is not None and self.coordinates:  # the joints' places at q are the forward-kinematics step
            raise ValueError("coordinates: a figure drawn at given joint values prints no position; "
                             "expected coordinates=False with q set")

    def to_dict(self) -> dict:
        return {"robot": plain(self.robot.to_dict()), "q": None if self.q is None else plain(list(self.q)),
                "force": None if self.force is None else plain(list(self.force)), "force_frame": self.force_frame,
                "coordinates": self.coordinates, "tool_name": self.tool_name}

    @classmethod
    def from_dict(cls, d: dict) -> "Figure":
        q = None if d.get("q") is None else tuple(d["q"])
        # A key written before figures at q stopped printing positions is read as they are drawn now.
        coordinates = bool(d.get("coordinates", True)) and q is None
        return cls(Robot.from_dict(d["robot"]), q, None if d.get("force") is None else tuple(d["force"]),
                   d.get("force_frame", ""), coordinates, str(d.get("tool_name", "t")))


# --- building parts ------------------------------------------------------------------------

def column(v) -> np.ndarray:
    """A vector as an (n, 1) column."""
    return np.asarray(v, dtype=float).reshape(-1, 1) + 0.0


def tolerance_for(kind, answer) -> Tolerance:
    """PrairieLearn relabs: each entry within 1% of the key, or within an absolute floor for its zeros.

    The floor is what a student may round an entry to (±0.005: two decimals), the same for
    every entry, so the small entries of a matrix with large ones are held to it too. Joint
    angles: 1% or ±0.01 rad. Counts and choices: exact.
    """
    kind = Kind(kind)
    if kind in (Kind.CHOICE, Kind.COUNT):
        return Tolerance(ToleranceMode.RELABS, 0.0, 0.1)
    if kind.is_angles:
        return Tolerance(ToleranceMode.RELABS, 1e-2, 1e-2)
    return Tolerance(ToleranceMode.RELABS, 1e-2, 5e-3)


def part(name, prompt, kind, answer, mistakes=(), points=1.0, **kw) -> Part:
    """A :class:`Part` with the default tolerance of its kind; ``None`` mistakes are dropped.

    Floating-point noise in the key (|x| < 1e-12, a determinant that is 2e-16) is written as the 0 it is.
    """
    answer = np.asarray(answer, dtype=float)
    answer = np.where(np.abs(answer) < 1e-12, 0.0, answer) + 0.0
    if answer.ndim == 1:
        answer = column(answer)
    elif answer.ndim == 0:
        answer = answer.reshape(1, 1)
    tol = kw.pop("tolerance", None) or tolerance_for(kind, answer)
    return Part(name, prompt, Kind(kind), answer, tol, tuple(m for m in mistakes if m is not None), points, **kw)
