"""Grading one answer part, and a whole instance.

A part carries its key, tolerance, named mistakes (wrong answers built from the
instance) and, for joint angles, a forward-kinematics check. The grader reads
the submission, reconciles its shape with the part's policy, compares like
PrairieLearn, and when the answer is wrong finds which named mistake it is,
so the feedback says what went wrong instead of guessing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..problems.mistakes import implicit_mistakes
from ..problems.model import MISTAKE_CODES, IKCheck, Kind, Part, Tolerance

from .ik import grade_ik, grade_ik_set, is_empty_set
from .parse import FormatError, parse_matrix
from .results import NO_ANSWER, Grade, InstanceGrade, credited, fmt_cols, mistake_grade, shape_text, with_note



@dataclass(frozen=True)
class Key:
    """A part prepared for grading (arrays converted once)."""

    name: str
    kind: Kind
    answer: np.ndarray
    tol: Tolerance
    mistakes: tuple  # (code, answer, feedback, credit)
    check: IKCheck | None
    shape_policy: str
    choices: tuple
    partial: str
    points: float
    implied: tuple = ()  # the mistakes the key implies (−A, Aᵀ, [v; ω], degrees), as (code, answer, feedback, credit)
    credit: dict = None  # the course's share per diagnosis (the part's policy)
    periodic: tuple = ()  # rows that are angles, right modulo 2π


def prepare(part: Part) -> Key:
    """A :class:`Key` from a Part, for grading many submissions fast (kept with the part: parts are immutable)."""
    if isinstance(part, Key):
        return part
    if not isinstance(part, Part):
        raise ValueError(f"part: expected a Part (Part.from_dict reads its JSON); got {type(part).__name__}")
    key = part.__dict__.get("_prepared")
    if key is None:
        key = _prepare(part)
        object.__setattr__(part, "_prepared", key)
    return key


def _prepare(part: Part) -> Key:
    mistakes = tuple((m.code, np.asarray(m.answer, float), m.feedback, float(m.credit)) for m in part.mistakes)
    implied = tuple((m.code, np.asarray(m.answer, float), m.feedback, 0.0)
                    for m in implicit_mistakes(part.kind, part.answer, part.mistakes)) if part.kind != Kind.CHOICE else ()
    return Key(part.name, part.kind, np.asarray(part.answer, float), part.tolerance, mistakes,
               part.check, part.shape_policy, part.choices, part.partial, float(part.points), implied, dict(part.credit),
               part.periodic)


def _reconcile(key: Key, value: np.ndarray):
    """(value, note, diagnosis, rejected) after applying the part's shape policy."""
    want = key.answer.shape
    if value.shape == want or key.kind == Kind.JOINT_ANGLE_SET:
        return value, None, None, False
    if 1 in want and value.shape == want[::-1]:
        if key.shape_policy == "reject":
            return value, MISTAKE_CODES["row-vector"], "row-vector", True
        note = None if key.shape_policy == "accept" else "You typed a row; this answer is a column, typed [[a], [b], ...] or [a; b; ...]."
        return value.T, note, None if key.shape_policy == "accept" else "row-vector", False
    if key.kind == Kind.TRANSFORM and want == (4, 4) and value.shape == (3, 4):
        if key.shape_policy == "reject":
            return value, "A homogeneous transform is 4×4: include the bottom row [0, 0, 0, 1].", None, True
        note = None if key.shape_policy == "accept" else "A homogeneous transform is 4×4; the bottom row [0, 0, 0, 1] was added for you."
        return np.vstack([value, [0.0, 0.0, 0.0, 1.0]]), note, None, False
    return value, None, None, False


def _wrapped_ok(key, value) -> bool:
    """Whether the answer is the key once its angle rows are brought within π of the key's (multiples of 2π)."""
    rows = np.array(key.periodic, bool)
    turns = np.where(rows[:, None], np.round((value - key.answer) / (2 * np.pi)), 0.0)
    return bool(np.any(turns != 0) and key.tol.accepts(value - 2 * np.pi * turns, key.answer).all())


def _round_sig(a, k):
    with np.errstate(divide="ignore"):
        mag = np.floor(np.log10(np.where(a == 0, 1.0, np.abs(a))))
    scale = 10.0 ** (k - 1 - mag)
    return np.round(a * scale) / scale


def _is_rounded_key(value, key, ok) -> bool:
    """Whether every entry outside the tolerance is its key entry rounded to fewer digits (0–3 decimals
    or 1–3 significant figures): "give more digits" means exactly that, nothing looser."""
    roundings = [np.round(key, k) for k in (0, 1, 2, 3)] + [_round_sig(key, k) for k in (1, 2, 3)]
    rounded = np.zeros(key.shape, bool)
    for r in roundings:
        rounded |= np.abs(value - r) <= 1e-9 * np.maximum(1.0, np.abs(key))
    wrong = ~ok
    # zeros where the key is small are the key "rounded" too, but no digit of them is right: not "more digits"
    return bool((ok | rounded).all() and (wrong & rounded).any() and np.abs(value[wrong]).max() > 0)


