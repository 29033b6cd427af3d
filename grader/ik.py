"""Joint angles graded by forward kinematics: any vector that reaches the target is right.

A part's :class:`~kinegrade.problems.model.IKCheck` holds the robot (S, M), the target
pose and which joints wrap modulo 2π. A single answer is right when FK(θ) reaches the
target; it is named ``angle-wrapped`` or ``other-ik-branch`` when it differs from the
key. An "all solutions" answer is matched as a set, with credit for each solution found
and a deduction for each column that does not reach the target.
"""

from __future__ import annotations

from math import pi

import numpy as np

from .. import reference as ref
from ..problems.model import MISTAKE_CODES, IKCheck
from .compare import values_ok
from .results import Grade, fmt_cols, shape_text, with_note


def pose_errors(check: IKCheck, theta) -> tuple:
    """(rotation error in rad, position error) of FK(θ) against the target."""
    Tq = ref.fk_space(check.S, check.M, theta)
    T = check.T_target
    R = Tq[:3, :3].T @ T[:3, :3]
    w_err = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    p_err = float(np.linalg.norm(Tq[:3, 3] - T[:3, 3]))
    return w_err, p_err


def reaches(check: IKCheck, theta) -> bool:
    """Whether FK(θ) is the target within the check's tolerances."""
    w_err, p_err = pose_errors(check, theta)
    return p_err <= check.position_tol and (check.position_only or w_err <= check.omega_tol)


def same_mod_2pi(a, b, revolute, tol=1e-2) -> bool:
    """Whether two joint vectors are equal, revolute joints modulo 2π."""
    d = np.asarray(a, float) - np.asarray(b, float)
    d = np.where(revolute, (d + pi) % (2 * pi) - pi, d)
    return bool(np.abs(d).max() <= tol)


def grade_ik(key, value, note, note_code, credit):
    """One joint vector (n×1) against ``key.check``."""
    chk = key.check
    n = chk.n
    if value.shape != (n, 1):
        return Grade(0.0, with_note(f"Expected {n} joint values as a column ({n}×1); your answer is {shape_text(value)}.", note),
                     note_code, None, {"shape": shape_text(value)})
    theta = value[:, 0]
    w_err, p_err = pose_errors(chk, theta)
    details = {"rotation_error": w_err, "position_error": p_err}
    if reaches(chk, theta):
        if values_ok(value, key.answer, key.tol).all():
            return Grade(1.0, with_note("Correct.", note), note_code, None, details)
        if same_mod_2pi(theta, key.answer[:, 0], chk.revolute):
            return Grade(credit.get("angle-wrapped", 1.0), with_note("Correct (your angles differ from the key by multiples of 2π).", note),
                         "angle-wrapped", None, details)
        return Grade(credit.get("other-ik-branch", 1.0),
                     with_note("Correct: your joint angles reach the target (a different solution from the key's).", note),
                     "other-ik-branch", None, details)
    as_radians = np.where(chk.revolute, np.radians(theta), theta)
    if reaches(chk, as_radians):
        return Grade(credit.get("degrees", 0.0), MISTAKE_CODES["degrees"], "degrees", None, details)
    for code, wrong, fb, cr in key.mistakes:
        if wrong.shape == value.shape and values_ok(value, wrong, key.tol).all():
            return Grade(credit.get(code, cr), fb, code, None, details)
    return Grade(0.0, with_note(f"These joint values do not reach the target pose (position off by {p_err:.3g}, "
                                f"rotation by {w_err:.3g} rad).", note), note_code, None, details)


def grade_ik_set(key, value, note):
    """All solutions, one per column, matched as a set against ``key.check``."""
    chk = key.check
    n = chk.n
    if value.shape[0] != n:
        if value.shape[1] == n:
            value = value.T
            note = "Each solution is a column; your solutions were rows, so they were read as rows."
        else:
            return Grade(0.0, f"Give {n} joint values per solution, one solution per column; your answer is {shape_text(value)}.",
                         None, None, {"shape": shape_text(value)})
    expected = key.answer.shape[1]
    found, bad, dup = [], [], []
    for c in range(value.shape[1]):
        theta = value[:, c]
        if not reaches(chk, theta):
            bad.append(c)
        elif any(same_mod_2pi(theta, f, chk.revolute) for f in found):
            dup.append(c)
        else:
            found.append(theta)
    good = len(found)
    score = max(0.0, min(1.0, (good - len(bad)) / expected))
    details = {"found": good, "expected": expected, "wrong_columns": bad, "duplicate_columns": dup}
    if good == expected and not bad:
        return Grade(1.0, with_note("Correct: all solutions.", note), None, None, details)
    parts = [f"You found {good} of the {expected} solutions."]
    if bad:
        parts.append(f"{fmt_cols(bad).capitalize()} {'does' if len(bad) == 1 else 'do'} not reach the target.")
    if dup:
        parts.append(f"{fmt_cols(dup).capitalize()} repeat{'s' if len(dup) == 1 else ''} a solution.")
    return Grade(score, with_note(" ".join(parts), note), None, None, details)
