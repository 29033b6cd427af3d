"""Grading one answer part, and a whole instance.

A part carries its key, tolerance, named mistakes (wrong answers built from the
instance) and, for joint angles, a forward-kinematics check. The grader reads
the submission, reconciles its shape with the part's policy, compares like
PrairieLearn, and when the answer is wrong finds which named mistake it is,
so the feedback says what went wrong instead of guessing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import pi

import numpy as np

from .. import reference as ref
from ..problems.model import MISTAKE_CODES, Part

from .compare import entries_ok
from .parse import FormatError, parse_matrix

SIX_ROW_KINDS = ("screw", "twist", "jacobian")
ANGLE_KINDS = ("joint-angles",)
#: How much looser than the tolerance an answer may be to count as "insufficient precision".
PRECISION_FACTOR = 10.0


@dataclass(frozen=True)
class Grade:
    """The grade of one part.

    Attributes
    ----------
    score : float in [0, 1]
    feedback : str
        One or two sentences for the student.
    diagnosis : str or None
        A mistake code (see ``kinegrade.problems.model.MISTAKE_CODES``) or None.
    format_error : str or None
        Why the input could not be read; such a submission is invalid, not wrong.
    details : dict
        Per entry / column / solution results.
    """

    score: float
    feedback: str
    diagnosis: str | None = None
    format_error: str | None = None
    details: dict = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        return self.format_error is None

    def to_dict(self) -> dict:
        return {"score": self.score, "feedback": self.feedback, "diagnosis": self.diagnosis,
                "format_error": self.format_error, "details": self.details}


@dataclass(frozen=True)
class Key:
    """A part prepared for grading (arrays converted once)."""

    name: str
    kind: str
    answer: np.ndarray
    tol: tuple  # (mode, rtol, atol, digits)
    mistakes: tuple  # (code, answer, feedback, credit)
    check: dict | None
    shape_policy: str
    choices: tuple
    partial: str
    points: float


def prepare(part) -> Key:
    """A :class:`Key` from a Part (or its dict), for grading many submissions fast."""
    if isinstance(part, Key):
        return part
    if isinstance(part, dict):
        part = Part.from_dict(part)
    t = part.tolerance
    mistakes = tuple((m.code, np.asarray(m.answer, float), m.feedback, float(m.credit)) for m in part.mistakes)
    return Key(part.name, part.kind, np.asarray(part.answer, float), (t.mode, t.rtol, t.atol, t.digits), mistakes,
               part.check, part.shape_policy, tuple(part.choices), getattr(part, "partial", "none"), float(part.points))


def _ok(value, answer, tol, factor=1.0):
    mode, rtol, atol, digits = tol
    if mode == "relabs":
        return entries_ok(value, answer, mode, rtol * factor, atol * factor, digits)
    return entries_ok(value, answer, mode, rtol, atol, digits - (1 if factor > 1 else 0))


def _shape(a):
    return "×".join(str(x) for x in a.shape)


def _fmt_cols(cols):
    cols = [c + 1 for c in cols]
    return ("column " if len(cols) == 1 else "columns ") + ", ".join(map(str, cols[:-1])) + (" and " if len(cols) > 1 else "") + str(cols[-1])


def _reconcile(key: Key, value: np.ndarray):
    """(value, note, diagnosis, rejected) after applying the part's shape policy."""
    want = key.answer.shape
    if value.shape == want or key.kind == "joint-angle-set":
        return value, None, None, False
    if 1 in want and value.shape == want[::-1]:
        if key.shape_policy == "reject":
            return value, MISTAKE_CODES["row-vector"], "row-vector", True
        note = None if key.shape_policy == "accept" else "You typed a row; this answer is a column, typed [[a], [b], ...] or [a; b; ...]."
        return value.T, note, None if key.shape_policy == "accept" else "row-vector", False
    if key.kind == "transform" and want == (4, 4) and value.shape == (3, 4):
        if key.shape_policy == "reject":
            return value, "A homogeneous transform is 4×4: include the bottom row [0, 0, 0, 1].", None, True
        note = None if key.shape_policy == "accept" else "A homogeneous transform is 4×4; the bottom row [0, 0, 0, 1] was added for you."
        return np.vstack([value, [0.0, 0.0, 0.0, 1.0]]), note, None, False
    return value, None, None, False


