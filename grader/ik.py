"""Joint angles graded against the solutions of the IK problem, to the tolerance the page states.

A part's :class:`~kinegrade.problems.model.IKCheck` holds the robot (S, M), the target pose
and which joints wrap modulo 2π. An answer is right when it is within the part's stated
tolerance on the angles (relabs: 1% or ±0.01 rad) of a true solution, modulo 2π: first the
key's solutions are tried, then the exact solution nearest the answer (a local solve from
it), so an answer rounded to three significant figures is accepted whatever the robot's
lever arms, and an answer that merely lands near the target through a near-singular
direction is not. It is named ``angle-wrapped`` or ``other-ik-branch`` when it is a
solution other than the key's. "All solutions" answers are matched as a set, with credit
for each solution found and a deduction for each column that is not a solution.
"""

from __future__ import annotations

from dataclasses import replace
from math import pi

import numpy as np

from .. import reference as ref
from ..problems.model import MISTAKE_CODES, IKCheck
from ..problems.tolerance import ToleranceMode
from .results import Grade, fmt_cols, mistake_grade, shape_text, with_note

TWO_PI = 2 * pi


def pose_errors(check: IKCheck, theta) -> tuple:
    """(rotation error in rad, position error) of FK(θ) against the target."""
    Tq = ref.fk_space(check.S, check.M, theta)
    T = check.T_target
    R = Tq[:3, :3].T @ T[:3, :3]
    w_err = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))
    p_err = float(np.linalg.norm(Tq[:3, 3] - T[:3, 3]))
    return w_err, p_err


def reaches(check: IKCheck, theta, tol=1e-9) -> bool:
    """Whether FK(θ) is the target (to ``tol``, position only when the check says so)."""
    w_err, p_err = pose_errors(check, theta)
    return p_err <= tol and (check.position_only or w_err <= tol)


def local_solution(check: IKCheck, theta):
    """The exact solution nearest ``theta`` (a local solve started there), or None when it finds none."""
    theta = np.asarray(theta, dtype=float)
    if not np.isfinite(theta).all() or np.abs(theta).max(initial=0.0) > 1e6:
        return None
    if check.position_only:
        q = theta.copy()
        target = check.T_target[:3, 3]
        for _ in range(40):
            T = ref.fk_space(check.S, check.M, q)
            r = target - T[:3, 3]
            if np.linalg.norm(r) < 1e-12:
                break
            J = ref.jacobian_space(check.S, q)
            Jv = J[3:] - ref.skew(T[:3, 3]) @ J[:3]  # velocity of the tool point, in {s}
            q = q + np.linalg.lstsq(Jv, r, rcond=None)[0]
        return q if reaches(check, q, 1e-9) else None
    result = ref.solve_ik(check.S, check.M, check.T_target, theta, eomg=1e-11, ev=1e-11, max_iterations=60,
                          restart_after=10_000)
    return np.asarray(result.theta) if result.success else None


def _near(theta, solution, revolute, tol):
    """(within the stated tolerance of ``solution`` modulo 2π, needed a multiple of 2π).

    The relative part of the tolerance is taken of the solution's principal value, so an answer
    typed in degrees (90 for π/2) is not within 1% of some far multiple of 2π."""
    revolute = np.asarray(revolute, bool)
    k = np.where(revolute, np.round((theta - solution) / TWO_PI), 0.0)
    unwrapped = theta - TWO_PI * k
    principal = np.where(revolute, ref.wrap_angle(solution), solution)
    if tol.mode == ToleranceMode.RELABS:
        ok = np.abs(unwrapped - solution) <= tol.atol + tol.rtol * np.abs(principal)
    else:
        ok = tol.accepts(unwrapped.reshape(-1, 1), solution.reshape(-1, 1)).ravel()
    return bool(ok.all()), bool(np.any(k != 0))


def _looks_like_degrees(theta, revolute) -> bool:
    """Some revolute angle is beyond ±π: read as degrees, these could be angles (a few degrees would not)."""
    rev = np.asarray(theta)[np.asarray(revolute, bool)] if np.ndim(theta) == 1 else np.asarray(theta)[np.asarray(revolute, bool), :]
    return rev.size > 0 and float(np.abs(rev).max()) > pi


def _as_radians(theta, revolute):
    return np.where(revolute, np.radians(theta), theta)


def match(key, theta, keys):
    """How ``theta`` relates to the solutions: ("key", j, wrapped) for the key's column j, ("other", None, wrapped)
    for another exact solution, or None when it is not within the tolerance of any solution."""
    rev = np.array(key.check.revolute)
    for j in range(keys.shape[1]):
        ok, wrapped = _near(theta, keys[:, j], rev, key.tol)
        if ok:
            return "key", j, wrapped
    sol = local_solution(key.check, theta)
    if sol is not None:
        ok, wrapped = _near(theta, sol, rev, key.tol)
        if ok:
            for j in range(keys.shape[1]):
                if _near(sol, keys[:, j], rev, replace(key.tol, rtol=0.0, atol=1e-6))[0]:
                    return "key", j, True
            return "other", None, wrapped
    return None


