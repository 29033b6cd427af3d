"""Random robots, drawn from an injected ``numpy.random.Generator`` and exact as displayed.

Hand-solvable robots have axes along ±x/±y/±z, integer offsets and an axis-aligned tool frame
(like the lectures' RRP and PRPR robots); general robots use unit vectors and rotations whose
entries are exact short decimals; random DH tables have integer a, d and α ∈ {0, ±90°} for hand work.
"""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .exact import AXES, AXIS_ALIGNED_ROTATIONS, nice_axis, nice_rotation, transform
from .model import Joint, Robot, robot_from_dh


def _pattern(rng, joints, n):
    if joints is not None:
        joints = str(joints).upper()
        if not joints or set(joints) - {"R", "P"}:
            raise ValueError(f"joints: expected a string of R/P letters such as 'RRP'; got {joints!r}")
        return joints
    n = int(n)
    if not 1 <= n <= 7:
        raise ValueError(f"n: expected 1 to 7 joints; got {n}")
    return "".join("P" if rng.random() < 0.25 else "R" for _ in range(n))


def hand_robot(rng, joints=None, n=3) -> Robot:
    """A hand-solvable robot: axes along ±x/±y/±z, integer points, axis-aligned tool frame.

    Parameters
    ----------
    rng : numpy.random.Generator
    joints : str, optional, e.g. "RRP" (else ``n`` random joint types)
    n : int

    Examples
    --------
    >>> r = hand_robot(np.random.default_rng(0), "RRP")
    >>> r.joint_types, set(np.abs(r.screws_space()[:3]).ravel()) <= {0.0, 1.0}
    ('RRP', True)
    """
    pattern = _pattern(rng, joints, n)
    out = []
    here = np.zeros(3)
    for kind in pattern:
        # walk an axis-aligned chain: each joint 1–3 units from the last along ±x, ±y or ±z
        here = here + np.array(AXES[rng.integers(6)]) * rng.integers(1, 4)
        axis = AXES[rng.integers(6)]
        if kind == "R":
            out.append(Joint("R", axis, tuple(float(x) for x in here)))
        else:
            out.append(Joint("P", axis))
    R = AXIS_ALIGNED_ROTATIONS[rng.integers(len(AXIS_ALIGNED_ROTATIONS))]
    p = here + np.array(AXES[rng.integers(6)]) * rng.integers(1, 4)
    return Robot(f"{pattern} robot", tuple(out), transform(R, p))


def general_robot(rng, joints=None, n=6) -> Robot:
    """A general robot: exact-decimal unit axes, points on a 0.1 grid, a general tool rotation.

    Examples
    --------
    >>> r = general_robot(np.random.default_rng(0), n=6)
    >>> r.n, r.screws_space().shape
    (6, (6, 6))
    """
    pattern = _pattern(rng, joints, n)
    out = []
    for kind in pattern:
        axis = nice_axis(rng)
        if kind == "R":
            point = tuple(float(x) for x in np.round(rng.uniform(-1, 1, 3), 1) + 0.0)
            out.append(Joint("R", axis, point))
        else:
            out.append(Joint("P", axis))
    p = np.round(rng.uniform(-1.5, 1.5, 3), 1) + 0.0
    return Robot(f"{pattern} robot", tuple(out), transform(nice_rotation(rng), p))


def random_dh_robot(rng, joints=None, n=3, convention="standard", hand=True) -> Robot:
    """A random DH table: integer a, d and α ∈ {0, ±90°} for hand work; finer values otherwise.

    Examples
    --------
    >>> r = random_dh_robot(np.random.default_rng(0), "RRR")
    >>> r.dh.shape, r.convention
    ((3, 4), 'standard')
    """
    pattern = _pattern(rng, joints, n)
    m = len(pattern)
    if hand:
        alphas = rng.choice([0.0, 90.0, -90.0], m)
        a = rng.integers(0, 4, m).astype(float)
        d = rng.integers(0, 3, m).astype(float)
    else:
        alphas = rng.choice(np.arange(-180.0, 180.0, 15.0), m)
        a = np.round(rng.uniform(0, 1.5, m), 2)
        d = np.round(rng.uniform(0, 1, m), 2)
    theta = np.zeros(m)
    dh = np.column_stack([a, np.radians(alphas), d, theta]) + 0.0
    return robot_from_dh(f"{pattern} arm", ref.DHChain(dh, pattern, convention))
