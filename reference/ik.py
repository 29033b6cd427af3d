"""Numerical inverse kinematics: classic Newton–Raphson and a robust solver.

``ik_body``/``ik_space`` keep the semantics students know from Modern Robotics'
``IKinBody``/``IKinSpace`` (Lynch & Park, §6.2): θ ← θ + J†V with the body twist
V_b = log(T_sb⁻¹ T_sd) (or V_s = [Ad_{T_sb}] V_b), stopping when
‖ω‖ ≤ eomg and ‖v‖ ≤ ev, at most ``max_iterations`` steps, no damping, no
angle wrapping. They also return the iteration count and every iterate.

``solve_ik`` is the reference solver for answer keys: damped least squares
(Levenberg–Marquardt) on the body twist, revolute angles wrapped to (−π, π],
optional joint limits, and random restarts from an injected
``numpy.random.Generator``. Its ``success`` flag is the stated criterion
evaluated at the returned θ, so it never claims a pose it did not reach.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import acos, pi, sin, sqrt, tan

import numpy as np

from . import _kernels as K
from ._checks import as_float_array, as_positive, screw_columns, transform_tuple, angle_list
from .poe import body_screws_from_space

__all__ = ["IKIterate", "IKResult", "ik_body", "ik_space", "solve_ik"]


def _frozen(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class IKIterate:
    """One iterate of an IK solve.

    Attributes
    ----------
    iteration : int
        0 for the initial guess.
    theta : ndarray, shape (n,)
        Joint values at this iterate.
    twist : ndarray, shape (6,)
        The error twist [ω; v] at θ: V_b for body-frame solves, V_s for ``ik_space``.
    error_omega, error_v : float
        ‖ω‖ and ‖v‖ of that twist.
    """

    iteration: int
    theta: np.ndarray
    twist: np.ndarray
    error_omega: float
    error_v: float


@dataclass(frozen=True)
class IKResult:
    """The outcome of an IK solve.

    Attributes
    ----------
    theta : ndarray, shape (n,)
        The final joint values.
    success : bool
        True exactly when the final error twist meets the tolerances (and the
        joint limits, when given).
    iterations : int
        Number of updates of θ that were made.
    error_omega, error_v : float
        ‖ω‖ and ‖v‖ of the error twist at ``theta``.
    history : tuple of IKIterate
        Every iterate, starting with the initial guess.
    frame : str
        ``"body"`` or ``"space"``: the frame of the error twists.
    restarts : int
        Number of random restarts used (``solve_ik`` only).
    """

    theta: np.ndarray
    success: bool
    iterations: int
    error_omega: float
    error_v: float
    history: tuple
    frame: str = "body"
    restarts: int = 0


def _body_twist(T_sb, T_sd):
    return K.twist_log6(K.mul(K.inverse(T_sb), T_sd))


def _log6_acos(A):
    """The twist Vθ of a 12-tuple transform by the textbook's formulas (Modern Robotics, Algorithms 3.1 and 3.2):
    θ = acos((tr R − 1)/2), [ω]θ = θ (R − Rᵀ)/(2 sin θ), no rotation at all once (tr R − 1)/2 ≥ 1, and
    v = G⁻¹(θ) p. On a rotation printed to a few decimals these differ from :func:`_kernels.log6` by the
    rounding, and that is what ``IKinBody`` on the printed numbers computes; an exact π turn uses log6.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = A
    c = (r00 + r11 + r22 - 1.0) / 2.0
    if c >= 1.0:
        return (0.0, 0.0, 0.0, px, py, pz)
    if c <= -1.0:
        return K.twist_log6(A)
    theta = acos(c)
    k = theta / (2.0 * sin(theta))
    wx, wy, wz = k * (r21 - r12), k * (r02 - r20), k * (r10 - r01)  # ωθ
    W = np.array([[0.0, -wz, wy], [wz, 0.0, -wx], [-wy, wx, 0.0]])
    G_inv = np.eye(3) - W / 2.0 + (1.0 / theta - 1.0 / tan(theta / 2.0) / 2.0) * (W @ W) / theta
    vx, vy, vz = (G_inv @ np.array([px, py, pz])).tolist()
    return (wx, wy, wz, vx, vy, vz)


def _norms(V):
    return sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2]), sqrt(V[3] * V[3] + V[4] * V[4] + V[5] * V[5])


