"""Exact geometry for problems: axes, rotations, angles and points whose printed decimals are exact.

What a student reads is exactly what the key was computed from: rotations from integer
quaternions whose squared norm divides a power of ten (entries such as 0.6, 0.8, 0.36, 0.48),
angles whose cosine and sine are 0, ±1, ±0.6 or ±0.8, multiples of 15°, and joint values on a
quarter grid.
"""

from __future__ import annotations

from itertools import permutations, product

import numpy as np

from .model import Robot


AXES = tuple(tuple(float(x) for x in v) for v in (
    (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)))


def _signed_permutations():
    out = []
    for perm in permutations(range(3)):
        for signs in product((1, -1), repeat=3):
            R = np.zeros((3, 3))
            for i, j in enumerate(perm):
                R[i, j] = signs[i]
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


AXIS_ALIGNED_ROTATIONS = tuple(_signed_permutations())  # the 24 rotations of the cube

# Integer quaternions whose squared norm divides a power of ten: their rotation
# matrices have exact short-decimal entries (e.g. 0.6, 0.8, 0.36, 0.48).
_NICE_QUATERNIONS = [
    q for q in product(range(-3, 4), repeat=4)
    if sum(x * x for x in q) in (5, 10, 20, 25) and q[0] >= 0
]


def nice_rotation(rng) -> np.ndarray:
    """A rotation whose entries are exact decimals with at most 2–3 digits."""
    w, x, y, z = _NICE_QUATERNIONS[rng.integers(len(_NICE_QUATERNIONS))]
    n = w * w + x * x + y * y + z * z
    R = np.array([
        [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
    ]) / n
    return np.round(R, 12) + 0.0


def nice_axis(rng) -> tuple:
    """A unit vector with exact short-decimal components (a column of a nice rotation)."""
    R = nice_rotation(rng)
    return tuple(R[:, rng.integers(3)])


def transform(R, p) -> np.ndarray:
    """[[R, p], [0, 1]] for exact data (no validation: R is built exact here)."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T + 0.0


def nice_theta(rng, robot: Robot, hand=True) -> np.ndarray:
    """Joint values: multiples of 0.25 rad for revolute joints and 0.25 for prismatic ones
    (hand work), or 2-decimal values otherwise; never all zero."""
    n = robot.n
    for _ in range(100):
        if hand:
            theta = np.where(robot.revolute(), rng.integers(-8, 9, n) * 0.25, rng.integers(-4, 5, n) * 0.25)
        else:
            theta = np.where(robot.revolute(), np.round(rng.uniform(-np.pi, np.pi, n), 2), np.round(rng.uniform(-1, 1, n), 2))
        if np.abs(theta).max() > 0:
            return theta + 0.0
    raise RuntimeError("could not draw a non-zero pose")  # pragma: no cover


#: Directions (cos, sin) with exact short decimals: the quarter turns and the 3-4-5 triangle's angles.
EXACT_DIRECTIONS = tuple(sorted({(c, s) for c, s in ((1, 0), (0, 1), (0.6, 0.8), (0.8, 0.6))
                                 for c, s in ((c, s), (-c, s), (c, -s), (-c, -s))}))


def exact_angles(rng, k) -> np.ndarray:
    """``k`` angles whose cosine and sine are exact short decimals (0, ±1, ±0.6, ±0.8), as radians.

    Sums and differences of them have exact cosines and sines too (0.36, 0.48, 0.28, 0.96, ...),
    so the tip of a planar arm at such angles lies at exact coordinates.

    Examples
    --------
    >>> a = exact_angles(np.random.default_rng(0), 3)
    >>> bool(np.all(np.abs(np.round(np.cos(a), 12) * 10 % 2 - np.round(np.cos(a) * 10 % 2, 12)) < 1e-9))
    True
    """
    picks = rng.integers(len(EXACT_DIRECTIONS), size=k)
    return np.array([np.arctan2(EXACT_DIRECTIONS[i][1], EXACT_DIRECTIONS[i][0]) for i in picks]) + 0.0


def exact_point(x) -> float:
    """A coordinate computed from exact data, with its floating-point noise removed (12 decimals)."""
    return float(np.round(x, 12)) + 0.0


def nice_link_lengths(rng, k) -> tuple:
    """``k`` link lengths for planar arms, each 0.5, 1, 1.5 or 2."""
    return tuple(float(x) for x in rng.choice([0.5, 1.0, 1.5, 2.0], k))


def nice_degrees(rng, n) -> np.ndarray:
    """``n`` angles that are multiples of 15° in [−165°, 165°], as radians.

    Examples
    --------
    >>> q = np.degrees(nice_degrees(np.random.default_rng(1), 4))
    >>> bool(np.allclose(q % 15, 0) and np.abs(q).max() <= 165)
    True
    """
    return np.radians(rng.integers(-11, 12, n) * 15.0) + 0.0