def _generic_mistakes(key: Key):
    """Wrong answers the grader can build from the key alone (when the part did not name them)."""
    named = {code for code, *_ in key.mistakes}
    a = key.answer
    out = []
    if "sign-flipped" not in named:
        out.append(("sign-flipped", -a, MISTAKE_CODES["sign-flipped"], 0.0))
    if a.shape[0] == a.shape[1] and a.shape[0] > 1 and "transposed" not in named:
        out.append(("transposed", a.T, MISTAKE_CODES["transposed"], 0.0))
    if key.kind in SIX_ROW_KINDS and a.shape[0] == 6 and "twist-order-swapped" not in named:
        out.append(("twist-order-swapped", np.vstack([a[3:], a[:3]]), MISTAKE_CODES["twist-order-swapped"], 0.0))
    if key.kind in ANGLE_KINDS and "degrees" not in named:
        out.append(("degrees", np.degrees(a), MISTAKE_CODES["degrees"], 0.0))
    return out


def _round_sig(a, k):
    with np.errstate(divide="ignore"):
        mag = np.floor(np.log10(np.where(a == 0, 1.0, np.abs(a))))
    scale = 10.0 ** (k - 1 - mag)
    return np.round(a * scale) / scale


def _is_rounded_key(value, key) -> bool:
    """Whether ``value`` is the key rounded to 1–3 decimals or significant figures (too few digits)."""
    tol = 1e-9 * max(1.0, float(np.abs(key).max()))
    for k in (1, 2, 3):
        if np.abs(value - np.round(key, k)).max() <= tol or np.abs(value - _round_sig(key, k)).max() <= tol:
            return True
    return False


def _with_note(text, note):
    return f"{text} {note}" if note else text


def grade(part, submission, credit=None) -> Grade:
    """Grade one submission (a string as typed, or an array-like) for one part.

    Parameters
    ----------
    part : Part, its dict, or a prepared Key
    submission : str or array-like
    credit : dict, optional
        Credit per mistake code, overriding the part's (default 0, and 1 for a
        valid other IK branch or wrapped angles).

    Returns
    -------
    Grade

    Examples
    --------
    >>> from kinegrade.problems.model import Part, Mistake
    >>> p = Part("V_s", "?", "twist", [[0], [0], [1], [1], [2], [0]])
    >>> grade(p, "[0; 0; 1; 1; 2; 0]").score
    1.0
    >>> g = grade(p, "[[1], [2], [0], [0], [0], [1]]")
    >>> g.score, g.diagnosis
    (0.0, 'twist-order-swapped')
    >>> grade(p, "[0, 0, 1,").format_error is not None
    True
    """
    key = prepare(part)
    credit = credit or {}
    try:
        value = parse_matrix(submission).value
    except FormatError as exc:
        msg = f"Could not read your answer: {exc}."
        return Grade(0.0, msg, None, str(exc), {})
    if key.kind == "choice":
        return _grade_choice(key, value)
    value, note, note_code, rejected = _reconcile(key, value)
    if rejected:
        return Grade(0.0, note, note_code, None, {"shape": _shape(value)})
    if key.check and key.check.get("type") == "ik-fk":
        if key.kind == "joint-angle-set":
            return _grade_ik_set(key, value, note)
        return _grade_ik(key, value, note, note_code, credit)
    return _grade_values(key, value, note, note_code, credit)


def _grade_choice(key, value):
    if value.shape != (1, 1):
        return Grade(0.0, "Give one number: the number of your choice.", None, "expected one number", {})
    chosen = value[0, 0]
    right = key.answer[0, 0]
    if chosen == right:
        return Grade(1.0, "Correct.", None, None, {})
    if key.choices and not (chosen.is_integer() and 0 <= chosen < len(key.choices)):
        return Grade(0.0, f"Choose one of 0 to {len(key.choices) - 1}.", None, f"{chosen:g} is not one of the choices", {})
    return Grade(0.0, "Not correct.", None, None, {"chosen": float(chosen)})


