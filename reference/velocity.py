"""Velocity kinematics: joint rates, tip-speed limits, manipulability, singularities, propagation.

Functions taking a Jacobian work with any row convention (a PoE J_s/J_b with
rows [ω; v], or a geometric DH Jacobian [v; ω]); the caller chooses the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_angles, as_float_array, as_vector
from .dh import as_chain, link_transforms

__all__ = [
    "joint_rates",
    "max_tip_speed",
    "manipulability",
    "manipulability_ellipsoid",
    "Ellipsoid",
    "SingularityAnalysis",
    "singularity_analysis",
    "is_singular",
    "LinkVelocities",
    "propagate_velocities",
]


def _jacobian(name, J):
    J = as_float_array(name, J)
    if J.ndim != 2 or J.shape[0] == 0 or J.shape[1] == 0:
        raise ValueError(f"{name}: expected a 2-D Jacobian (m×n); got shape {J.shape}")
    return J


def _rows(rows, m):
    if rows is None:
        return list(range(m))
    rows = [int(r) for r in rows]
    if not rows or any(r < 0 or r >= m for r in rows) or len(set(rows)) != len(rows):
        raise ValueError(f"rows: expected distinct row indices in 0..{m - 1}; got {rows}")
    return rows


def joint_rates(J, V, rows=None) -> np.ndarray:
    """θ̇ giving the tip velocity V: J[rows] θ̇ = V[rows].

    Square systems are solved exactly; an under-actuated arm keeps only the
    ``rows`` it can control (drop the rows of the uncontrolled directions); a redundant
    arm gets the minimum-norm rates J⁺V.

    Parameters
    ----------
    J : array-like, shape (m, n)
    V : array-like, shape (m,) or (len(rows),)
        The desired velocity, in the rows' order and frame.
    rows : sequence of int, optional
        The rows of J (and V) to satisfy; all when omitted.

    Returns
    -------
    ndarray, shape (n,)

    Raises
    ------
    ValueError
        If the selected square block is singular (the rates are unbounded).

    Examples
    --------
    The lecture's 2-link arm example: at (45°, 170°), tip moving at 0.1 along x:

    >>> from kinegrade.reference import DHChain, jacobian_dh
    >>> J = jacobian_dh(DHChain([[0.5, 0, 0, 0], [0.5, 0, 0, 0]], "RR", "standard"), np.radians([45, 170]))
    >>> joint_rates(J, [0.1, 0], rows=[0, 1]).round(4)
    array([-0.9435,  0.129 ])
    """
    J = _jacobian("J", J)
    rows = _rows(rows, J.shape[0])
    V = as_vector("V", V)
    if V.shape[0] == J.shape[0] and len(rows) != J.shape[0]:
        V = V[rows]
    if V.shape[0] != len(rows):
        raise ValueError(f"V: expected {len(rows)} components (one per selected row); got {V.shape[0]}")
    A = J[rows]
    if A.shape[0] == A.shape[1]:
        s = np.linalg.svd(A, compute_uv=False)
        if s[-1] <= 1e-12 * max(1.0, s[0]):
            raise ValueError(
                "J: the selected rows form a singular matrix (σ_min = "
                f"{s[-1]:.3g}); no finite joint rates give that velocity in every direction"
            )
        return np.linalg.solve(A, V) + 0.0
    return np.linalg.pinv(A) @ V + 0.0


def max_tip_speed(J, limits, direction, mode="component") -> float:
    """The fastest tip speed along ``direction`` with |θ̇_i| ≤ limits_i.

    ``mode="component"`` (the lecture's joint-rate-limit example) maximizes the velocity component
    dᵀJθ̇ with the other components free: Σ_i |dᵀJ_i| limit_i.
    ``mode="pure"`` maximizes s with Jθ̇ = s d exactly (the tip moves only along
    d), a linear program solved with scipy's ``linprog``.

    Parameters
    ----------
    J : array-like, shape (m, n), the rows of the velocities considered
    limits : float or array-like, shape (n,), joint-rate limits (> 0)
    direction : array-like, shape (m,), normalized here
    mode : {"component", "pure"}

    Returns
    -------
    float

    Examples
    --------
    The lecture's joint-rate-limit example, with its rounded Jacobian row for v_x (its 7.072;
    the exact Jacobian gives 20 a1 sin 45° = 7.0711):

    >>> round(max_tip_speed([[-0.0668, 0.2868]], 20, [1]), 3)
    7.072
    """
    J = _jacobian("J", J)
    m, n = J.shape
    lim = as_float_array("limits", limits)
    lim = np.full(n, float(lim)) if lim.ndim == 0 else as_vector("limits", lim, n)
    if (lim <= 0).any():
        raise ValueError(f"limits: expected positive joint-rate limits; got {lim.tolist()}")
    d = as_vector("direction", direction, m)
    norm = np.linalg.norm(d)
    if norm == 0:
        raise ValueError("direction: expected a non-zero direction")
    d = d / norm
    if mode == "component":
        return float(np.abs(d @ J) @ lim)
    if mode != "pure":
        raise ValueError(f"mode: expected 'component' or 'pure'; got {mode!r}")
    from scipy.optimize import linprog

    # variables (θ̇, s): maximize s subject to Jθ̇ − s d = 0, −lim ≤ θ̇ ≤ lim, s ≥ 0
    c = np.zeros(n + 1)
    c[-1] = -1.0
    A_eq = np.hstack([J, -d[:, None]])
    bounds = [(-l, l) for l in lim] + [(0, None)]
    res = linprog(c, A_eq=A_eq, b_eq=np.zeros(m), bounds=bounds, method="highs")
    if not res.success:  # pragma: no cover - the LP is always feasible (θ̇ = 0)
        raise RuntimeError(f"linprog failed: {res.message}")
    return float(res.x[-1])


def manipulability(J) -> float:
    """Yoshikawa's measure w = √det(J Jᵀ) (the product of J's singular values).

    Parameters
    ----------
    J : array-like, shape (m, n)

    Returns
    -------
    float, 0 at a singularity

    Examples
    --------
    >>> round(manipulability([[-0.0668, 0.2868], [-0.0561, -0.4096]]), 4)
    0.0435
    """
    J = _jacobian("J", J)
    s = np.linalg.svd(J, compute_uv=False)
    if J.shape[0] > J.shape[1]:
        return 0.0
    return float(np.prod(s))


@dataclass(frozen=True)
class Ellipsoid:
    """The velocity manipulability ellipsoid {Jθ̇ : ‖θ̇‖ ≤ 1}.

    Attributes
    ----------
    lengths : ndarray, shape (m,)
        Semi-axis lengths (singular values of J), longest first.
    axes : ndarray, shape (m, m)
        Unit semi-axis directions, one per column, in J's row space.
    measure : float
        Yoshikawa's √det(JJᵀ).
    condition : float
        σ_max / σ_min (``inf`` at a singularity).
    """

    lengths: np.ndarray
    axes: np.ndarray
    measure: float
    condition: float


def manipulability_ellipsoid(J) -> Ellipsoid:
    """The manipulability ellipsoid of J.

    Parameters
    ----------
    J : array-like, shape (m, n); pass the rows of interest (e.g. J[:2] for planar x, y)

    Returns
    -------
    Ellipsoid

    Examples
    --------
    >>> E = manipulability_ellipsoid([[2, 0], [0, 1]])
    >>> E.lengths, E.condition
    (array([2., 1.]), 2.0)
    """
    J = _jacobian("J", J)
    U, s, _ = np.linalg.svd(J)
    m = J.shape[0]
    lengths = np.zeros(m)
    lengths[: s.size] = s
    cond = float(s[0] / s[-1]) if s.size == m and s[-1] > 1e-15 * max(1.0, s[0]) else float("inf")
    axes = U * np.where(U.sum(axis=0) < 0, -1.0, 1.0)  # a deterministic sign
    return Ellipsoid(lengths, axes + 0.0, manipulability(J), cond)


@dataclass(frozen=True)
class SingularityAnalysis:
    """How close J is to a singularity, and which motions are lost.

    Attributes
    ----------
    singular : bool
        Rank below min(m, n).
    rank : int
    singular_values : ndarray
    lost_directions : ndarray, shape (m, k)
        Tip-velocity directions that no joint rates produce (left null space).
    null_motions : ndarray, shape (n, j)
        Joint-rate combinations that do not move the tip (right null space).
    """

    singular: bool
    rank: int
    singular_values: np.ndarray
    lost_directions: np.ndarray
    null_motions: np.ndarray


def singularity_analysis(J, tol=1e-9) -> SingularityAnalysis:
    """Rank, lost tip directions and self-motions of J.

    Parameters
    ----------
    J : array-like, shape (m, n)
    tol : float
        Singular values below tol·max(1, σ_max) count as zero.

    Returns
    -------
    SingularityAnalysis

    Examples
    --------
    A stretched-out 2R arm (θ2 = 0) cannot move its tip along the arm:

    >>> from kinegrade.reference import DHChain, jacobian_dh
    >>> a = singularity_analysis(jacobian_dh(DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard"), [0, 0])[:2])
    >>> a.singular, a.rank, np.abs(a.lost_directions.ravel()).round(6)
    (True, 1, array([1., 0.]))
    """
    J = _jacobian("J", J)
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J)
    cutoff = tol * max(1.0, s[0] if s.size else 0.0)
    rank = int((s > cutoff).sum())
    return SingularityAnalysis(
        rank < min(m, n), rank, s, U[:, rank:] + 0.0, Vt[rank:].T + 0.0
    )


def is_singular(J, tol=1e-9) -> bool:
    """Whether J loses rank (see :func:`singularity_analysis`).

    Examples
    --------
    >>> is_singular([[1, 2], [2, 4]]), is_singular([[1, 0], [0, 1]])
    (True, False)
    """
    return singularity_analysis(J, tol).singular


@dataclass(frozen=True)
class LinkVelocities:
    """Link-by-link velocities (Craig's propagation, §5.6).

    Attributes
    ----------
    omega, v : ndarray, shape (k, 3)
        ^iω_i and ^iv_i (angular velocity of link i and velocity of the origin
        of frame i, in frame i's axes) for frames 0..n, and the tool frame last
        when one was given.
    omega_base, v_base : ndarray, shape (3,)
        The last frame's ω and origin velocity in base-frame axes.
    """

    omega: np.ndarray
    v: np.ndarray
    omega_base: np.ndarray
    v_base: np.ndarray


def propagate_velocities(chain, q, q_dot, *legacy, convention="modified", tool=None) -> LinkVelocities:
    """ω and v link by link from the base (at rest) to the tip (the tool frame, if the chain has one).

    Modified (Craig): ^{i+1}ω_{i+1} = ^{i+1}_iR ^iω_i + θ̇_{i+1} ẑ and
    ^{i+1}v_{i+1} = ^{i+1}_iR (^iv_i + ^iω_i × ^iP_{i+1}) (+ ḋ_{i+1} ẑ for a prismatic
    joint). Standard DH: joint i acts about z_{i−1}, so its rate is added in
    frame i−1 before the transfer.

    Parameters
    ----------
    chain : DHChain
        Its ``tool`` (^nT_tool), when set, is a frame fixed to the last link, e.g.
        Craig's frame {3} at the tip of a 2-link arm.
    q, q_dot : array-like, shape (n,)

    Returns
    -------
    LinkVelocities

    Examples
    --------
    Craig's two-link example, tip frame {3} = Tx(l2) on link 2 (l1 = 1, l2 = 0.5):

    >>> from kinegrade.reference import DHChain
    >>> arm = DHChain([[0, 0, 0, 0], [1, 0, 0, 0]], "RR", "modified",
    ...               tool=[[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    >>> r = propagate_velocities(arm, [0, np.pi / 2], [1, 0])
    >>> r.v[-1].round(6) + 0.0   # [l1 s2 θ̇1, l1 c2 θ̇1 + l2 (θ̇1 + θ̇2), 0]
    array([1. , 0.5, 0. ])
    """
    chain = as_chain("propagate_velocities", chain, (legacy + (convention,))[:2] if legacy else (), tool)
    joints, convention, n = chain.joints, chain.convention, chain.n
    q = as_angles("q", q, n)
    q_dot = as_angles("q_dot", q_dot, n)
    links = link_transforms(chain, q)
    if chain.tool is not None:
        links.append(chain.tool)
    z = np.array([0.0, 0.0, 1.0])
    omegas, vs = [np.zeros(3)], [np.zeros(3)]
    R_0 = np.eye(3)
    for i, T in enumerate(links):
        R, P = T[:3, :3], T[:3, 3]
        w, v = omegas[-1], vs[-1]
        rate = q_dot[i] if i < n else 0.0
        kind = joints[i] if i < n else None
        if convention == "standard" and kind == "R":
            w = w + rate * z
        w_next = R.T @ w
        v_next = R.T @ (v + np.cross(w, P))
        if convention == "standard" and kind == "P":
            v_next = v_next + R.T @ (rate * z)
        if convention == "modified":
            if kind == "R":
                w_next = w_next + rate * z
            elif kind == "P":
                v_next = v_next + rate * z
        omegas.append(w_next)
        vs.append(v_next)
        R_0 = R_0 @ R
    return LinkVelocities(
        np.array(omegas) + 0.0, np.array(vs) + 0.0, R_0 @ omegas[-1] + 0.0, R_0 @ vs[-1] + 0.0
    )
