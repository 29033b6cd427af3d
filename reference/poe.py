"""Product-of-exponentials forward kinematics and the space and body Jacobians.

One argument order everywhere: screws, home pose, joint values. Screw lists
``S`` (space frame) and ``B`` (body frame) are 6×n with one ``[ω; v]`` column
per joint; ``M`` is the home pose of the tool frame {b} in the fixed frame {s}.
"""

from __future__ import annotations

import numpy as np

from . import _kernels as K
from ._checks import angle_list, as_angle_batch, as_screws, as_transform, screw_columns, transform_tuple
from .se3 import adjoint, inverse_transform

__all__ = [
    "fk_space",
    "fk_body",
    "jacobian_space",
    "jacobian_body",
    "body_screws_from_space",
    "space_screws_from_body",
    "fk_space_batch",
    "jacobian_space_batch",
    "fk_jacobian_space_batch",
]


def fk_space(S, M, theta) -> np.ndarray:
    """T_sb(θ) = e^{[S1]θ1} ⋯ e^{[Sn]θn} M (space form of the PoE formula).

    Parameters
    ----------
    S : array-like, shape (6, n), space screw axes [ω; v], one column per joint
    M : array-like, shape (4, 4), home pose of {b} in {s}
    theta : array-like, shape (n,) or (n, 1), joint values (rad for revolute)

    Returns
    -------
    T_sb : ndarray, shape (4, 4)

    Examples
    --------
    The lecture's RRP robot (joint 1 and 2 about −z, joint 3 along −z):

    >>> S = [[0, 0, 0], [0, 0, 0], [-1, -1, 0], [0, 0, 0], [-2, -2, 0], [0, 0, -1]]
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> fk_space(S, M, [0.25, 0.5, 0.75]).round(8)[:3]
    array([[ 0.68163876,  0.73168887,  0.        , -0.53662226],
           [ 0.73168887, -0.68163876,  0.        , -1.36327752],
           [ 0.        ,  0.        , -1.        , -6.75      ]])
    """
    _, cols = screw_columns("S", S)
    _, M_t = transform_tuple("M", M)
    theta = angle_list("theta", theta, len(cols))
    return np.fromiter(K.fk_space(cols, M_t, theta), float, 16).reshape(4, 4)


def fk_body(B, M, theta) -> np.ndarray:
    """T_sb(θ) = M e^{[B1]θ1} ⋯ e^{[Bn]θn} (body form of the PoE formula).

    Parameters
    ----------
    B : array-like, shape (6, n), body screw axes [ω; v] in {b}, one column per joint
    M : array-like, shape (4, 4), home pose of {b} in {s}
    theta : array-like, shape (n,) or (n, 1)

    Returns
    -------
    T_sb : ndarray, shape (4, 4)

    Examples
    --------
    >>> B = [[0, 0, 0], [0, 0, 0], [1, 1, 0], [-2, -2, 0], [0, 0, 0], [0, 0, 1]]
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> fk_body(B, M, [0.25, 0.5, 0.75]).round(8)[2]
    array([ 0.  ,  0.  , -1.  , -6.75])
    """
    _, cols = screw_columns("B", B)
    _, M_t = transform_tuple("M", M)
    theta = angle_list("theta", theta, len(cols))
    return K.to_array(K.fk_body(cols, M_t, theta))


def jacobian_space(S, theta) -> np.ndarray:
    """The space Jacobian J_s(θ), rows [ω; v], with V_s = J_s θ̇.

    Column i is [Ad_{e^{[S1]θ1}⋯e^{[S_{i−1}]θ_{i−1}}}] S_i; the first column is S_1.

    Parameters
    ----------
    S : array-like, shape (6, n), space screw axes
    theta : array-like, shape (n,)

    Returns
    -------
    J_s : ndarray, shape (6, n)

    Examples
    --------
    The lecture's PRPR robot at θ = (0, 0.5, 0.75, 1), third column:

    >>> S = [[0, -1, 0, -1], [0, 0, 0, 0], [0, 0, 0, 0],
    ...      [-1, 0, 0, 0], [0, 0, 1, 0], [0, 2, 0, 6]]
    >>> jacobian_space(S, [0, 0.5, 0.75, 1.0])[:, 2].round(8) + 0.0
    array([ 0.        ,  0.        ,  0.        ,  0.        ,  0.87758256,
           -0.47942554])
    """
    _, cols = screw_columns("S", S)
    theta = angle_list("theta", theta, len(cols))
    return np.array(K.jacobian_space_columns(cols, theta)).T.copy()


def jacobian_body(B, theta) -> np.ndarray:
    """The body Jacobian J_b(θ), rows [ω; v], with V_b = J_b θ̇.

    Column n is B_n; column i is [Ad_{e^{−[Bn]θn}⋯e^{−[B_{i+1}]θ_{i+1}}}] B_i.
    Equivalently J_b = [Ad_{T_bs}] J_s.

    Parameters
    ----------
    B : array-like, shape (6, n), body screw axes
    theta : array-like, shape (n,)

    Returns
    -------
    J_b : ndarray, shape (6, n)

    Examples
    --------
    >>> jacobian_body([[0, 0], [0, 0], [1, 1], [0, 0], [-1, 0], [0, 0]], [0, 0])
    array([[ 0.,  0.],
           [ 0.,  0.],
           [ 1.,  1.],
           [ 0.,  0.],
           [-1.,  0.],
           [ 0.,  0.]])
    """
    _, cols = screw_columns("B", B)
    theta = angle_list("theta", theta, len(cols))
    return np.array(K.fk_jacobian_body(cols, K.IDENTITY, theta)[1]).T.copy()


