"""Validation of arguments at the public boundary of :mod:`kinegrade.reference`.

Every public function converts its inputs through these helpers, so that a bad
input raises one ``ValueError`` naming the argument, what it got and what was
expected, instead of a numpy traceback deep inside the math.
"""

from __future__ import annotations

from math import isfinite

import numpy as np

#: Tolerance on ``RᵀR = I`` and ``det R = 1`` for rotation parts of transforms.
ORTHONORMAL_TOL = 1e-6
#: Tolerance on the unit length of a screw axis (``‖ω‖ = 1`` or ``‖v‖ = 1``).
UNIT_TOL = 1e-6

CONVENTIONS = ("standard", "modified")


def _describe(x) -> str:
    """A short, printable description of a bad value for an error message."""
    try:
        arr = np.asarray(x)
    except Exception:  # pragma: no cover - exotic objects
        return type(x).__name__
    if arr.dtype == object or arr.ndim == 0:
        text = repr(x)
    else:
        text = f"an array of shape {arr.shape}"
        if arr.size <= 16 and arr.dtype.kind in "biuf":
            text += " " + np.array2string(arr.astype(float), precision=4, separator=", ")
    return text if len(text) <= 200 else text[:197] + "..."


def as_float_array(name: str, x) -> np.ndarray:
    """``x`` as a finite float64 array, or a ValueError naming ``name``."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name}: expected numbers (an array-like of floats); got {_describe(x)}"
        ) from None
    if not np.isfinite(arr).all():
        raise ValueError(f"{name}: expected finite numbers; got NaN or inf in {_describe(x)}")
    return arr


def as_scalar(name: str, x) -> float:
    """``x`` as a finite float."""
    arr = as_float_array(name, x)
    if arr.size != 1:
        raise ValueError(f"{name}: expected one number; got {_describe(x)}")
    return float(arr.reshape(()))


def as_vector(name: str, x, size: int | None = None) -> np.ndarray:
    """``x`` as a 1-D float array; columns ``(n, 1)`` and rows ``(1, n)`` are flattened."""
    arr = as_float_array(name, x)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.reshape(-1)
    elif arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a vector; got {_describe(x)}")
    if size is not None and arr.shape[0] != size:
        raise ValueError(f"{name}: expected a vector of length {size}; got {_describe(x)}")
    return arr


def as_rotation(name: str, R) -> np.ndarray:
    """``R`` as a 3×3 rotation matrix (orthonormal, det +1)."""
    arr = as_float_array(name, R)
    if arr.shape != (3, 3):
        raise ValueError(f"{name}: expected a 3×3 rotation matrix; got {_describe(R)}")
    _check_orthonormal(name, arr, R)
    return arr


def _check_orthonormal(name, arr, original):
    err = np.abs(arr.T @ arr - np.eye(3)).max()
    if err > ORTHONORMAL_TOL:
        raise ValueError(
            f"{name}: the rotation part is not orthonormal (max |RᵀR − I| = {err:.3g}, "
            f"expected ≤ {ORTHONORMAL_TOL:g}); got {_describe(original)}"
        )
    if np.linalg.det(arr) < 0:
        raise ValueError(
            f"{name}: the rotation part has determinant −1 (a reflection), expected +1; "
            f"got {_describe(original)}"
        )


def as_transform(name: str, T) -> np.ndarray:
    """``T`` as a 4×4 homogeneous transform in SE(3)."""
    arr = as_float_array(name, T)
    if arr.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4×4 homogeneous transform; got {_describe(T)}")
    bottom = arr[3]
    if abs(bottom[0]) + abs(bottom[1]) + abs(bottom[2]) + abs(bottom[3] - 1.0) > 1e-9:
        raise ValueError(
            f"{name}: the bottom row of a homogeneous transform must be [0, 0, 0, 1]; "
            f"got {np.array2string(bottom, precision=4, separator=', ')}"
        )
    _check_orthonormal(name, arr[:3, :3], T)
    return arr


def as_screws(name: str, S) -> np.ndarray:
    """``S`` as a 6×n matrix of unit screw axes, one column per joint.

    A single screw of shape ``(6,)`` becomes a 6×1 matrix. Each column must be
    a unit screw: ``‖ω‖ = 1``, or ``ω = 0`` and ``‖v‖ = 1``.
    """
    arr = as_float_array(name, S)
    if arr.ndim == 1 and arr.shape[0] == 6:
        arr = arr.reshape(6, 1)
    if arr.ndim != 2 or arr.shape[0] != 6 or arr.shape[1] == 0:
        raise ValueError(
            f"{name}: expected a 6×n matrix of screw axes [ω; v], one column per joint; "
            f"got {_describe(S)}"
        )
    w_norm = np.sqrt((arr[:3] ** 2).sum(axis=0))
    v_norm = np.sqrt((arr[3:] ** 2).sum(axis=0))
    revolute = np.abs(w_norm - 1.0) <= UNIT_TOL
    prismatic = (w_norm <= UNIT_TOL) & (np.abs(v_norm - 1.0) <= UNIT_TOL)
    bad = np.flatnonzero(~(revolute | prismatic))
    if bad.size:
        j = int(bad[0])
        raise ValueError(
            f"{name}: column {j + 1} is not a unit screw axis (‖ω‖ = {w_norm[j]:.6g}, "
            f"‖v‖ = {v_norm[j]:.6g}); expected ‖ω‖ = 1, or ω = 0 and ‖v‖ = 1"
        )
    return arr


def as_angles(name: str, theta, n: int) -> np.ndarray:
    """Joint values as a 1-D array of length ``n`` (columns are accepted)."""
    arr = as_float_array(name, theta)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.reshape(-1)
    if arr.ndim != 1 or arr.shape[0] != n:
        raise ValueError(
            f"{name}: expected {n} joint value{'s' if n != 1 else ''} (one per joint); "
            f"got {_describe(theta)}"
        )
    return arr


def as_angle_batch(name: str, thetas, n: int) -> np.ndarray:
    """A batch of joint vectors as an ``(N, n)`` array."""
    arr = as_float_array(name, thetas)
    if arr.ndim == 1 and n == 1:
        arr = arr.reshape(-1, 1)
    if arr.ndim != 2 or arr.shape[1] != n:
        raise ValueError(
            f"{name}: expected an (N, {n}) array of joint vectors, one row per configuration; "
            f"got {_describe(thetas)}"
        )
    return arr


def as_convention(name: str, convention) -> str:
    """The DH convention, ``"standard"`` or ``"modified"``."""
    if convention not in CONVENTIONS:
        raise ValueError(
            f"{name}: expected 'standard' (Rz·Tz·Tx·Rx) or 'modified' "
            f"(Craig: Rx·Tx·Rz·Tz); got {convention!r}"
        )
    return convention


def as_joints(name: str, joints, n: int) -> str:
    """A joint-type string of ``n`` letters R (revolute) or P (prismatic)."""
    if not isinstance(joints, str):
        raise ValueError(f"{name}: expected a string of R/P letters such as 'RRP'; got {joints!r}")
    letters = joints.upper()
    if len(letters) != n or set(letters) - {"R", "P"}:
        raise ValueError(
            f"{name}: expected {n} letters, each R (revolute) or P (prismatic), one per "
            f"row of the DH table; got {joints!r}"
        )
    return letters


def as_dh_table(name: str, dh) -> np.ndarray:
    """A DH table as an ``(n, 4)`` array with columns ``(a, alpha, d, theta)``."""
    arr = as_float_array(name, dh)
    if arr.ndim == 1 and arr.shape[0] == 4:
        arr = arr.reshape(1, 4)
    if arr.ndim != 2 or arr.shape[1] != 4 or arr.shape[0] == 0:
        raise ValueError(
            f"{name}: expected an n×4 DH table with columns (a, alpha, d, theta); "
            f"got {_describe(dh)}"
        )
    return arr


def as_positive(name: str, x) -> float:
    """A finite, strictly positive number."""
    value = as_scalar(name, x)
    if value <= 0:
        raise ValueError(f"{name}: expected a positive number; got {value!r}")
    return value


# --- fast paths for the single-configuration hot loops -------------------------
# Each returns plain Python floats for the scalar kernels. The checks are the
# same as above; on any failure the descriptive validator is called to word
# (and raise) the error.


def screw_columns(name: str, S):
    """(array, list of 6-lists): ``as_screws`` plus the columns as Python floats."""
    try:
        arr = np.asarray(S, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim not in (1, 2) or arr.shape[0] != 6:
        arr = as_screws(name, S)
        return arr, arr.T.tolist()
    if arr.ndim == 1:
        arr = arr.reshape(6, 1)
    cols = arr.T.tolist()
    if not cols:
        as_screws(name, S)
    for a, b, c, d, e, f in cols:
        w2 = a * a + b * b + c * c
        if -2e-6 <= w2 - 1.0 <= 2e-6:
            if isfinite(d + e + f):
                continue
        elif w2 <= 1e-12 and -2e-6 <= d * d + e * e + f * f - 1.0 <= 2e-6:
            continue
        arr = as_screws(name, S)
        return arr, arr.T.tolist()
    return arr, cols


def transform_tuple(name: str, T, tol: float = None):
    """``as_transform`` returning the 12-tuple (R row-major, p) of Python floats (``tol``: the orthonormality
    tolerance, :data:`ORTHONORMAL_TOL` unless given)."""
    try:
        arr = np.asarray(T, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.shape == (4, 4):
        r0, r1, r2, r3 = arr.tolist()
        a00, a01, a02, px = r0
        a10, a11, a12, py = r1
        a20, a21, a22, pz = r2
        ok = (
            abs(r3[0]) + abs(r3[1]) + abs(r3[2]) + abs(r3[3] - 1.0) <= 1e-9
            and isfinite(px + py + pz)
        )
        if ok:
            tol = ORTHONORMAL_TOL if tol is None else tol
            d0 = a00 * a00 + a10 * a10 + a20 * a20 - 1.0
            d1 = a01 * a01 + a11 * a11 + a21 * a21 - 1.0
            d2 = a02 * a02 + a12 * a12 + a22 * a22 - 1.0
            d3 = a00 * a01 + a10 * a11 + a20 * a21
            d4 = a00 * a02 + a10 * a12 + a20 * a22
            d5 = a01 * a02 + a11 * a12 + a21 * a22
            det = (
                a00 * (a11 * a22 - a12 * a21)
                - a01 * (a10 * a22 - a12 * a20)
                + a02 * (a10 * a21 - a11 * a20)
            )
            if (
                -tol <= d0 <= tol and -tol <= d1 <= tol and -tol <= d2 <= tol
                and -tol <= d3 <= tol and -tol <= d4 <= tol and -tol <= d5 <= tol
                and det > 0.0
            ):
                return arr, (a00, a01, a02, a10, a11, a12, a20, a21, a22, px, py, pz)
    arr = as_transform(name, T)
    r = arr.tolist()
    return arr, (*r[0][:3], *r[1][:3], *r[2][:3], r[0][3], r[1][3], r[2][3])


def angle_list(name: str, theta, n: int) -> list:
    """``as_angles`` as a list of Python floats."""
    return _float_list(name, theta, n, as_angles)


def vector_list(name: str, x, size: int) -> list:
    """``as_vector`` with a known size, as a list of Python floats."""
    return _float_list(name, x, size, as_vector)


def _float_list(name, x, size, slow):
    """A flat list of ``size`` finite floats (1-D, a row or a column), else ``slow`` words the error."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is not None and arr.size == size and (arr.ndim == 1 or (arr.ndim == 2 and 1 in arr.shape)):
        values = arr.reshape(-1).tolist()
        if isfinite(sum(values)):
            return values
    return slow(name, x, size).tolist()