def _classic(cols, M_t, T_sd, theta, eomg, ev, max_iterations, frame, log=K.twist_log6):
    """The Newton–Raphson loop of IKinBody (frame="body") or IKinSpace (frame="space"); ``log`` takes the
    error transform T_sb⁻¹ T_sd to the body twist."""
    theta = list(theta)
    history = []

    def error(theta):
        if frame == "body":
            T_sb, J = K.fk_jacobian_body(cols, M_t, theta)
            V = log(K.mul(K.inverse(T_sb), T_sd))
        else:
            T_sb = K.from_rows16(K.fk_space(cols, M_t, theta))
            V = K.adjoint_apply(T_sb, *log(K.mul(K.inverse(T_sb), T_sd)))
            J = K.jacobian_space_columns(cols, theta)
        return V, J

    V, J = error(theta)
    i = 0
    while True:
        w_err, v_err = _norms(V)
        history.append(IKIterate(i, _frozen(theta), _frozen(V), w_err, v_err))
        done = w_err <= eomg and v_err <= ev
        if done or i >= max_iterations:
            break
        step = np.linalg.pinv(np.array(J).T) @ np.array(V)
        theta = [t + d for t, d in zip(theta, step.tolist())]
        i += 1
        V, J = error(theta)
    return IKResult(_frozen(theta), bool(done), i, w_err, v_err, tuple(history), frame)


def _prepare(name_screws, screws, M, T_sd, theta0, eomg, ev, max_iterations, target_tol=None):
    _, cols = screw_columns(name_screws, screws)
    _, M_t = transform_tuple("M", M)
    _, T_t = transform_tuple("T_sd", T_sd, target_tol)
    theta = angle_list("theta0", theta0, len(cols))
    eomg = as_positive("eomg", eomg)
    ev = as_positive("ev", ev)
    if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) or max_iterations < 0:
        raise ValueError(f"max_iterations: expected a non-negative integer; got {max_iterations!r}")
    return cols, M_t, T_t, theta, eomg, ev, int(max_iterations)


def ik_body(B, M, T_sd, theta0, eomg=1e-3, ev=1e-3, max_iterations=20) -> IKResult:
    """Newton–Raphson IK with the body twist, as Modern Robotics' ``IKinBody``.

    Iterates θ ← θ + J_b(θ)† V_b with [V_b] = log(T_sb(θ)⁻¹ T_sd) until
    ‖ω_b‖ ≤ eomg and ‖v_b‖ ≤ ev, or ``max_iterations`` updates were made.

    Parameters
    ----------
    B : array-like, shape (6, n), body screw axes
    M : array-like, shape (4, 4), home pose
    T_sd : array-like, shape (4, 4), desired pose of {b} in {s}
    theta0 : array-like, shape (n,), initial guess
    eomg, ev : float, tolerances on ‖ω_b‖ and ‖v_b‖
    max_iterations : int, 20 as in the course's ``IKinBody``

    Returns
    -------
    IKResult
        ``history`` holds every iterate with its V_b.

    Examples
    --------
    The example of Modern Robotics' ``IKinBody`` docstring:

    >>> B = np.array([[0, 0, -1, 2, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 1, 0, 0, 0.1]]).T
    >>> M = [[-1, 0, 0, 0], [0, 1, 0, 6], [0, 0, -1, 2], [0, 0, 0, 1]]
    >>> T = [[0, 1, 0, -5], [1, 0, 0, 4], [0, 0, -1, 1.6858], [0, 0, 0, 1]]
    >>> r = ik_body(B, M, T, [1.5, 2.5, 3], eomg=0.01, ev=0.001)
    >>> r.theta.round(4), r.success, r.iterations
    (array([1.5707, 2.9997, 3.1415]), True, 2)
    """
    cols, M_t, T_t, theta, eomg, ev, n_max = _prepare("B", B, M, T_sd, theta0, eomg, ev, max_iterations)
    return _classic(cols, M_t, T_t, theta, eomg, ev, n_max, "body")


#: How far from SE(3) a printed target may be (entries rounded to 4 decimals are within about 2e-4).
PRINTED_TOL = 1e-3