def _grade_values(key, value, note, note_code, credit):
    a = key.answer
    if value.shape != a.shape:
        for code, wrong, fb, cr in key.mistakes + tuple(_generic_mistakes(key)):
            if wrong.shape == value.shape and _ok(value, wrong, key.tol).all():
                return Grade(credit.get(code, cr), fb, code, None, {"shape": _shape(value)})
        return Grade(0.0, _with_note(f"Expected a {_shape(a)} matrix; your answer is {_shape(value)}.", note), note_code, None,
                     {"shape": _shape(value), "expected_shape": _shape(a)})
    ok = _ok(value, a, key.tol)
    details = {"entries": ok.tolist()}
    if ok.all():
        return Grade(1.0, _with_note("Correct.", note), note_code, None, details)
    for code, wrong, fb, cr in key.mistakes + tuple(_generic_mistakes(key)):
        if wrong.shape == value.shape and _ok(value, wrong, key.tol).all():
            return Grade(credit.get(code, cr), _with_note(fb, note), code, None, details)
    if _ok(value, a, key.tol, PRECISION_FACTOR).all() or _is_rounded_key(value, a):
        return Grade(credit.get("insufficient-precision", 0.0),
                     _with_note(MISTAKE_CODES["insufficient-precision"], note), "insufficient-precision", None, details)
    columns = ok.all(axis=0)
    details["columns"] = columns.tolist()
    if key.partial == "entry":
        score = float(ok.mean())
    elif key.partial == "column":
        score = float(columns.mean())
    else:
        score = 0.0
    if a.shape[1] > 1 and columns.any():
        wrong = [int(c) for c in np.flatnonzero(~columns)]
        fb = f"{_fmt_cols(wrong).capitalize()} of your {'Jacobian' if key.kind == 'jacobian' else 'matrix'} {'is' if len(wrong) == 1 else 'are'} wrong; the others are right."
        return Grade(score, _with_note(fb, note), "wrong-columns", None, details | {"wrong_columns": wrong})
    right = int(ok.sum())
    fb = "Not correct." + (f" {right} of {ok.size} entries match." if ok.size > 1 and right else "")
    return Grade(score, _with_note(fb, note), note_code, None, details)


def _pose_match(check, theta):
    """(matches, rotation error, position error) of FK(θ) against the target."""
    S, M, T = check["_S"], check["_M"], check["_T"]
    Tq = ref.fk_space(S, M, theta)
    R = Tq[:3, :3].T @ T[:3, :3]
    w_err = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    p_err = float(np.linalg.norm(Tq[:3, 3] - T[:3, 3]))
    tol = check.get("tolerance", {"omega": 1e-2, "position": 1e-2})
    good = p_err <= tol["position"] and (check.get("position_only") or w_err <= tol["omega"])
    limits = check.get("limits")
    if good and limits is not None:
        lim = np.asarray(limits, float)
        good = bool(((theta >= lim[:, 0] - 1e-9) & (theta <= lim[:, 1] + 1e-9)).all())
    return good, w_err, p_err


def _prepared_check(key):
    chk = dict(key.check)
    chk["_S"] = np.asarray(chk["S"], float)
    chk["_M"] = np.asarray(chk["M"], float)
    chk["_T"] = np.asarray(chk["T_target"], float)
    chk["_rev"] = np.asarray(chk.get("revolute", [True] * chk["_S"].shape[1]), bool)
    return chk


def _same_mod_2pi(a, b, revolute, tol=1e-2):
    d = a - b
    d = np.where(revolute, (d + pi) % (2 * pi) - pi, d)
    return bool(np.abs(d).max() <= tol)


