"""Rigid-body motions: so(3)/se(3) matrices, screws, exponentials, logarithms, adjoints.

Conventions (Modern Robotics, Lynch & Park 2017, ch. 3): twists and screws are 6-vectors
``[ω; v]``; a screw axis through point ``q`` with direction ``ŝ`` and pitch
``h`` is ``S = [ŝ; −ŝ × q + h ŝ]``; ``[Ad_T] = [[R, 0], [[p]R, R]]``.
Angles are in radians. Vectors are 1-D arrays here; answers written for
PrairieLearn are reshaped to columns by the problem layer.
"""

from __future__ import annotations

from math import cos, sin

import numpy as np

from . import _kernels as K
from ._checks import (
    as_float_array,
    as_rotation,
    as_scalar,
    as_transform,
    as_vector,
    transform_tuple,
    vector_list,
    UNIT_TOL,
)

__all__ = [
    "skew",
    "so3_to_vec",
    "twist_matrix",
    "twist_from_matrix",
    "revolute_screw",
    "prismatic_screw",
    "screw_from_axis",
    "exp_rotation",
    "log_rotation",
    "exp_twist",
    "log_transform",
    "adjoint",
    "inverse_transform",
    "transform_from_rotation_position",
    "transform_wrench",
    "project_to_se3",
    "rot_x",
    "rot_z",
    "trans_x",
    "trans_z",
    "wrap_angle",
]