def ik_printed(frame: str, screws, M, T_sd, theta0, eomg=1e-3, ev=1e-3, max_iterations=20) -> IKResult:
    """Newton–Raphson on a target pose as a statement prints it: :func:`ik_body` (``frame="body"``, screws B) or
    :func:`ik_space` (``"space"``, screws S) with ``T_sd``'s entries rounded, so not quite in SE(3) (its rotation
    orthonormal within :data:`PRINTED_TOL`), iterated as ``IKinBody``/``IKinSpace`` run on those numbers: the
    error twist by the textbook's acos formulas (:func:`_log6_acos`), which on rounded numbers differ from the
    exact log by the rounding, enough to move the last iterate across a tolerance.

    Parameters
    ----------
    frame : {"body", "space"}
    screws : array-like, shape (6, n), B (body) or S (space)
    M, T_sd : array-like, shape (4, 4); theta0 : array-like, shape (n,); eomg, ev, max_iterations : as ik_body

    Examples
    --------
    >>> B = np.array([[0, 0, -1, 2, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 1, 0, 0, 0.1]]).T
    >>> M = [[-1, 0, 0, 0], [0, 1, 0, 6], [0, 0, -1, 2], [0, 0, 0, 1]]
    >>> T = [[0, 1, 0, -5], [1, 0, 0, 4], [0, 0, -1, 1.6858], [0, 0, 0, 1]]
    >>> ik_printed("body", B, M, np.round(T, 3), [1.5, 2.5, 3], 0.01, 0.001).success
    True
    """
    if frame not in ("body", "space"):
        raise ValueError(f"frame: expected 'body' or 'space'; got {frame!r}")
    name = "B" if frame == "body" else "S"
    cols, M_t, T_t, theta, eomg, ev, n_max = _prepare(name, screws, M, T_sd, theta0, eomg, ev, max_iterations, PRINTED_TOL)
    return _classic(cols, M_t, T_t, theta, eomg, ev, n_max, frame, _log6_acos)


def ik_space(S, M, T_sd, theta0, eomg=1e-3, ev=1e-3, max_iterations=20) -> IKResult:
    """Newton–Raphson IK with the space twist, as Modern Robotics' ``IKinSpace``.

    Iterates θ ← θ + J_s(θ)† V_s with V_s = [Ad_{T_sb}] V_b until
    ‖ω_s‖ ≤ eomg and ‖v_s‖ ≤ ev. Note that v_s is the velocity of the point at
    the {s} origin, not the tool position error; use ``solve_ik`` for keys.

    Parameters
    ----------
    S : array-like, shape (6, n), space screw axes
    M, T_sd : array-like, shape (4, 4)
    theta0 : array-like, shape (n,)
    eomg, ev : float
    max_iterations : int

    Returns
    -------
    IKResult
        ``history`` holds every iterate with its V_s; ``frame`` is ``"space"``.

    Examples
    --------
    >>> S = np.array([[0, 0, 1, 4, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, -1, -6, 0, -0.1]]).T
    >>> M = [[-1, 0, 0, 0], [0, 1, 0, 6], [0, 0, -1, 2], [0, 0, 0, 1]]
    >>> T = [[0, 1, 0, -5], [1, 0, 0, 4], [0, 0, -1, 1.6858], [0, 0, 0, 1]]
    >>> ik_space(S, M, T, [1.5, 2.5, 3], eomg=0.01, ev=0.001).theta.round(4)
    array([1.5707, 2.9997, 3.1415])
    """
    cols, M_t, T_t, theta, eomg, ev, n_max = _prepare("S", S, M, T_sd, theta0, eomg, ev, max_iterations)
    return _classic(cols, M_t, T_t, theta, eomg, ev, n_max, "space")


def _wrap(theta, revolute):
    """Revolute angles wrapped to (−π, π] (as :func:`~kinegrade.reference.se3.wrap_angle`)."""
    return [pi - ((pi - t) % (2.0 * pi)) if r else t for t, r in zip(theta, revolute)]


