"""The named robots of the course: the lectures' RRP, PRPR and IK robots, planar 2R/3R, PUMA 560, UR5,
the Stanford arm and a SCARA, each with the source of its data."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ... import reference as ref
from .exact import transform
from .model import Joint, Robot, _joint_from_screw, robot_from_dh


def lecture_rrp() -> Robot:
    """The 3-DoF RRP robot of the PoE lectures (joints 1 and 2 about −z, joint 3 along −z)."""
    return Robot("RRP robot", (
        Joint("R", (0.0, 0.0, -1.0), (-2.0, 0.0, -2.0)),
        Joint("R", (0.0, 0.0, -1.0), (-2.0, 0.0, -4.0)),
        Joint("P", (0.0, 0.0, -1.0)),
    ), transform([[0, 1, 0], [1, 0, 0], [0, 0, -1]], [0, 0, -6]))


def lecture_prpr() -> Robot:
    """The 4-DoF PRPR robot of the PoE lectures."""
    return Robot("PRPR robot", (
        Joint("P", (-1.0, 0.0, 0.0)),
        Joint("R", (-1.0, 0.0, 0.0), (-2.0, 2.0, 0.0)),
        Joint("P", (0.0, 1.0, 0.0)),
        Joint("R", (-1.0, 0.0, 0.0), (-2.0, 6.0, 0.0)),
    ), transform([[0, -1, 0], [-1, 0, 0], [0, 0, -1]], [-4, 6, 0]))


def lecture_ik_6r() -> Robot:
    """The 6-joint robot (RRRPRP) of the lectures' IK Jupyter workspace."""
    S = np.array([[0, 0, 1, 0, 1, 0], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0],
                  [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]], float)
    joints = tuple(_joint_from_screw(S[:, i]) for i in range(6))
    return Robot(f"{''.join(j.type for j in joints)} robot", joints, transform(np.eye(3), [2, -4, 0]))


def planar_2r(l1=1.0, l2=1.0) -> Robot:
    return robot_from_dh("planar 2R arm", ref.DHChain([[l1, 0, 0, 0], [l2, 0, 0, 0]], "RR", "standard"),
                         link_lengths=(l1, l2))


def planar_3r(l1=1.0, l2=1.0, l3=0.5) -> Robot:
    return robot_from_dh("planar 3R arm", ref.DHChain([[l1, 0, 0, 0], [l2, 0, 0, 0], [l3, 0, 0, 0]], "RRR", "standard"),
                         link_lengths=(l1, l2, l3))


def puma_560() -> Robot:
    """The PUMA 560 with Craig's modified DH table (Craig, *Introduction to Robotics*, §3.7), metres."""
    h = np.pi / 2
    dh = [[0, 0, 0, 0], [0, -h, 0, 0], [0.4318, 0, 0.15005, 0],
          [0.0203, -h, 0.4318, 0], [0, h, 0, 0], [0, -h, 0, 0]]
    limits = np.radians([[-160, 160], [-225, 45], [-45, 225], [-110, 170], [-100, 100], [-266, 266]])
    return robot_from_dh("PUMA 560", ref.DHChain(dh, "RRRRRR", "modified"), limits)


def ur5() -> Robot:
    """Universal Robots UR5, standard DH (metres; Universal Robots' published table)."""
    h = np.pi / 2
    dh = [[0, h, 0.089159, 0], [-0.425, 0, 0, 0], [-0.39225, 0, 0, 0],
          [0, h, 0.10915, 0], [0, -h, 0.09465, 0], [0, 0, 0.0823, 0]]
    return robot_from_dh("UR5", ref.DHChain(dh, "RRRRRR", "standard"))


def stanford_arm() -> Robot:
    """The Stanford arm (RRPRRR), standard DH (metres; Spong, Hutchinson & Vidyasagar, §3.3)."""
    h = np.pi / 2
    dh = [[0, -h, 0.412, 0], [0, h, 0.154, 0], [0, 0, 0.3, 0],
          [0, -h, 0, 0], [0, h, 0, 0], [0, 0, 0.263, 0]]
    return robot_from_dh("Stanford arm", ref.DHChain(dh, "RRPRRR", "standard"))


def scara() -> Robot:
    """A SCARA (RRPR) like the Adept Cobra i600 of the DH lectures, standard DH (metres)."""
    dh = [[0.325, 0, 0.387, 0], [0.275, np.pi, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]
    return robot_from_dh("SCARA", ref.DHChain(dh, "RRPR", "standard"))


NAMED = {
    "lecture-rrp": lecture_rrp,
    "lecture-prpr": lecture_prpr,
    "lecture-ik-6r": lecture_ik_6r,
    "planar-2r": planar_2r,
    "planar-3r": planar_3r,
    "puma-560": puma_560,
    "ur5": ur5,
    "stanford": stanford_arm,
    "scara": scara,
}

#: Earlier names of the lecture robots, still accepted in specs.
ALIASES = {"seed-rrp": "lecture-rrp", "seed-prpr": "lecture-prpr", "seed-ik-workspace": "lecture-ik-6r"}


@lru_cache(maxsize=None)
def named_robot(name: str) -> Robot:
    """One of :data:`NAMED`.

    Examples
    --------
    >>> named_robot("puma-560").joint_types
    'RRRRRR'
    """
    name = ALIASES.get(name, name)
    if name not in NAMED:
        raise ValueError(f"robot: unknown named robot {name!r}; expected one of {', '.join(NAMED)}")
    return NAMED[name]()
