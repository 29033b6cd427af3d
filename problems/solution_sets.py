"""Every IK solution of a pose, found numerically from many starts: the independent check of analytic keys.

An analytic solver (the law of cosines, Pieper's decoupling) lists a finite set of
solutions; a wrong branch formula silently drops some. :func:`numerical_solutions` finds
them another way: damped least squares on the space PoE description, from many random
starts at once, with no knowledge of branches. :func:`check_solution_set` compares the two
and says what is missing, duplicated or wrong; a generator redraws a variant it flags, so
a served key is never incomplete.
"""

from __future__ import annotations

import numpy as np

from ..reference import fk_jacobian_space_batch, fk_space_batch, wrap_angle

#: Two solutions closer than this (radians, after wrapping) are one solution.
SAME = 1e-5


def _rotation_logs(R):
    """Rotation vectors (N, 3) of rotation matrices R (N, 3, 3): log, accurate near 0 and exact at π."""
    vee = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    s = 0.5 * np.sqrt((vee * vee).sum(1))
    c = 0.5 * (R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2] - 1.0)
    angle = np.arctan2(s, c)
    w = np.where(s > 1e-9, angle / np.maximum(2.0 * s, 1e-300), 0.5)[:, None] * vee
    half_turn = np.flatnonzero((s <= 1e-9) & (c < 0))
    for k in half_turn:  # R = 2kkᵀ − I: the axis from the largest column of R + I
        A = R[k] + np.eye(3)
        col = A[:, int(np.argmax(np.diag(A)))]
        w[k] = np.pi * col / np.sqrt(col @ col)
    return w


def _errors(T, T_target):
    """(w, dp), each (N, 3): the rotation vector in {s} taking R to R_target, and p_target − p."""
    R, p = T[:, :3, :3], T[:, :3, 3]
    R_err = np.einsum("nji,jk->nik", R, T_target[:3, :3])  # Rᵀ R_target = exp([w_b])
    w_s = np.einsum("nij,nj->ni", R, _rotation_logs(R_err))  # R_target = exp([R w_b]) R
    return w_s, T_target[:3, 3] - p


def numerical_solutions(S, M, T_target, revolute, rng, starts: int = 64, iterations: int = 100) -> np.ndarray:
    """Distinct joint vectors θ with T(θ) = T_target, from ``starts`` random starts (columns, wrapped).

    Parameters
    ----------
    S : ndarray, shape (6, n), space screws
    M : ndarray, shape (4, 4)
    T_target : ndarray, shape (4, 4)
    revolute : sequence of bool, length n
    rng : numpy.random.Generator
        Draws the starts (revolute joints uniform in (−π, π]).
    starts, iterations : int

    Returns
    -------
    ndarray, shape (n, k): the k distinct solutions found (revolute values in (−π, π]).

    Examples
    --------
    >>> S = np.array([[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]], float)   # planar 2R, l1 = l2 = 1
    >>> M = np.eye(4); M[0, 3] = 2
    >>> T = np.eye(4); T[:2, 3] = [1, 1]
    >>> numerical_solutions(S, M, T, [True, True], np.random.default_rng(0)).round(6).T  # the pose fixes θ1 + θ2 = 0 too
    array([[ 1.570796, -1.570796]])
    """
    S = np.asarray(S, dtype=float)
    T_target = np.asarray(T_target, dtype=float)
    n = S.shape[1]
    revolute = np.asarray(revolute, dtype=bool)
    theta = np.where(revolute, rng.uniform(-np.pi, np.pi, (starts, n)), rng.uniform(-1.0, 1.0, (starts, n)))
    lam = np.full(starts, 1e-2)
    T, J = fk_jacobian_space_batch(S, M, theta)
    e = _twist_error(T, T_target)
    err = np.sqrt((e[:, :3] ** 2).sum(1) + ((T_target[:3, 3] - T[:, :3, 3]) ** 2).sum(1))
    active = np.ones(starts, dtype=bool)
    for _ in range(iterations):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        Ja, ea = J[idx], e[idx]
        JT = np.transpose(Ja, (0, 2, 1))
        A = JT @ Ja + lam[idx, None, None] * np.eye(n)
        step = np.linalg.solve(A, np.einsum("nij,nj->ni", JT, ea)[..., None])[..., 0]
        trial = theta[idx] + step
        Tt, Jt = fk_jacobian_space_batch(S, M, trial)  # J at the trial too: the next step needs it if accepted
        et = _twist_error(Tt, T_target)
        err_t = np.sqrt((et[:, :3] ** 2).sum(1) + ((T_target[:3, 3] - Tt[:, :3, 3]) ** 2).sum(1))
        better = err_t < err[idx]
        keep = idx[better]
        theta[keep], J[keep], e[keep], err[keep] = trial[better], Jt[better], et[better], err_t[better]
        lam[idx] = np.clip(np.where(better, lam[idx] * 0.3, lam[idx] * 4.0), 1e-12, 1e8)
        # Converged, or stuck in a local minimum (the damping has grown huge): stop iterating that start.
        active[idx] = (err[idx] > 1e-12) & (lam[idx] < 1e7)
    ok = err < 1e-9
    found = np.where(revolute, wrap_angle(theta), theta)[ok]
    return distinct(found.T, revolute)


def _twist_error(T, T_target):
    """The space twists [ω; v_s] (N, 6) that turn each pose toward the target and move its origin there."""
    w, dp = _errors(T, T_target)
    return np.concatenate([w, dp + _cross(T[:, :3, 3], w)], axis=1)


def _cross(a, b):
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _residual(S, M, theta, T_target):
    T = fk_space_batch(S, M, theta)
    w, dp = _errors(T, T_target)
    return T, np.sqrt((w * w).sum(1) + (dp * dp).sum(1))


def _gap(a, b, revolute):
    d = np.abs(a - b)
    d = np.where(revolute, np.minimum(d, 2 * np.pi - d), d)
    return float(d.max())


def distinct(columns, revolute) -> np.ndarray:
    """The columns of ``columns`` (n, k) with near-duplicates (angles compared mod 2π) removed."""
    columns = np.asarray(columns, dtype=float)
    kept = []
    for k in range(columns.shape[1]):
        c = columns[:, k]
        if all(_gap(c, o, revolute) > SAME for o in kept):
            kept.append(c)
    return np.array(kept).T.reshape(columns.shape[0], len(kept))


def check_solution_set(key, S, M, T_target, revolute, rng, starts: int = 64) -> str | None:
    """What is wrong with an analytic solution set ``key`` (n, k), or None.

    Wrong: a column that does not reach the target, two columns that are one solution,
    or a solution the numerical search finds that the key lacks.
    """
    key = np.asarray(key, dtype=float)
    revolute = np.asarray(revolute, dtype=bool)
    if not np.isfinite(key).all():
        return "a solution is not finite"
    key = key.reshape(len(revolute), -1)
    _, err = _residual(S, M, key.T, np.asarray(T_target, dtype=float)) if key.shape[1] else (None, np.zeros(0))
    if (err > 1e-7).any():
        return "a listed solution does not reach the target"
    if distinct(key, revolute).shape[1] != key.shape[1]:
        return "two listed solutions are the same"
    found = numerical_solutions(S, M, T_target, revolute, rng, starts)
    for k in range(found.shape[1]):
        if all(_gap(found[:, k], key[:, j], revolute) > 1e-4 for j in range(key.shape[1])):
            return "the numerical search found a solution the key does not list"
    return None