def _grade_ik(key, value, note, note_code, credit):
    chk = _prepared_check(key)
    n = chk["_S"].shape[1]
    if value.shape != (n, 1):
        return Grade(0.0, _with_note(f"Expected {n} joint values as a column ({n}×1); your answer is {_shape(value)}.", note),
                     note_code, None, {"shape": _shape(value)})
    theta = value[:, 0]
    good, w_err, p_err = _pose_match(chk, theta)
    details = {"rotation_error": w_err, "position_error": p_err}
    if good:
        key_theta = key.answer[:, 0]
        if _ok(value, key.answer, key.tol).all():
            return Grade(1.0, _with_note("Correct.", note), note_code, None, details)
        if _same_mod_2pi(theta, key_theta, chk["_rev"]):
            return Grade(credit.get("angle-wrapped", 1.0), _with_note("Correct (your angles differ from the key by multiples of 2π).", note),
                         "angle-wrapped", None, details)
        if chk.get("branch") == "specific":
            return Grade(credit.get("other-ik-branch", 0.0), MISTAKE_CODES["other-ik-branch"], "other-ik-branch", None, details)
        return Grade(credit.get("other-ik-branch", 1.0),
                     _with_note("Correct: your joint angles reach the target (a different solution from the key's).", note),
                     "other-ik-branch", None, details)
    as_radians = np.where(chk["_rev"], np.radians(theta), theta)
    if _pose_match(chk, as_radians)[0]:
        return Grade(credit.get("degrees", 0.0), MISTAKE_CODES["degrees"], "degrees", None, details)
    for code, wrong, fb, cr in key.mistakes:
        if wrong.shape == value.shape and _ok(value, wrong, key.tol).all():
            return Grade(credit.get(code, cr), fb, code, None, details)
    return Grade(0.0, _with_note(f"These joint values do not reach the target pose (position off by {p_err:.3g}, "
                                 f"rotation by {w_err:.3g} rad).", note), note_code, None, details)


def _grade_ik_set(key, value, note):
    chk = _prepared_check(key)
    n = chk["_S"].shape[1]
    if value.shape[0] != n:
        if value.shape[1] == n:
            value = value.T
            note = "Each solution is a column; your solutions were rows, so they were read as rows."
        else:
            return Grade(0.0, f"Give {n} joint values per solution, one solution per column; your answer is {_shape(value)}.", None, None,
                         {"shape": _shape(value)})
    expected = key.answer.shape[1]
    found, bad, dup = [], [], []
    for c in range(value.shape[1]):
        theta = value[:, c]
        if not _pose_match(chk, theta)[0]:
            bad.append(c)
        elif any(_same_mod_2pi(theta, f, chk["_rev"]) for f in found):
            dup.append(c)
        else:
            found.append(theta)
    good = len(found)
    score = max(0.0, min(1.0, (good - len(bad)) / expected))
    details = {"found": good, "expected": expected, "wrong_columns": bad, "duplicate_columns": dup}
    if good == expected and not bad:
        return Grade(1.0, _with_note("Correct: all solutions.", note), None, None, details)
    parts = [f"You found {good} of the {expected} solutions."]
    if bad:
        parts.append(f"{_fmt_cols(bad).capitalize()} {'does' if len(bad) == 1 else 'do'} not reach the target.")
    if dup:
        parts.append(f"{_fmt_cols(dup).capitalize()} repeat{'s' if len(dup) == 1 else ''} a solution.")
    return Grade(score, _with_note(" ".join(parts), note), None, None, details)


@dataclass(frozen=True)
class InstanceGrade:
    """All parts of one instance: per-part grades and the point total."""

    type: str
    seed: int
    grades: dict
    points: dict
    total: float
    max_points: float

    def to_dict(self) -> dict:
        return {"type": self.type, "seed": self.seed, "total": self.total, "max_points": self.max_points,
                "parts": {k: g.to_dict() | {"points": self.points[k]} for k, g in self.grades.items()}}


def grade_instance(instance, submissions: dict, credit=None) -> InstanceGrade:
    """Grade every part of ``instance`` (an Instance or its dict) from ``submissions`` (name → answer).

    A missing part scores 0 with the feedback that no answer was given; an
    unreadable one gets its format error and scores 0 (it is not graded).
    """
    parts = instance.parts if hasattr(instance, "parts") else [Part.from_dict(p) for p in instance["parts"]]
    itype = instance.type if hasattr(instance, "type") else instance["type"]
    seed = instance.seed if hasattr(instance, "seed") else instance["seed"]
    grades, points = {}, {}
    for p in parts:
        sub = submissions.get(p.name)
        if sub is None or (isinstance(sub, str) and not sub.strip()):
            g = Grade(0.0, "No answer was given.", None, None, {"missing": True})
        else:
            g = grade(p, sub, credit)
        grades[p.name] = g
        points[p.name] = round(g.score * p.points, 10)
    total = round(sum(points.values()), 10)
    return InstanceGrade(itype, int(seed), grades, points, total, float(sum(p.points for p in parts)))