def grade(part, submission, credit=None) -> Grade:
    """Grade one submission (a string as typed, or an array-like) for one part.

    Parameters
    ----------
    part : Part, or a prepared Key
    submission : str or array-like
    credit : dict, optional
        Credit per mistake code, over the part's own (the course's ``[grading] credit``; by
        default 0, and 1 for a valid other IK branch, wrapped angles or a row read as a column).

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
    try:
        return _grade(key, submission, (key.credit or {}) | (credit or {}))
    except Exception as exc:  # grade() never raises: an unexpected input is a format error, never a crash
        return Grade(0.0, "Could not read your answer.", None, f"unreadable answer ({type(exc).__name__})", {})


def _grade(key, submission, credit) -> Grade:
    try:
        if key.kind == Kind.JOINT_ANGLE_SET and is_empty_set(submission):
            value = np.zeros((key.answer.shape[0], 0))  # "none": the empty set
        else:
            value = parse_matrix(submission).value
    except FormatError as exc:
        msg = f"Could not read your answer: {exc}."
        return Grade(0.0, msg, None, str(exc), {})
    if key.kind == Kind.CHOICE:
        return _grade_choice(key, value)
    value, note, note_code, rejected = _reconcile(key, value)
    if rejected:
        return Grade(0.0, note, note_code, None, {"shape": shape_text(value)})
    if key.check is not None:
        if key.kind == Kind.JOINT_ANGLE_SET:
            g = grade_ik_set(key, value, note, credit)
        else:
            g = grade_ik(key, value, note, note_code, credit)
    else:
        g = _grade_values(key, value, note, note_code, credit)
    if g.diagnosis == "row-vector" and "row-vector" in credit:  # the course's share for a row typed for a column
        share, said = credited("row-vector", credit)
        g = Grade(min(g.score, share), with_note(g.feedback, said), g.diagnosis, g.format_error, g.details)
    return g


def _grade_choice(key, value):
    """The number printed beside the chosen option is the number accepted."""
    numbers = [c.number for c in key.choices]
    listed = ", ".join(str(n) for n in numbers)
    if value.shape != (1, 1):
        return Grade(0.0, f"Give one number: the number of your choice ({listed}).", None, "expected one number", {})
    chosen = value[0, 0]
    if chosen == key.answer[0, 0]:
        return Grade(1.0, "Correct.", None, None, {"chosen": float(chosen)})
    if chosen not in numbers:
        return Grade(0.0, f"Choose one of {listed}.", None, f"{chosen:g} is not one of the choices ({listed})", {})
    return Grade(0.0, "Not correct.", None, None, {"chosen": float(chosen)})


def _grade_values(key, value, note, note_code, credit):
    a = key.answer
    if value.shape != a.shape:
        for code, wrong, fb, cr in key.mistakes + key.implied:
            if wrong.shape == value.shape and key.tol.accepts(value, wrong).all():
                return mistake_grade(code, fb, credit, cr, None, {"shape": shape_text(value)})
        return Grade(0.0, with_note(f"Expected a {shape_text(a)} matrix; your answer is {shape_text(value)}.", note), note_code, None,
                     {"shape": shape_text(value), "expected_shape": shape_text(a)})
    ok = key.tol.accepts(value, a)
    details = {"entries": ok.tolist()}
    if ok.all():
        return Grade(1.0, with_note("Correct.", note), note_code, None, details)
    if key.periodic and _wrapped_ok(key, value):
        return mistake_grade("angle-wrapped", "Correct (your angles differ from the key by multiples of 2π).", credit,
                             note=note, details=details)
    for code, wrong, fb, cr in key.mistakes + key.implied:
        if wrong.shape == value.shape and key.tol.accepts(value, wrong).all():
            return mistake_grade(code, fb, credit, cr, note, details)
    if _is_rounded_key(value, a, ok):
        return mistake_grade("insufficient-precision", MISTAKE_CODES["insufficient-precision"], credit, None, note, details)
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
        fb = f"{fmt_cols(wrong).capitalize()} of your {'Jacobian' if key.kind == Kind.JACOBIAN else 'matrix'} {'is' if len(wrong) == 1 else 'are'} wrong; the others are right."
        share, said = credited("wrong-columns", credit)
        return Grade(max(score, share), with_note(with_note(fb, said), note), "wrong-columns", None, details | {"wrong_columns": wrong})
    right = int(ok.sum())
    fb = "Not correct." + (f" {right} of {ok.size} entries match." if ok.size > 1 and right else "")
    return Grade(score, with_note(fb, note), note_code, None, details)


def grade_instance(instance, submissions: dict, credit=None) -> InstanceGrade:
    """Grade every part of ``instance`` from ``submissions`` (part name → answer): the one grading loop.

    An answer is a string as typed, an array-like, or a :class:`Grade` already decided at
    the input's edge (a notebook variable that was never set, a value that could not be
    read back). A missing or blank part scores 0 with :data:`NO_ANSWER`; an unreadable one
    gets its format error and scores 0.
    """
    grades, points, maxima = {}, {}, {}
    for p in instance.parts:
        sub = submissions.get(p.name)
        if isinstance(sub, Grade):
            g = sub
        elif sub is None or (isinstance(sub, str) and not sub.strip()):
            g = Grade(0.0, NO_ANSWER, None, None, {"missing": True})
        else:
            try:
                g = grade(p, sub, credit)
            except Exception as exc:  # never lose a row over one answer
                g = Grade(0.0, "Your answer could not be graded.", None, type(exc).__name__, {})
        grades[p.name] = g
        points[p.name] = round(g.score * p.points, 10)
        maxima[p.name] = float(p.points)
    return InstanceGrade(instance.type, int(instance.seed), grades, points, maxima)
