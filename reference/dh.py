"""Denavit–Hartenberg kinematics: link transforms, FK, geometric Jacobian, PoE conversion.

A DH table ``dh`` is n×4 with columns ``(a, alpha, d, theta)``: the constant
parts of each row (radians); the joint variable adds to θ for a revolute (R)
joint and to d for a prismatic (P) joint.

- ``"standard"`` (seed 002, RVC ``Link``): ^{i−1}T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i);
  joint i moves about/along z_{i−1}.
- ``"modified"`` (Craig, seed 004): row i holds (a_{i−1}, α_{i−1}, d_i, θ_i) and
  ^{i−1}T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i); joint i moves about/along z_i.

The geometric Jacobian has rows ``[v; ω]``: v is the velocity of the origin of
frame n and ω the angular velocity, both in base-frame axes (RVC ``jacob0``).
It is not the space Jacobian J_s, whose rows are [ω; v] with v taken at the
base origin.
"""

from __future__ import annotations

from math import cos, sin

import numpy as np

from ._checks import (
    as_angles,
    as_convention,
    as_dh_table,
    as_float_array,
    as_joints,
    as_scalar,
    as_vector,
)
from .se3 import adjoint, inverse_transform, prismatic_screw, revolute_screw

__all__ = [
    "transform_from_dh",
    "link_transforms",
    "frames_dh",
    "fk_dh",
    "jacobian_dh",
    "dh_to_poe",
    "dh_from_degrees",
    "geometric_from_space_jacobian",
]


def _link(a, alpha, d, theta, convention):
    ca, sa, ct, st = cos(alpha), sin(alpha), cos(theta), sin(theta)
    if convention == "standard":
        return np.array([
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]) + 0.0
    return np.array([
        [ct, -st, 0.0, a],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0.0, 0.0, 0.0, 1.0],
    ]) + 0.0