def body_screws_from_space(S, M) -> np.ndarray:
    """B = [Ad_{M⁻¹}] S: the joint screws expressed in the home tool frame.

    Parameters
    ----------
    S : array-like, shape (6, n)
    M : array-like, shape (4, 4)

    Returns
    -------
    B : ndarray, shape (6, n)

    Examples
    --------
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> body_screws_from_space([[0], [0], [-1], [0], [-2], [0]], M).ravel() + 0.0
    array([ 0.,  0.,  1., -2.,  0.,  0.])
    """
    S = as_screws("S", S)
    M = as_transform("M", M)
    return adjoint(inverse_transform(M)) @ S + 0.0


def space_screws_from_body(B, M) -> np.ndarray:
    """S = [Ad_M] B: the joint screws expressed in the fixed frame.

    Parameters
    ----------
    B : array-like, shape (6, n)
    M : array-like, shape (4, 4)

    Returns
    -------
    S : ndarray, shape (6, n)

    Examples
    --------
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> space_screws_from_body([[0], [0], [1], [-2], [0], [0]], M).ravel() + 0.0
    array([ 0.,  0., -1.,  0., -2.,  0.])
    """
    B = as_screws("B", B)
    M = as_transform("M", M)
    return adjoint(M) @ B + 0.0


def _batch_exp(w, v, theta):
    """Exponentials of one screw (ω, v) at N joint values: R (N, 3, 3), p (N, 3)."""
    n_w = float(np.sqrt(w @ w))
    if n_w < 0.5:  # prismatic: ω = 0, ‖v‖ = 1
        R = np.broadcast_to(np.eye(3), (theta.shape[0], 3, 3))
        return R, theta[:, None] * v
    k = w / n_w
    ang = theta * n_w
    s = np.sin(ang)
    c1 = 2.0 * np.sin(0.5 * ang) ** 2
    Kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    K2 = Kx @ Kx
    R = np.eye(3) + s[:, None, None] * Kx + c1[:, None, None] * K2
    u = v / n_w
    p = ang[:, None] * u + c1[:, None] * (Kx @ u) + (ang - s)[:, None] * (K2 @ u)
    return R, p


def _cross(a, b):
    """Row-wise cross products of (N, 3) arrays (numpy's generic ``cross`` is several times slower)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _batch_fk_jacobian(S, thetas, with_jacobian):
    """(R, p) of e^{[S1]θ1}⋯e^{[Sn]θn} over the batch, and J_s if asked."""
    N, n = thetas.shape
    J = np.empty((N, 6, n)) if with_jacobian else None
    R = np.broadcast_to(np.eye(3), (N, 3, 3))
    p = np.zeros((N, 3))
    for i in range(n):
        if with_jacobian:
            w = R @ S[:3, i]
            J[:, :3, i] = w
            J[:, 3:, i] = _cross(p, w) + R @ S[3:, i]
        Ri, pi = _batch_exp(S[:3, i], S[3:, i], thetas[:, i])
        p = np.einsum("nij,nj->ni", R, pi) + p
        R = R @ Ri
    return R, p, J


def _batch_with_home(R, p, M):
    T = np.zeros((R.shape[0], 4, 4))
    T[:, :3, :3] = R @ M[:3, :3]
    T[:, :3, 3] = R @ M[:3, 3] + p
    T[:, 3, 3] = 1.0
    return T


def fk_space_batch(S, M, thetas) -> np.ndarray:
    """T_sb(θ) for N configurations at once (vectorized space PoE).

    Parameters
    ----------
    S : array-like, shape (6, n)
    M : array-like, shape (4, 4)
    thetas : array-like, shape (N, n), one configuration per row

    Returns
    -------
    T_sb : ndarray, shape (N, 4, 4)

    Examples
    --------
    >>> S = [[0], [0], [1], [0], [0], [0]]
    >>> fk_space_batch(S, np.eye(4), [[0.0], [np.pi]])[:, 0, 0].round(12)
    array([ 1., -1.])
    """
    S = as_screws("S", S)
    M = as_transform("M", M)
    thetas = as_angle_batch("thetas", thetas, S.shape[1])
    R, p, _ = _batch_fk_jacobian(S, thetas, with_jacobian=False)
    return _batch_with_home(R, p, M)


def jacobian_space_batch(S, thetas) -> np.ndarray:
    """J_s(θ) for N configurations at once.

    Parameters
    ----------
    S : array-like, shape (6, n)
    thetas : array-like, shape (N, n)

    Returns
    -------
    J_s : ndarray, shape (N, 6, n)

    Examples
    --------
    >>> S = [[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]]
    >>> jacobian_space_batch(S, [[0, 0], [np.pi / 2, 0]])[1, :, 1].round(12) + 0.0
    array([0., 0., 1., 1., 0., 0.])
    """
    S = as_screws("S", S)
    thetas = as_angle_batch("thetas", thetas, S.shape[1])
    return _batch_fk_jacobian(S, thetas, with_jacobian=True)[2]


def fk_jacobian_space_batch(S, M, thetas):
    """(T_sb, J_s) for N configurations in one pass over the joints.

    Parameters
    ----------
    S : array-like, shape (6, n)
    M : array-like, shape (4, 4)
    thetas : array-like, shape (N, n)

    Returns
    -------
    T_sb : ndarray, shape (N, 4, 4)
    J_s : ndarray, shape (N, 6, n)

    Examples
    --------
    >>> T, J = fk_jacobian_space_batch([[0], [0], [1], [0], [0], [0]], np.eye(4), [[0.0]])
    >>> T.shape, J.shape
    ((1, 4, 4), (1, 6, 1))
    """
    S = as_screws("S", S)
    M = as_transform("M", M)
    thetas = as_angle_batch("thetas", thetas, S.shape[1])
    R, p, J = _batch_fk_jacobian(S, thetas, with_jacobian=True)
    return _batch_with_home(R, p, M), J