def skew(w) -> np.ndarray:
    """The skew-symmetric matrix [w] with [w] x = w × x.

    Parameters
    ----------
    w : array-like, shape (3,)

    Returns
    -------
    ndarray, shape (3, 3)

    Examples
    --------
    >>> skew([1, 2, 3])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    x, y, z = as_vector("w", w, 3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]) + 0.0


def so3_to_vec(W) -> np.ndarray:
    """The vector w of a skew-symmetric matrix [w].

    Parameters
    ----------
    W : array-like, shape (3, 3), skew-symmetric

    Returns
    -------
    ndarray, shape (3,)

    Examples
    --------
    >>> so3_to_vec([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    array([1., 2., 3.])
    """
    arr = as_float_array("W", W)
    if arr.shape != (3, 3):
        raise ValueError(f"W: expected a 3×3 skew-symmetric matrix; got shape {arr.shape}")
    asym = np.abs(arr + arr.T).max()
    if asym > 1e-9 * max(1.0, np.abs(arr).max()):
        raise ValueError(f"W: expected a skew-symmetric matrix (W = −Wᵀ); max |W + Wᵀ| = {asym:.3g}")
    return np.array([arr[2, 1], arr[0, 2], arr[1, 0]])


def twist_matrix(V) -> np.ndarray:
    """The se(3) matrix [V] = [[[ω], v], [0, 0]] of a twist V = [ω; v].

    Parameters
    ----------
    V : array-like, shape (6,) or (6, 1), ordered [ω; v]

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> twist_matrix([0, 0, -1, 0, -2, 0])   # the lecture's RRP robot, joint 1
    array([[ 0.,  1.,  0.,  0.],
           [-1.,  0.,  0., -2.],
           [ 0.,  0.,  0.,  0.],
           [ 0.,  0.,  0.,  0.]])
    """
    V = as_vector("V", V, 6)
    out = np.zeros((4, 4))
    out[:3, :3] = skew(V[:3])
    out[:3, 3] = V[3:]
    return out


def twist_from_matrix(V_mat) -> np.ndarray:
    """The twist V = [ω; v] of an se(3) matrix [V].

    Parameters
    ----------
    V_mat : array-like, shape (4, 4), with skew-symmetric upper-left block and zero bottom row

    Returns
    -------
    ndarray, shape (6,)

    Examples
    --------
    >>> twist_from_matrix([[0, 1, 0, 0], [-1, 0, 0, -2], [0, 0, 0, 0], [0, 0, 0, 0]])
    array([ 0.,  0., -1.,  0., -2.,  0.])
    """
    arr = as_float_array("V_mat", V_mat)
    if arr.shape != (4, 4):
        raise ValueError(f"V_mat: expected a 4×4 se(3) matrix; got shape {arr.shape}")
    if np.abs(arr[3]).max() > 1e-9:
        raise ValueError(f"V_mat: the bottom row of an se(3) matrix must be zero; got {arr[3].tolist()}")
    w = so3_to_vec(arr[:3, :3])
    return np.concatenate([w, arr[:3, 3]])


def revolute_screw(axis, point, pitch=0.0) -> np.ndarray:
    """The screw axis S = [ŝ; −ŝ × q + h ŝ] of a joint turning about ``axis`` through ``point``.

    Parameters
    ----------
    axis : array-like, shape (3,)
        Direction ŝ of the joint axis (normalized here; must be non-zero).
    point : array-like, shape (3,)
        Any point q on the axis, in the same frame.
    pitch : float
        Screw pitch h (linear per angular speed); 0 for a revolute joint.

    Returns
    -------
    ndarray, shape (6,), [ω; v]

    Examples
    --------
    >>> revolute_screw([0, 0, -1], [-2, 0, -2])   # the lecture's RRP robot, joint 1 in {s}
    array([ 0.,  0., -1.,  0., -2.,  0.])
    """
    w = as_vector("axis", axis, 3)
    q = as_vector("point", point, 3)
    h = as_scalar("pitch", pitch)
    norm = float(np.linalg.norm(w))
    if norm < UNIT_TOL:
        raise ValueError(f"axis: expected a non-zero direction; got {w.tolist()}")
    w = w / norm
    v = -np.cross(w, q) + h * w
    return np.concatenate([w, v]) + 0.0  # + 0.0 turns -0.0 into 0.0


def prismatic_screw(axis) -> np.ndarray:
    """The screw axis S = [0; v̂] of a joint sliding along ``axis``.

    Parameters
    ----------
    axis : array-like, shape (3,)
        Direction of translation (normalized here; must be non-zero).

    Returns
    -------
    ndarray, shape (6,), [ω; v]

    Examples
    --------
    >>> prismatic_screw([0, 0, -2])
    array([ 0.,  0.,  0.,  0.,  0., -1.])
    """
    v = as_vector("axis", axis, 3)
    norm = float(np.linalg.norm(v))
    if norm < UNIT_TOL:
        raise ValueError(f"axis: expected a non-zero direction; got {v.tolist()}")
    return np.concatenate([np.zeros(3), v / norm]) + 0.0


def screw_from_axis(axis, point, pitch) -> np.ndarray:
    """A general screw axis; ``pitch = inf`` gives a pure translation along ``axis``.

    Parameters
    ----------
    axis, point : array-like, shape (3,)
    pitch : float or ``inf``

    Returns
    -------
    ndarray, shape (6,), [ω; v]

    Examples
    --------
    >>> screw_from_axis([0, 0, 1], [1, 0, 0], 0.5)
    array([ 0. ,  0. ,  1. ,  0. , -1. ,  0.5])
    """
    if isinstance(pitch, (int, float)) and np.isinf(pitch) and pitch > 0:
        return prismatic_screw(axis)
    return revolute_screw(axis, point, pitch)


def exp_rotation(omega, theta) -> np.ndarray:
    """R = e^{[ω̂]θ} by Rodrigues' formula.

    Parameters
    ----------
    omega : array-like, shape (3,), unit axis (or zero)
    theta : float, radians

    Returns
    -------
    ndarray, shape (3, 3)

    Examples
    --------
    >>> exp_rotation([0, 0, 1], np.pi / 2).round(12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    w = as_vector("omega", omega, 3)
    t = as_scalar("theta", theta)
    A = K.exp6(w[0], w[1], w[2], 0.0, 0.0, 0.0, t)
    return np.array(A[:9]).reshape(3, 3)


def log_rotation(R):
    """(ω̂, θ) with R = e^{[ω̂]θ} and θ ∈ [0, π]; ω̂ = 0 for the identity.

    Accurate near θ = 0 and near θ = π (atan2 and the symmetric part, never a
    clipped arccos).

    Parameters
    ----------
    R : array-like, shape (3, 3), a rotation matrix

    Returns
    -------
    omega : ndarray, shape (3,)
    theta : float

    Examples
    --------
    >>> w, t = log_rotation(exp_rotation([0, 1, 0], 3.0))
    >>> w.round(12) + 0.0, round(t, 12)
    (array([0., 1., 0.]), 3.0)
    """
    R = as_rotation("R", R)
    k, theta = K.log_rotation(*R.reshape(-1).tolist())
    return np.array(k), theta


def exp_twist(S, theta) -> np.ndarray:
    """The transform e^{[S]θ} (closed form: Rodrigues for R, G(θ)v for p).

    Parameters
    ----------
    S : array-like, shape (6,), a screw or twist [ω; v] (need not be unit)
    theta : float, the distance moved along the screw (radians for ‖ω‖ = 1)

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> exp_twist([0, 0, 0, 0, 0, -1], 0.75)   # prismatic along −z by 0.75
    array([[ 1.  ,  0.  ,  0.  ,  0.  ],
           [ 0.  ,  1.  ,  0.  ,  0.  ],
           [ 0.  ,  0.  ,  1.  , -0.75],
           [ 0.  ,  0.  ,  0.  ,  1.  ]])
    """
    S = vector_list("S", S, 6)
    t = theta if type(theta) is float else as_scalar("theta", theta)
    return K.to_array(K.exp6(*S, t))


def log_transform(T):
    """(S, θ) with T = e^{[S]θ}: the unit screw and the distance along it.

    ‖ω‖ = 1 and θ ∈ [0, π] when T rotates; for a pure translation ω = 0,
    ‖v‖ = 1 and θ = ‖p‖; for the identity S = 0 and θ = 0. Accurate to 1e-15
    near θ = 0 and θ = π.

    Parameters
    ----------
    T : array-like, shape (4, 4), in SE(3)

    Returns
    -------
    S : ndarray, shape (6,), [ω; v]
    theta : float

    Examples
    --------
    >>> S, theta = log_transform(exp_twist([0, 0, 1, 0, -2, 0], 0.5))
    >>> S.round(12) + 0.0, round(theta, 12)
    (array([ 0.,  0.,  1.,  0., -2.,  0.]), 0.5)
    """
    _, T_t = transform_tuple("T", T)
    S, theta = K.log6(T_t)
    return np.array(S) + 0.0, theta


def adjoint(T) -> np.ndarray:
    """The adjoint representation [Ad_T] = [[R, 0], [[p]R, R]].

    Maps twists in frame {b} to frame {s} when T = T_sb: V_s = [Ad_T_sb] V_b.

    Parameters
    ----------
    T : array-like, shape (4, 4), in SE(3)

    Returns
    -------
    ndarray, shape (6, 6)

    Examples
    --------
    >>> T = [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]
    >>> adjoint(T)[3:, :3]
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    T = as_transform("T", T)
    R = T[:3, :3]
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[3:, 3:] = R
    out[3:, :3] = skew(T[:3, 3]) @ R
    return out


def inverse_transform(T) -> np.ndarray:
    """T⁻¹ = [[Rᵀ, −Rᵀp], [0, 1]].

    Parameters
    ----------
    T : array-like, shape (4, 4), in SE(3)

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> inverse_transform([[0, -1, 0, 1], [1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    array([[ 0.,  1.,  0.,  0.],
           [-1.,  0.,  0.,  1.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    T = as_transform("T", T)
    return np.array(K.to_rows(K.inverse(K.from_matrix(T)))) + 0.0


def transform_from_rotation_position(R, p) -> np.ndarray:
    """The homogeneous transform [[R, p], [0, 1]].

    Parameters
    ----------
    R : array-like, shape (3, 3), rotation
    p : array-like, shape (3,)

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> transform_from_rotation_position(np.eye(3), [0, 0, -6])[:, 3]
    array([ 0.,  0., -6.,  1.])
    """
    R = as_rotation("R", R)
    p = as_vector("p", p, 3)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def transform_wrench(T_ba, F_b) -> np.ndarray:
    """The wrench F_a = [Ad_{T_ba}]ᵀ F_b expressed in frame {a}.

    Wrenches are ordered [m; f] (moment first), the dual of [ω; v], so that the
    power Vᵀ F is the same in every frame.

    Parameters
    ----------
    T_ba : array-like, shape (4, 4), the pose of {a} in {b}
    F_b : array-like, shape (6,), the wrench [m_b; f_b] in {b}

    Returns
    -------
    ndarray, shape (6,), [m_a; f_a]

    Examples
    --------
    >>> T_ba = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, 0, 1]]
    >>> transform_wrench(T_ba, [0, 0, 0, 1, 0, 0])   # {a} sits 1 above {b}
    array([ 0., -1.,  0.,  1.,  0.,  0.])
    """
    F = as_vector("F_b", F_b, 6)
    return adjoint(T_ba).T @ F + 0.0


def project_to_se3(T) -> np.ndarray:
    """The transform nearest to ``T``: its rotation block projected onto SO(3) by SVD.

    Used when a transform is shown rounded: the key is computed from the nearest
    exact transform to what the student reads (Modern Robotics' ``ProjectToSE3``).

    Parameters
    ----------
    T : array-like, shape (4, 4)

    Returns
    -------
    ndarray, shape (4, 4)

    Examples
    --------
    >>> T = project_to_se3([[0.7071, -0.7071, 0, 1], [0.7071, 0.7071, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])
    >>> bool(np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3))), T[:3, 3].tolist()
    (True, [1.0, 2.0, 3.0])
    """
    T = as_float_array("T", T)
    if T.shape != (4, 4):
        raise ValueError(f"T: expected a 4×4 transform; got shape {T.shape}")
    U, _, Vt = np.linalg.svd(T[:3, :3])
    out = np.array(T, dtype=float)
    R = U @ Vt
    if np.linalg.det(R) < 0:
        raise ValueError("T: its rotation block is closer to a reflection than to a rotation")
    out[:3, :3] = R
    out[3] = [0.0, 0.0, 0.0, 1.0]
    return out + 0.0


def _rot_x(a):
    c, s = cos(a), sin(a)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rot_z(a):
    c, s = cos(a), sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])


def _trans_x(d):
    return np.array([[1.0, 0, 0, d], [0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])


def _trans_z(d):
    return np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0], [0, 0, 1.0, d], [0, 0, 0, 1.0]])


def rot_x(angle) -> np.ndarray:
    """The 4×4 rotation about x by ``angle`` (radians).

    Examples
    --------
    >>> rot_x(np.pi / 2).round(12)[1:3, 1:3] + 0.0
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    return _rot_x(as_scalar("angle", angle)) + 0.0


def rot_z(angle) -> np.ndarray:
    """The 4×4 rotation about z by ``angle`` (radians).

    Examples
    --------
    >>> rot_z(np.pi / 2).round(12)[:2, :2] + 0.0
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    return _rot_z(as_scalar("angle", angle)) + 0.0


def trans_x(distance) -> np.ndarray:
    """The 4×4 translation by ``distance`` along x.

    Examples
    --------
    >>> trans_x(2.0)[:3, 3]
    array([2., 0., 0.])
    """
    return _trans_x(as_scalar("distance", distance))


def trans_z(distance) -> np.ndarray:
    """The 4×4 translation by ``distance`` along z.

    Examples
    --------
    >>> trans_z(2.0)[:3, 3]
    array([0., 0., 2.])
    """
    return _trans_z(as_scalar("distance", distance))


def wrap_angle(theta):
    """Angles wrapped to (−π, π], the one convention of both IK solvers.

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2).round(6)), float(wrap_angle(-np.pi)), float(wrap_angle(np.pi))
    (-1.570796, 3.141592653589793, 3.141592653589793)
    """
    t = np.asarray(theta, dtype=float)
    w = np.pi - np.mod(np.pi - t, 2 * np.pi)
    return w + 0.0
