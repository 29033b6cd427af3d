"""The data model of a generated problem: an instance, its parts, tolerances and named mistakes.

Everything here is a frozen dataclass with a plain-JSON round trip
(``to_dict``/``from_dict``): no NaN, no numpy scalars, arrays as nested lists.
Answers are 2-D arrays; vectors are columns of shape (n, 1), as PrairieLearn
expects.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

KINDS = (
    "matrix",
    "vector",
    "transform",
    "screw",
    "twist",
    "jacobian",
    "joint-angles",
    "joint-angle-set",
    "scalar",
    "choice",
)

#: The mistake codes the grader knows (MISSION.md), each with its default feedback.
MISTAKE_CODES = {
    "twist-order-swapped": "Your rows are ordered [v; ω] (linear part first); the question uses [ω; v] (angular part first), or the other way round.",
    "space-body-swapped": "This is the body-frame answer; the question asks for the space frame (or the other way round).",
    "transposed": "Your matrix is the transpose of the answer.",
    "inverse": "Your transform is the inverse of the answer (T⁻¹ instead of T).",
    "degrees": "These angles look like degrees; the question expects radians.",
    "sign-flipped": "Your answer has the opposite sign: check the direction of the axis or of the rotation.",
    "product-order": "The exponentials are multiplied in the wrong order.",
    "missing-home": "The home pose M is missing from your product of exponentials.",
    "row-vector": "You typed a row; the answer is a column vector, typed [[a], [b], ...] or [a; b; ...].",
    "dh-convention-swapped": "This is the answer for the other DH convention (standard vs modified/Craig).",
    "geometric-vs-space-jacobian": "This is the geometric Jacobian [v; ω] at the tool; the question asks for the space Jacobian [ω; v] (or the other way round).",
    "wrong-columns": "Some columns of your Jacobian are wrong.",
    "insufficient-precision": "Your answer is close but not within the tolerance: give more digits.",
    "other-ik-branch": "This is a valid solution, on another branch than the one asked for.",
    "angle-wrapped": "Your angles differ from the answer by multiples of 2π.",
}


def _plain(x):
    """JSON-safe plain Python: arrays → nested lists of float, numpy scalars → float/int."""
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        if not math.isfinite(v):
            raise ValueError(f"refusing to serialize a non-finite number {v!r}")
        return 0.0 if v == 0 else v
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, bool) or x is None or isinstance(x, (int, str)):
        return x
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    raise TypeError(f"cannot serialize {type(x).__name__}")


def _array2d(x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(-1, 1)
    a = a + 0.0
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Tolerance:
    """How a part is compared, with PrairieLearn's semantics.

    ``relabs``: |x − y| ≤ atol + rtol·|y|. ``sigfig``/``decdig``: within ±0.51
    of the last of ``digits`` significant figures / decimal digits.
    """

    mode: str = "relabs"
    rtol: float = 1e-2
    atol: float = 1e-8
    digits: int = 2

    def to_dict(self) -> dict:
        return {"mode": self.mode, "rtol": self.rtol, "atol": self.atol, "digits": self.digits}

    @classmethod
    def from_dict(cls, d: dict) -> "Tolerance":
        return cls(d["mode"], float(d["rtol"]), float(d["atol"]), int(d["digits"]))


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
        object.__setattr__(self, "answer", _array2d(self.answer))
        if not self.feedback:
            object.__setattr__(self, "feedback", MISTAKE_CODES[self.code])

    def to_dict(self) -> dict:
        return {"code": self.code, "answer": _plain(self.answer), "feedback": self.feedback, "credit": self.credit}

    @classmethod
    def from_dict(cls, d: dict) -> "Mistake":
        return cls(d["code"], np.array(d["answer"], dtype=float), d["feedback"], float(d["credit"]))


@dataclass(frozen=True)
class Part:
    """One answer blank of a problem.

    Attributes
    ----------
    name : str
        Identifier, a frame-named variable where there is one (``T_sb``, ``J_s``).
    prompt : str
        What the student is asked, with LaTeX math.
    kind : str
        One of :data:`KINDS`.
    answer : ndarray, 2-D
        The key; vectors are (n, 1); a joint-angle-set holds one solution per column.
    tolerance : Tolerance
    mistakes : tuple of Mistake
    points : float
    check : dict or None
        A property check the grader applies instead of (or besides) comparing to
        ``answer``: ``{"type": "ik-fk", ...}`` grades joint angles by forward kinematics.
    shape_policy : str
        What to do with a row typed for a column: ``"accept"``, ``"feedback"`` or ``"reject"``.
    choices : tuple of str
        For ``kind="choice"``: the options; ``answer`` holds the index of the right one.
    partial : str
        Partial credit: ``"none"``, per ``"column"`` or per ``"entry"``.
    """

    name: str
    prompt: str
    kind: str
    answer: np.ndarray
    tolerance: Tolerance = field(default_factory=Tolerance)
    mistakes: tuple = ()
    points: float = 1.0
    check: dict | None = None
    shape_policy: str = "feedback"
    choices: tuple = ()
    partial: str = "none"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"kind: expected one of {KINDS}; got {self.kind!r}")
        if self.shape_policy not in ("accept", "feedback", "reject"):
            raise ValueError(f"shape_policy: expected accept, feedback or reject; got {self.shape_policy!r}")
        if self.partial not in ("none", "column", "entry"):
            raise ValueError(f"partial: expected none, column or entry; got {self.partial!r}")
        object.__setattr__(self, "answer", _array2d(self.answer))
        object.__setattr__(self, "mistakes", tuple(self.mistakes))
        object.__setattr__(self, "choices", tuple(self.choices))

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "prompt": self.prompt,
            "kind": self.kind,
            "answer": _plain(self.answer),
            "tolerance": self.tolerance.to_dict(),
            "mistakes": [m.to_dict() for m in self.mistakes],
            "points": self.points,
            "check": _plain(self.check) if self.check is not None else None,
            "shape_policy": self.shape_policy,
            "choices": list(self.choices),
            "partial": self.partial,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Part":
        return cls(
            d["name"], d["prompt"], d["kind"], np.array(d["answer"], dtype=float),
            Tolerance.from_dict(d["tolerance"]), tuple(Mistake.from_dict(m) for m in d["mistakes"]),
            float(d["points"]), d.get("check"), d.get("shape_policy", "feedback"), tuple(d.get("choices", ())),
            d.get("partial", "none"),
        )


@dataclass(frozen=True)
class WorkStep:
    """A worked-solution step as stored with an instance (title and LaTeX)."""

    title: str
    latex: str

    def to_dict(self) -> dict:
        return {"title": self.title, "latex": self.latex}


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
    params : dict
        The given data, JSON-safe, with the standard keys where they apply:
        ``robot`` ({"joints", "S", "B", "M"} or {"joints", "dh", "convention"}),
        ``theta``, ``theta_dot``, ``theta0``, ``T_target``, ``V``, ``F``.
    statement : str
        The problem text with LaTeX math.
    parts : tuple of Part
    steps : tuple of WorkStep
        The worked solution.
    figure : dict or None
        What to draw (a robot description), rendered by :mod:`kinegrade.problems.figures`.
    title : str
    topic : str
    """

    type: str
    seed: int
    options: dict
    params: dict
    statement: str
    parts: tuple
    steps: tuple = ()
    figure: dict | None = None
    title: str = ""
    topic: str = ""

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(f"no part named {name!r}; parts are {[p.name for p in self.parts]}")

    def to_dict(self) -> dict:
        return {
            "type": self.type,
            "seed": self.seed,
            "options": _plain(self.options),
            "params": _plain(self.params),
            "statement": self.statement,
            "parts": [p.to_dict() for p in self.parts],
            "steps": [s.to_dict() for s in self.steps],
            "figure": _plain(self.figure) if self.figure is not None else None,
            "title": self.title,
            "topic": self.topic,
        }

    def to_json(self) -> str:
        """Canonical JSON: sorted keys, so the same instance always gives the same bytes."""
        return json.dumps(self.to_dict(), sort_keys=True, ensure_ascii=False, allow_nan=False, indent=1)

    @classmethod
    def from_dict(cls, d: dict) -> "Instance":
        return cls(
            d["type"], int(d["seed"]), dict(d["options"]), dict(d["params"]), d["statement"],
            tuple(Part.from_dict(p) for p in d["parts"]),
            tuple(WorkStep(s["title"], s["latex"]) for s in d.get("steps", ())),
            d.get("figure"), d.get("title", ""), d.get("topic", ""),
        )