def grade_ik(key, value, note, note_code, credit):
    """One joint vector (n×1)."""
    chk = key.check
    n = chk.n
    if value.shape != (n, 1):
        return Grade(0.0, with_note(f"Expected {n} joint values as a column ({n}×1); your answer is {shape_text(value)}.", note),
                     note_code, None, {"shape": shape_text(value)})
    theta = value[:, 0]
    w_err, p_err = pose_errors(chk, theta)
    details = {"rotation_error": w_err, "position_error": p_err}
    found = match(key, theta, key.answer)
    if found is not None:
        kind, _, wrapped = found
        if kind == "key" and not wrapped:
            return Grade(1.0, with_note("Correct.", note), note_code, None, details)
        code, fb = (("angle-wrapped", "Correct (your angles differ from the key by multiples of 2π).") if kind == "key" else
                    ("other-ik-branch", "Correct: your joint angles reach the target (a different solution from the key's)."))
        return mistake_grade(code, fb, credit, note=note, details=details)
    if _looks_like_degrees(theta, chk.revolute) and match(key, _as_radians(theta, np.array(chk.revolute)), key.answer) is not None:
        return mistake_grade("degrees", MISTAKE_CODES["degrees"], credit, details=details)
    for code, wrong, fb, cr in key.mistakes:
        if wrong.shape == value.shape and key.tol.accepts(value, wrong).all():
            return mistake_grade(code, fb, credit, cr, details=details)
    return Grade(0.0, with_note(f"These joint values do not solve the problem to the stated tolerance: forward kinematics puts "
                                f"the tool {p_err:.3g} from the target position and {w_err:.3g} rad from its orientation.", note),
                 note_code, None, details)


def _set_result(key, value):
    """(found key columns, other solutions, bad columns, duplicate columns) for one reading of a set."""
    found, others, bad, dup = [], [], [], []
    for c in range(value.shape[1]):
        m = match(key, value[:, c], key.answer)
        if m is None:
            bad.append(c)
        elif m[0] == "key" and m[1] in found:
            dup.append(c)
        elif m[0] == "key":
            found.append(m[1])
        elif any(_near(value[:, c], o, np.array(key.check.revolute), key.tol)[0] for o in others):
            dup.append(c)
        else:
            others.append(value[:, c])
    return found, others, bad, dup


#: What a student may type for a set with no member (an unreachable target has no IK solution).
EMPTY_SET_WORDS = ("none", "[]", "[ ]", "{}", "no solution", "no solutions", "empty")


def is_empty_set(submission) -> bool:
    """Whether ``submission`` says "no solutions": one of :data:`EMPTY_SET_WORDS` (any case), brackets with nothing
    inside (``[[], []]``, what ``json.dumps`` writes for a 2×0 array), or an empty array.

    Examples
    --------
    >>> is_empty_set("None"), is_empty_set("[[], []]"), is_empty_set([]), is_empty_set("[1, 2]"), is_empty_set("")
    (True, True, True, False, False)
    """
    if isinstance(submission, str):
        text = " ".join(submission.lower().split()).rstrip(".")
        return text in EMPTY_SET_WORDS or (len(text) < 200 and "[" in text and not text.strip("[](){},; "))
    if isinstance(submission, (list, tuple)) and len(submission) == 0:
        return True
    shape = getattr(submission, "shape", None)
    return isinstance(shape, tuple) and 0 in shape and len(shape) <= 2


def grade_ik_set(key, value, note, credit=None):
    """All solutions, one per column, matched as a set."""
    chk = key.check
    n = chk.n
    expected = key.answer.shape[1]
    diagnosis = None
    if value.shape[1] == 0:  # "none"
        if expected == 0:
            return Grade(1.0, with_note("Correct: there is no solution.", note), None, None, {"found": 0, "expected": 0})
        return Grade(0.0, f"There {'is a solution' if expected == 1 else 'are solutions'}: you gave none.", None, None,
                     {"found": 0, "expected": expected})
    if expected == 0:
        return Grade(0.0, "There is no solution: no joint values reach the target (compare its distance with the "
                     "workspace's radii).", None, None, {"found": 0, "expected": 0, "wrong_columns": list(range(value.shape[1]))})
    readings = []
    if value.shape[0] == n:
        readings.append((value, None))
    if value.shape[1] == n and value.shape != (1, 1):
        readings.append((value.T, "row-vector"))
    if not readings:
        return Grade(0.0, f"Give {n} joint values per solution, one solution per column; your answer is {shape_text(value)}.",
                     None, None, {"shape": shape_text(value)})
    best = None
    for reading, code in readings:
        found, others, bad, dup = _set_result(key, reading)
        good = len(found) + len(others)
        if best is None or good - len(bad) > best[0]:
            best = (good - len(bad), reading, code, found, others, bad, dup)
    _, value, code, found, others, bad, dup = best
    if code == "row-vector":
        if key.shape_policy == "reject":
            return Grade(0.0, "Each solution is a column (n rows, one column per solution); you typed the solutions as rows.",
                         "row-vector", None, {"shape": shape_text(value.T)})
        note = "Each solution should be a column; you typed them as rows, and they were read that way."
        diagnosis = "row-vector" if key.shape_policy == "feedback" else None
    good = len(found) + len(others)
    score = max(0.0, min(1.0, (good - len(bad)) / expected))
    details = {"found": good, "expected": expected, "wrong_columns": bad, "duplicate_columns": dup}
    if bad and _looks_like_degrees(value, chk.revolute):
        rad = np.vstack([_as_radians(value[:, c], np.array(chk.revolute)) for c in range(value.shape[1])]).T
        rfound, rothers, rbad, _ = _set_result(key, rad)
        if len(rfound) + len(rothers) - len(rbad) > good - len(bad):
            return mistake_grade("degrees", MISTAKE_CODES["degrees"], credit or {}, details=details)
    if good == expected and not bad:
        return Grade(1.0, with_note("Correct: all solutions.", note), diagnosis, None, details)
    parts = [f"You found {good} of the {expected} solutions."]
    if bad:
        parts.append(f"{fmt_cols(bad).capitalize()} {'is' if len(bad) == 1 else 'are'} not a solution (to the stated tolerance).")
    if dup:
        parts.append(f"{fmt_cols(dup).capitalize()} repeat{'s' if len(dup) == 1 else ''} a solution.")
    return Grade(score, with_note(" ".join(parts), note), diagnosis, None, details)
