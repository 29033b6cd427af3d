"""Denavit–Hartenberg kinematics: link transforms, FK, geometric Jacobian, PoE conversion.

A DH table ``dh`` is n×4 with columns ``(a, alpha, d, theta)``: the constant
parts of each row (radians); the joint variable adds to θ for a revolute (R)
joint and to d for a prismatic (P) joint.

Every function takes a :class:`DHChain` (the arm, built once; the robot toolbox's
``DHRobot``)
first and the joint values last: ``fk_dh(chain, q)``.

- ``"standard"`` (Denavit–Hartenberg; Corke's RVC ``Link``): ^{i−1}T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i);
  joint i moves about/along z_{i−1}.
- ``"modified"`` (Craig, *Introduction to Robotics*, ch. 3): row i holds (a_{i−1}, α_{i−1}, d_i, θ_i) and
  ^{i−1}T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i); joint i moves about/along z_i.

The geometric Jacobian has rows ``[v; ω]``: v is the velocity of the origin of
frame n and ω the angular velocity, both in base-frame axes (RVC ``jacob0``).
It is not the space Jacobian J_s, whose rows are [ω; v] with v taken at the
base origin.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from math import cos, sin

import numpy as np

from ._checks import as_angles, as_convention, as_dh_table, as_float_array, as_joints, as_scalar, as_transform, as_vector
from .se3 import adjoint, inverse_transform, prismatic_screw, revolute_screw, rot_x, trans_x

__all__ = [
    "DHChain",
    "as_chain",
    "transform_from_dh",
    "link_transforms",
    "frames_dh",
    "fk_dh",
    "jacobian_dh",
    "dh_to_poe",
    "dh_from_degrees",
    "geometric_from_space_jacobian",
]


@dataclass(frozen=True, eq=False)
class DHChain:
    """A serial arm given by its DH table.

    Attributes
    ----------
    dh : ndarray, shape (n, 4)
        Columns ``(a, alpha, d, theta)``, radians: the constant part of each row; the
        joint variable adds to θ (revolute) or d (prismatic). For ``"modified"`` (Craig)
        row i holds (a_{i−1}, α_{i−1}, d_i, θ_i).
    joints : str
        n letters, R (revolute) or P (prismatic).
    convention : {"standard", "modified"}
        ``"standard"``: ^{i−1}T_i = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i);
        ``"modified"``: ^{i−1}T_i = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(d_i).
    tool : ndarray, shape (4, 4), or None
        A frame fixed to the last link, ^nT_tool. When given, ``fk_dh``, ``jacobian_dh``
        and ``dh_to_poe`` are about the tool frame.

    Examples
    --------
    >>> arm = DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard")
    >>> arm.n, arm.fk([0, np.pi / 2])[:2, 3].round(12) + 0.0
    (2, array([1., 1.]))
    """

    dh: np.ndarray
    joints: str
    convention: str
    tool: np.ndarray | None = None

    def __post_init__(self):
        dh = as_dh_table("dh", self.dh).copy()
        dh.setflags(write=False)
        object.__setattr__(self, "dh", dh)
        object.__setattr__(self, "joints", as_joints("joints", self.joints, dh.shape[0]))
        object.__setattr__(self, "convention", as_convention("convention", self.convention))
        if self.tool is not None:
            tool = as_transform("tool", self.tool).copy()
            tool.setflags(write=False)
            object.__setattr__(self, "tool", tool)

    @property
    def n(self) -> int:
        """The number of joints."""
        return self.dh.shape[0]

    @classmethod
    def from_degrees(cls, dh, joints, convention, tool=None) -> "DHChain":
        """A chain from a table whose α and θ columns are in degrees.

        Examples
        --------
        >>> DHChain.from_degrees([[0, 90, 0, 0]], "R", "standard").dh[0, 1].round(6)
        np.float64(1.570796)
        """
        table = as_dh_table("dh", dh).copy()
        table[:, 1] = np.radians(table[:, 1])
        table[:, 3] = np.radians(table[:, 3])
        return cls(table, joints, convention, tool)

    def with_convention(self, convention) -> "DHChain":
        """The same arm described in the other convention (same tool pose for every q).

        Standard ∏ Rz Tz [Tx(a_i) Rx(α_i)] regroups, because Tx and Rx commute, as
        modified rows (a_{i−1}, α_{i−1}, d_i, θ_i) with a_0 = α_0 = 0 and the last
        Tx(a_n) Rx(α_n) moved into the tool. The reverse needs a_0 = α_0 = 0 (no fixed
        base transform).

        Raises
        ------
        ValueError
            For a modified table whose first row has a_0 or α_0 ≠ 0.

        Examples
        --------
        >>> std = DHChain([[1, np.pi / 2, 0.5, 0], [2, 0, 0, 0]], "RR", "standard")
        >>> mod = std.with_convention("modified")
        >>> q = [0.3, -0.4]
        >>> bool(np.allclose(std.fk(q), mod.fk(q))), mod.dh[:, 0].tolist()
        (True, [0.0, 1.0])
        """
        convention = as_convention("convention", convention)
        if convention == self.convention:
            return self
        dh = self.dh.copy()
        tool = np.eye(4) if self.tool is None else np.array(self.tool)
        if convention == "modified":
            out = dh.copy()
            out[1:, :2] = dh[:-1, :2]
            out[0, :2] = 0.0
            tail = trans_x(dh[-1, 0]) @ rot_x(dh[-1, 1])
            return DHChain(out, self.joints, "modified", _tidy(tail @ tool))
        if abs(dh[0, 0]) > 1e-12 or abs(dh[0, 1]) > 1e-12:
            raise ValueError(
                "convention: this modified table has a_0 or α_0 ≠ 0 (a fixed base transform), "
                f"which a standard table cannot express; got a_0 = {dh[0, 0]:g}, α_0 = {dh[0, 1]:g}"
            )
        out = dh.copy()
        out[:-1, :2] = dh[1:, :2]
        out[-1, :2] = 0.0
        return DHChain(out, self.joints, "standard", None if self.tool is None else self.tool)

    def fk(self, q) -> np.ndarray:
        """^0T_n (or ^0T_tool) at joint values q: :func:`kinegrade.reference.fk_dh`."""
        return fk_dh(self, q)

    def jacobian(self, q) -> np.ndarray:
        """The geometric Jacobian [v; ω] at q: :func:`kinegrade.reference.jacobian_dh`."""
        return jacobian_dh(self, q)

    def __repr__(self):
        return f"DHChain(joints={self.joints!r}, convention={self.convention!r}, dh={self.dh.tolist()!r}" + \
            (f", tool={self.tool.tolist()!r})" if self.tool is not None else ")")


def _tidy(T):
    T = np.round(np.asarray(T, dtype=float), 15) + 0.0
    return None if np.allclose(T, np.eye(4), rtol=0, atol=1e-15) else T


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


def _legacy(func, dh, joints, convention, tool=None) -> DHChain:
    warnings.warn(
        f"{func}(dh, ..., joints, convention) is deprecated: build the arm once with "
        f"DHChain(dh, joints, convention) and call {func}(chain, ...)",
        DeprecationWarning, stacklevel=3,
    )
    return DHChain(dh, joints, convention, tool)


def as_chain(func: str, chain, legacy=(), tool=None) -> DHChain:
    """``chain`` when it is a :class:`DHChain`; the old ``(dh, …, joints, convention)`` form
    is still read, with a DeprecationWarning, for one release."""
    if isinstance(chain, DHChain):
        if tool is not None:
            raise ValueError(f"{func}: got a DHChain and a tool; give the tool to the chain (DHChain(..., tool=T))")
        if legacy:
            raise ValueError(f"{func}: got a DHChain and extra arguments {legacy!r}; the chain holds joints and convention")
        return chain
    if len(legacy) != 2:
        raise ValueError(f"chain: expected a DHChain (DHChain(dh, joints, convention)); got {type(chain).__name__}")
    return _legacy(func, chain, legacy[0], legacy[1], tool)


def _rows(chain: DHChain, q):
    """(a, alpha, d, theta) per row with the joint variables added."""
    rows = chain.dh.copy()
    for i, kind in enumerate(chain.joints):
        rows[i, 3 if kind == "R" else 2] += q[i]
    return rows


def link_transforms(chain, q, *legacy) -> list:
    """Every link transform ^{i−1}T_i, i = 1..n, at joint values q (the tool not included).

    Parameters
    ----------
    chain : DHChain
    q : array-like, shape (n,)

    Returns
    -------
    list of n ndarrays, shape (4, 4)

    Examples
    --------
    >>> arm = DHChain([[3, 0, 0, 0], [4, 0, 0, 0]], "RR", "standard")
    >>> [float(T[0, 3]) for T in link_transforms(arm, [0, 0])]
    [3.0, 4.0]
    """
    chain = as_chain("link_transforms", chain, legacy)
    q = as_angles("q", q, chain.n)
    return [_link(*row, chain.convention) for row in _rows(chain, q).tolist()]


def frames_dh(chain, q, *legacy) -> list:
    """The poses ^0T_i of every link frame, i = 0..n (^0T_0 = I), then the tool frame if any.

    Parameters
    ----------
    chain : DHChain
    q : array-like, shape (n,)

    Returns
    -------
    list of n + 1 (n + 2 with a tool) ndarrays, shape (4, 4)

    Examples
    --------
    >>> arm = DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard")
    >>> [T[:2, 3].tolist() for T in frames_dh(arm, [0, np.pi / 2])][2]
    [1.0, 1.0]
    """
    chain = as_chain("frames_dh", chain, legacy)
    frames = [np.eye(4)]
    for T in link_transforms(chain, q):
        frames.append(frames[-1] @ T)
    if chain.tool is not None:
        frames.append(frames[-1] @ chain.tool)
    return frames


def fk_dh(chain, q, *legacy) -> np.ndarray:
    """The pose ^0T_n of the last link frame (^0T_tool when the chain has a tool).

    Parameters
    ----------
    chain : DHChain
    q : array-like, shape (n,), joint variables (radians for revolute joints)

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    A two-link planar arm (a1 = a2 = 0.5) at q = (45°, 170°):

    >>> arm = DHChain([[0.5, 0, 0, 0], [0.5, 0, 0, 0]], "RR", "standard")
    >>> fk_dh(arm, np.radians([45, 170]))[:2, :2].round(4)
    array([[-0.8192,  0.5736],
           [-0.5736, -0.8192]])
    """
    return frames_dh(as_chain("fk_dh", chain, legacy), q)[-1]


def jacobian_dh(chain, q, *legacy) -> np.ndarray:
    """The geometric Jacobian [v; ω] of the last frame's origin (the tool's, if any), in base axes.

    Column i is [z × (o_n − o); z] for a revolute joint and [z; 0] for a
    prismatic one, where z, o are the joint's axis and a point on it in the
    base frame: z_{i−1}, o_{i−1} (standard) or z_i, o_i (modified).

    Parameters
    ----------
    chain : DHChain
    q : array-like, shape (n,)

    Returns
    -------
    ndarray, shape (6, n), rows [v; ω]

    Examples
    --------
    >>> arm = DHChain([[0.5, 0, 0, 0], [0.5, 0, 0, 0]], "RR", "standard")
    >>> jacobian_dh(arm, np.radians([45, 170]))[:2].round(4)
    array([[-0.0668,  0.2868],
           [-0.056 , -0.4096]])
    """
    chain = as_chain("jacobian_dh", chain, legacy)
    frames = frames_dh(chain, q)
    o_n = frames[-1][:3, 3]
    J = np.zeros((6, chain.n))
    for i, kind in enumerate(chain.joints):
        F = frames[i] if chain.convention == "standard" else frames[i + 1]
        z, o = F[:3, 2], F[:3, 3]
        if kind == "R":
            J[:3, i] = np.cross(z, o_n - o)
            J[3:, i] = z
        else:
            J[:3, i] = z
    return J + 0.0


def dh_to_poe(chain, *legacy):
    """The PoE description (S, B, M) of a DH arm.

    M = ^0T_n (or ^0T_tool) at q = 0; S_i is the joint's axis at q = 0 in the base
    frame; B = [Ad_{M⁻¹}] S. Then fk_space(S, M, q) = fk_dh(chain, q).

    Parameters
    ----------
    chain : DHChain

    Returns
    -------
    S : ndarray, shape (6, n), space screws [ω; v]
    B : ndarray, shape (6, n), body screws
    M : ndarray, shape (4, 4)

    Examples
    --------
    >>> S, B, M = dh_to_poe(DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard"))
    >>> S.T.tolist()
    [[0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0, -1.0, 0.0]]
    >>> M[:3, 3].tolist()
    [2.0, 0.0, 0.0]
    """
    chain = as_chain("dh_to_poe", chain, legacy)
    frames = frames_dh(chain, np.zeros(chain.n))
    M = frames[-1]
    S = np.zeros((6, chain.n))
    for i, kind in enumerate(chain.joints):
        F = frames[i] if chain.convention == "standard" else frames[i + 1]
        z, o = F[:3, 2], F[:3, 3]
        S[:, i] = revolute_screw(z, o) if kind == "R" else prismatic_screw(z)
    B = adjoint(inverse_transform(M)) @ S
    return S + 0.0, B + 0.0, M


def dh_from_degrees(dh) -> np.ndarray:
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