def solve_ik(
    S,
    M,
    T_sd,
    theta0=None,
    *,
    eomg=1e-7,
    ev=1e-7,
    max_iterations=500,
    limits=None,
    rng=None,
    restart_after=40,
) -> IKResult:
    """Robust IK: damped least squares on the body twist, with wrapping and restarts.

    Each step solves (J_bᵀJ_b + λI) Δθ = J_bᵀ V_b; a step that lowers ‖V_b‖
    is kept and λ shrinks, otherwise λ grows. After ``restart_after``
    iterations without success (or when λ explodes) the solve restarts from
    random joint values drawn from ``rng``. Revolute joints (unit ω, zero pitch)
    are wrapped to (−π, π]; with ``limits`` every iterate is clamped into them.

    Parameters
    ----------
    S : array-like, shape (6, n), space screw axes
    M : array-like, shape (4, 4), home pose of {b} in {s}
    T_sd : array-like, shape (4, 4), desired pose
    theta0 : array-like, shape (n,), optional
        First guess; zeros when omitted.
    eomg, ev : float
        Tolerances on ‖ω_b‖ and ‖v_b‖ of the final error twist.
    max_iterations : int
        Total iterations over all restarts.
    limits : array-like, shape (n, 2), optional
        Lower and upper joint limits.
    rng : numpy.random.Generator, optional
        Source of restart points; a fresh ``default_rng(0)`` when omitted, so
        the same call always gives the same answer.
    restart_after : int
        Iterations per attempt before a restart.

    Returns
    -------
    IKResult
        With ``frame="body"`` and the number of ``restarts`` used.

    Examples
    --------
    >>> S = [[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]]
    >>> M = [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    >>> from kinegrade.reference.poe import fk_space
    >>> r = solve_ik(S, M, fk_space(S, M, [0.3, -0.7]))
    >>> r.success, r.theta.round(6)
    (True, array([ 0.3, -0.7]))
    """
    _, cols_s = screw_columns("S", S)
    M_arr, M_t = transform_tuple("M", M)
    _, T_t = transform_tuple("T_sd", T_sd)
    n = len(cols_s)
    theta = [0.0] * n if theta0 is None else angle_list("theta0", theta0, n)
    eomg = as_positive("eomg", eomg)
    ev = as_positive("ev", ev)
    if rng is None:
        rng = np.random.default_rng(0)
    elif not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: expected a numpy.random.Generator; got {type(rng).__name__}")
    revolute = [
        abs(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - 1.0) < 1e-6
        and abs(c[0] * c[3] + c[1] * c[4] + c[2] * c[5]) < 1e-12
        for c in cols_s
    ]
    if limits is not None:
        lim = as_float_array("limits", limits)
        if lim.shape != (n, 2) or (lim[:, 0] > lim[:, 1]).any():
            raise ValueError(f"limits: expected an ({n}, 2) array of [lower, upper] per joint; got shape {lim.shape}")
        lo, hi = lim[:, 0].tolist(), lim[:, 1].tolist()
    else:
        lo = hi = None
    reach = max(1.0, sqrt(M_t[9] ** 2 + M_t[10] ** 2 + M_t[11] ** 2))

    def clamp(theta):
        theta = _wrap(theta, revolute)
        if lo is not None:
            theta = [min(max(t, a), b) for t, a, b in zip(theta, lo, hi)]
        return theta

    def random_start():
        if lo is not None:
            return rng.uniform(lo, hi).tolist()
        return [rng.uniform(-pi, pi) if r else rng.uniform(-reach, reach) for r in revolute]

    cols_b = [tuple(c) for c in body_screws_from_space(np.array(cols_s).T, M_arr).T.tolist()]

    def evaluate(theta):
        T_sb, J = K.fk_jacobian_body(cols_b, M_t, theta)
        V = _body_twist(T_sb, T_t)
        return V, J, V[0] ** 2 + V[1] ** 2 + V[2] ** 2 + V[3] ** 2 + V[4] ** 2 + V[5] ** 2

    theta = clamp(theta)
    V, J, err = evaluate(theta)
    history = []
    restarts = 0
    lam = 1e-3
    in_attempt = 0
    eye = np.eye(n)
    for i in range(max_iterations + 1):
        w_err, v_err = _norms(V)
        history.append(IKIterate(i, _frozen(theta), _frozen(V), w_err, v_err))
        if w_err <= eomg and v_err <= ev:
            break
        if i == max_iterations:
            break
        if in_attempt >= restart_after or lam > 1e6:
            theta = clamp(random_start())
            V, J, err = evaluate(theta)
            restarts += 1
            lam = 1e-3
            in_attempt = 0
            continue
        Jm = np.array(J).T
        JtJ = Jm.T @ Jm
        step = np.linalg.solve(JtJ + lam * (eye + np.diag(np.diag(JtJ))), Jm.T @ np.array(V))
        trial = clamp([t + d for t, d in zip(theta, step.tolist())])
        V_new, J_new, err_new = evaluate(trial)
        in_attempt += 1
        if err_new < err:
            theta, V, J, err = trial, V_new, J_new, err_new
            lam = max(lam * 0.3, 1e-12)
        else:
            lam *= 10.0
    success = w_err <= eomg and v_err <= ev
    return IKResult(
        _frozen(theta), bool(success), len(history) - 1, w_err, v_err, tuple(history), "body", restarts
    )