def transform_from_dh(a, alpha, d, theta, convention) -> np.ndarray:
    """The link transform ^{i−1}T_i of one DH row (radians).

    Parameters
    ----------
    a, alpha, d, theta : float
        The row's parameters, joint variable included. For ``"modified"``,
        ``a`` and ``alpha`` are a_{i−1} and α_{i−1}.
    convention : {"standard", "modified"}

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> transform_from_dh(3, 0, 0, np.pi / 2, "standard").round(12) + 0.0
    array([[ 0., -1.,  0.,  0.],
           [ 1.,  0.,  0.,  3.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    >>> transform_from_dh(0, -np.pi / 2, 0, 0, "modified").round(12) + 0.0   # Craig's ¹₂T at θ2 = 0
    array([[ 1.,  0.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0., -1.,  0.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    convention = as_convention("convention", convention)
    return _link(
        as_scalar("a", a), as_scalar("alpha", alpha), as_scalar("d", d), as_scalar("theta", theta), convention
    )


def _check(dh, q, joints, convention):
    dh = as_dh_table("dh", dh)
    n = dh.shape[0]
    joints = as_joints("joints", joints, n)
    convention = as_convention("convention", convention)
    q = as_angles("q", q, n)
    return dh, q, joints, convention


def _rows(dh, q, joints):
    """(a, alpha, d, theta) per row with the joint variables added."""
    rows = dh.copy()
    for i, kind in enumerate(joints):
        rows[i, 3 if kind == "R" else 2] += q[i]
    return rows


def link_transforms(dh, q, joints, convention) -> list:
    """Every link transform ^{i−1}T_i, i = 1..n, at joint values q.

    Parameters
    ----------
    dh : array-like, shape (n, 4), columns (a, alpha, d, theta)
    q : array-like, shape (n,)
    joints : str, n letters R or P
    convention : {"standard", "modified"}

    Returns
    -------
    list of ndarray, shape (4, 4)

    Examples
    --------
    >>> [float(T[0, 3]) for T in link_transforms([[3, 0, 0, 0], [4, 0, 0, 0]], [0, 0], "RR", "standard")]
    [3.0, 4.0]
    """
    dh, q, joints, convention = _check(dh, q, joints, convention)
    return [_link(*row, convention) for row in _rows(dh, q, joints).tolist()]


def frames_dh(dh, q, joints, convention) -> list:
    """The poses ^0T_i of every link frame, i = 0..n (^0T_0 = I).

    Parameters
    ----------
    dh, q, joints, convention : as for :func:`fk_dh`

    Returns
    -------
    list of n + 1 ndarrays, shape (4, 4)

    Examples
    --------
    >>> [T[:2, 3].tolist() for T in frames_dh([[1, 0, 0, 0], [1, 0, 0, 0]], [0, np.pi / 2], "RR", "standard")][2]
    [1.0, 1.0]
    """
    frames = [np.eye(4)]
    for T in link_transforms(dh, q, joints, convention):
        frames.append(frames[-1] @ T)
    return frames


def fk_dh(dh, q, joints, convention) -> np.ndarray:
    """The pose ^0T_n of the last link frame from a DH table.

    Parameters
    ----------
    dh : array-like, shape (n, 4), columns (a, alpha, d, theta), radians
    q : array-like, shape (n,), joint variables
    joints : str, n letters R or P
    convention : {"standard", "modified"}

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    The seed-002 two-link arm (a1 = a2 = 0.5) at q = (45°, 170°):

    >>> T = fk_dh([[0.5, 0, 0, 0], [0.5, 0, 0, 0]], np.radians([45, 170]), "RR", "standard")
    >>> T[:2, :2].round(4)
    array([[-0.8192,  0.5736],
           [-0.5736, -0.8192]])
    """
    return frames_dh(dh, q, joints, convention)[-1]


def jacobian_dh(dh, q, joints, convention) -> np.ndarray:
    """The geometric Jacobian [v; ω] of the last frame's origin, in base axes.

    Column i is [z × (o_n − o); z] for a revolute joint and [z; 0] for a
    prismatic one, where z, o are the joint's axis and a point on it in the
    base frame: z_{i−1}, o_{i−1} (standard) or z_i, o_i (modified).

    Parameters
    ----------
    dh : array-like, shape (n, 4)
    q : array-like, shape (n,)
    joints : str
    convention : {"standard", "modified"}

    Returns
    -------
    ndarray, shape (6, n), rows [v; ω]

    Examples
    --------
    >>> J = jacobian_dh([[0.5, 0, 0, 0], [0.5, 0, 0, 0]], np.radians([45, 170]), "RR", "standard")
    >>> J[:2].round(4)
    array([[-0.0668,  0.2868],
           [-0.056 , -0.4096]])
    """
    dh, q, joints, convention = _check(dh, q, joints, convention)
    frames = frames_dh(dh, q, joints, convention)
    o_n = frames[-1][:3, 3]
    n = len(joints)
    J = np.zeros((6, n))
    for i, kind in enumerate(joints):
        F = frames[i] if convention == "standard" else frames[i + 1]
        z, o = F[:3, 2], F[:3, 3]
        if kind == "R":
            J[:3, i] = np.cross(z, o_n - o)
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J + 0.0


def dh_to_poe(dh, joints, convention):
    """The PoE description (S, B, M) of a DH robot.

    M = ^0T_n at q = 0; S_i is the joint's axis at q = 0 in the base frame;
    B = [Ad_{M⁻¹}] S. Then fk_space(S, M, q) = fk_dh(dh, q, joints, convention).

    Parameters
    ----------
    dh : array-like, shape (n, 4)
    joints : str
    convention : {"standard", "modified"}

    Returns
    -------
    S : ndarray, shape (6, n), space screws [ω; v]
    B : ndarray, shape (6, n), body screws
    M : ndarray, shape (4, 4)

    Examples
    --------
    >>> S, B, M = dh_to_poe([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard")
    >>> S.T.tolist()
    [[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, -1.0, 0.0]]
    >>> M[:3, 3].tolist()
    [2.0, 0.0, 0.0]
    """
    dh = as_dh_table("dh", dh)
    n = dh.shape[0]
    joints = as_joints("joints", joints, n)
    convention = as_convention("convention", convention)
    frames = frames_dh(dh, np.zeros(n), joints, convention)
    M = frames[-1]
    S = np.zeros((6, n))
    for i, kind in enumerate(joints):
        F = frames[i] if convention == "standard" else frames[i + 1]
        z, o = F[:3, 2], F[:3, 3]
        S[:, i] = revolute_screw(z, o) if kind == "R" else prismatic_screw(z)
    B = adjoint(inverse_transform(M)) @ S
    return S + 0.0, B + 0.0, M


def dh_from_degrees(dh, joints=None) -> np.ndarray:
    """A DH table with alpha (and theta) converted from degrees to radians.

    Parameters
    ----------
    dh : array-like, shape (n, 4), columns (a, alpha°, d, theta°)

    Returns
    -------
    ndarray, shape (n, 4), columns (a, alpha, d, theta) in radians

    Examples
    --------
    >>> dh_from_degrees([[0, 90, 0, 180]]).round(6)
    array([[0.      , 1.570796, 0.      , 3.141593]])
    """
    dh = as_dh_table("dh", dh).copy()
    dh[:, 1] = np.radians(dh[:, 1])
    dh[:, 3] = np.radians(dh[:, 3])
    return dh


def geometric_from_space_jacobian(J_s, p) -> np.ndarray:
    """The geometric Jacobian [v_p; ω] from the space Jacobian [ω; v_s].

    v_p = v_s + ω × p moves the reference point from the {s} origin to p, and
    the rows are reordered to [v; ω].

    Parameters
    ----------
    J_s : array-like, shape (6, n), rows [ω; v]
    p : array-like, shape (3,), the tool origin in {s}

    Returns
    -------
    ndarray, shape (6, n), rows [v; ω]

    Examples
    --------
    >>> geometric_from_space_jacobian([[0], [0], [1], [0], [0], [0]], [1, 0, 0]).ravel()
    array([0., 1., 0., 0., 0., 1.])
    """
    J = as_float_array("J_s", J_s)
    if J.ndim != 2 or J.shape[0] != 6:
        raise ValueError(f"J_s: expected a 6×n Jacobian with rows [ω; v]; got shape {J.shape}")
    p = as_vector("p", p, 3)
    w, v = J[:3], J[3:]
    v_p = v + np.cross(w.T, p).T
    return np.vstack([v_p, w]) + 0.0
