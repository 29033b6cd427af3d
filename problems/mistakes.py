"""The classic wrong answers, built from an instance's own numbers.

Each factory returns :class:`~kinegrade.problems.model.Mistake` objects (the wrong
answer, its code and feedback), so the grader can tell exactly which convention a
student mixed up.
"""

from __future__ import annotations

import numpy as np

from .model import MISTAKE_CODES, Kind, Mistake, column


def swap_halves(A) -> np.ndarray:
    """[v; ω] from [ω; v] (rows 3–5 first), for 6-vectors and 6×n matrices.

    Examples
    --------
    >>> swap_halves([1, 2, 3, 4, 5, 6]).ravel().tolist()
    [4.0, 5.0, 6.0, 1.0, 2.0, 3.0]
    """
    A = np.asarray(A, dtype=float)
    if A.ndim == 1:
        A = A.reshape(-1, 1)
    return np.vstack([A[3:], A[:3]])


def twist_mistakes(V, other_frame=None) -> list:
    """[v; ω], −V, and (when given) the same twist in the other frame."""
    out = [Mistake("twist-order-swapped", swap_halves(V)), Mistake("sign-flipped", -column(V))]
    if other_frame is not None:
        out.append(Mistake("space-body-swapped", column(other_frame)))
    return out


def matrix_mistakes(A, transform=False) -> list:
    """Aᵀ for a square matrix, and A⁻¹ for a transform."""
    A = np.asarray(A, dtype=float)
    out = []
    if A.shape[0] == A.shape[1]:
        out.append(Mistake("transposed", A.T))
    if transform:
        out.append(Mistake("inverse", np.linalg.inv(A)))
    return out


def jacobian_mistakes(J, J_other_frame=None, J_geometric=None) -> list:
    """[v; ω] rows, −J, the other frame's Jacobian, the geometric Jacobian, Jᵀ when square."""
    J = np.asarray(J, dtype=float)
    out = [Mistake("twist-order-swapped", swap_halves(J)), Mistake("sign-flipped", -J)]
    if J_other_frame is not None:
        out.append(Mistake("space-body-swapped", J_other_frame))
    if J_geometric is not None:
        out.append(Mistake("geometric-vs-space-jacobian", J_geometric))
    if J.shape[0] == J.shape[1]:
        out.append(Mistake("transposed", J.T))
    return out


def v_sign_mistake(S):
    """The screw list with v = ω × q instead of −ω × q in its revolute columns (None if none)."""
    S = np.asarray(S, dtype=float)
    wrong = S.copy()
    rev = np.linalg.norm(S[:3], axis=0) > 0.5
    wrong[3:, rev] = -S[3:, rev]
    return Mistake("sign-flipped", wrong, "v = −ω × q: some of your v columns have the opposite sign.") if rev.any() else None


def implicit_mistakes(kind, answer, named=()) -> list:
    """The wrong answers a grader builds from a key alone: −A, the whole Aᵀ, [v; ω] rows, degrees.

    Each is returned unless ``named`` (the part's own mistakes) already has that very answer
    (a part's own "sign-flipped" may be another sign error, such as v = ω × q).

    Examples
    --------
    >>> [m.code for m in implicit_mistakes("jacobian", np.arange(12.0).reshape(6, 2))]
    ['sign-flipped', 'transposed', 'twist-order-swapped']
    """
    kind = Kind(kind)
    a = np.asarray(answer, dtype=float)
    candidates = [("sign-flipped", -a)]
    if a.shape[0] > 1 and a.shape[1] > 1:
        candidates.append(("transposed", a.T))  # the whole matrix, square or not
    if kind.has_twist_rows and a.shape[0] == 6:
        candidates.append(("twist-order-swapped", swap_halves(a)))
    if kind == Kind.JOINT_ANGLES:
        candidates.append(("degrees", np.degrees(a)))
    return [Mistake(code, w, MISTAKE_CODES[code]) for code, w in candidates
            if not any(np.shape(m.answer) == w.shape and np.allclose(m.answer, w) for m in named)]
