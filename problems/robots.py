"""Robots for problems: the Robot model, random generators and the named robots.

Random robots are drawn from an injected ``numpy.random.Generator`` and are
exact as displayed: hand-solvable robots have axes along ±x/±y/±z, integer
offsets and an axis-aligned tool frame (like the seeds' RRP and PRPR robots);
general robots use unit vectors and rotations whose entries are exact short
decimals (rational points on the sphere with denominators dividing a power of
ten), so what the student reads is exactly what the key was computed from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import permutations, product

import numpy as np

from .. import reference as ref


@dataclass(frozen=True)
class Joint:
    """One joint: type R or P, its axis and a point on it (in {s} at home), pitch, limits."""

    type: str
    axis: tuple
    point: tuple = (0.0, 0.0, 0.0)
    pitch: float = 0.0
    limits: tuple | None = None

    def screw(self) -> np.ndarray:
        if self.type == "P":
            return ref.prismatic_screw(self.axis)
        return ref.revolute_screw(self.axis, self.point, self.pitch)

    def to_dict(self) -> dict:
        d = {"type": self.type, "axis": [float(x) for x in self.axis], "point": [float(x) for x in self.point],
             "pitch": float(self.pitch)}
        if self.limits is not None:
            d["limits"] = [float(x) for x in self.limits]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Joint":
        limits = tuple(d["limits"]) if d.get("limits") is not None else None
        return cls(d["type"], tuple(d["axis"]), tuple(d.get("point", (0, 0, 0))), float(d.get("pitch", 0.0)), limits)


@dataclass(frozen=True)
class Robot:
    """A serial robot: joints at home in {s}, the home pose M of {b}, optionally its DH table.

    Attributes
    ----------
    name : str
    joints : tuple of Joint
    M : ndarray, shape (4, 4)
    dh : ndarray, shape (n, 4) or None, columns (a, alpha, d, theta)
    convention : "standard", "modified" or None
    """

    name: str
    joints: tuple
    M: np.ndarray
    dh: np.ndarray | None = None
    convention: str | None = None
    link_lengths: tuple = field(default=())
    tool: np.ndarray | None = None

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def joint_types(self) -> str:
        return "".join(j.type for j in self.joints)

    def screws_space(self) -> np.ndarray:
        """S, 6×n, one [ω; v] column per joint."""
        return np.array([j.screw() for j in self.joints]).T + 0.0

    def screws_body(self) -> np.ndarray:
        """B = [Ad_{M⁻¹}] S, 6×n."""
        return ref.body_screws_from_space(self.screws_space(), self.M)

    def revolute(self) -> np.ndarray:
        return np.array([j.type == "R" and j.pitch == 0 for j in self.joints])

    def fk(self, theta) -> np.ndarray:
        return ref.fk_space(self.screws_space(), self.M, theta)

    def to_dict(self) -> dict:
        d = {"name": self.name, "joints": [j.to_dict() for j in self.joints], "M": self.M.tolist()}
        if self.dh is not None:
            d["dh"] = self.dh.tolist()
            d["convention"] = self.convention
        if self.link_lengths:
            d["link_lengths"] = [float(x) for x in self.link_lengths]
        if self.tool is not None:
            d["tool"] = self.tool.tolist()
        return d

    def params(self) -> dict:
        """The standard ``robot`` entry of an instance's params."""
        if self.dh is not None:
            out = {"name": self.name, "joints": self.joint_types, "dh": self.dh.tolist(), "convention": self.convention}
            if self.tool is not None:
                out["tool"] = self.tool.tolist()
            return out
        return {"name": self.name, "joints": self.joint_types, "S": self.screws_space().tolist(),
                "B": self.screws_body().tolist(), "M": self.M.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Robot":
        dh = np.array(d["dh"], dtype=float) if d.get("dh") is not None else None
        tool = np.array(d["tool"], dtype=float) if d.get("tool") is not None else None
        return cls(d["name"], tuple(Joint.from_dict(j) for j in d["joints"]), np.array(d["M"], dtype=float),
                   dh, d.get("convention"), tuple(d.get("link_lengths", ())), tool)


def robot_from_dh(name, dh, joints, convention, limits=None, link_lengths=(), tool=None) -> Robot:
    """A Robot whose joints and M come from a DH table (via ``dh_to_poe``).

    ``tool`` is a fixed ^nT_tool on the last link; then M = ^0T_n(0) · tool.
    """
    dh = np.asarray(dh, dtype=float)
    S, _, M = ref.dh_to_poe(dh, joints, convention)
    if tool is not None:
        tool = np.asarray(tool, dtype=float)
        M = M @ tool
    out = []
    for i, kind in enumerate(joints):
        w, v = S[:3, i], S[3:, i]
        lim = tuple(limits[i]) if limits is not None else None
        if kind == "R":
            out.append(Joint("R", tuple(np.round(w, 15) + 0.0), tuple(np.round(np.cross(w, v), 15) + 0.0), 0.0, lim))
        else:
            out.append(Joint("P", tuple(np.round(v, 15) + 0.0), (0.0, 0.0, 0.0), 0.0, lim))
    return Robot(name, tuple(out), np.round(M, 15) + 0.0, dh, convention, tuple(link_lengths), tool)


# --- exact geometry --------------------------------------------------------------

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
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T + 0.0


# --- random robots ---------------------------------------------------------------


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
    return Robot(f"random {pattern} robot", tuple(out), transform(R, p))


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
    return Robot(f"random {pattern} robot", tuple(out), transform(nice_rotation(rng), p))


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
    return robot_from_dh(f"random {pattern} DH arm", dh, pattern, convention)


# --- named robots ------------------------------------------------------------------


def seed_rrp() -> Robot:
    """The 3-DoF RRP robot of seed 000."""
    return Robot("RRP robot (seed 000)", (
        Joint("R", (0.0, 0.0, -1.0), (-2.0, 0.0, -2.0)),
        Joint("R", (0.0, 0.0, -1.0), (-2.0, 0.0, -4.0)),
        Joint("P", (0.0, 0.0, -1.0)),
    ), transform([[0, 1, 0], [1, 0, 0], [0, 0, -1]], [0, 0, -6]))


def seed_prpr() -> Robot:
    """The 4-DoF PRPR robot of seed 000."""
    return Robot("PRPR robot (seed 000)", (
        Joint("P", (-1.0, 0.0, 0.0)),
        Joint("R", (-1.0, 0.0, 0.0), (-2.0, 2.0, 0.0)),
        Joint("P", (0.0, 1.0, 0.0)),
        Joint("R", (-1.0, 0.0, 0.0), (-2.0, 6.0, 0.0)),
    ), transform([[0, -1, 0], [-1, 0, 0], [0, 0, -1]], [-4, 6, 0]))


def seed_ik_workspace() -> Robot:
    """The 6-joint robot of the seed's IK Jupyter workspace (seed 000)."""
    S = np.array([[0, 0, 1, 0, 1, 0], [1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0],
                  [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]], float)
    joints = []
    for i in range(6):
        w, v = S[:3, i], S[3:, i]
        if np.linalg.norm(w) > 0.5:
            joints.append(Joint("R", tuple(w), tuple(np.cross(w, v) + 0.0)))
        else:
            joints.append(Joint("P", tuple(v)))
    return Robot("IK workspace robot (seed 000)", tuple(joints), transform(np.eye(3), [2, -4, 0]))


def planar_2r(l1=1.0, l2=1.0) -> Robot:
    return robot_from_dh("planar 2R arm", [[l1, 0, 0, 0], [l2, 0, 0, 0]], "RR", "standard", link_lengths=(l1, l2))


def planar_3r(l1=1.0, l2=1.0, l3=0.5) -> Robot:
    return robot_from_dh("planar 3R arm", [[l1, 0, 0, 0], [l2, 0, 0, 0], [l3, 0, 0, 0]], "RRR", "standard",
                         link_lengths=(l1, l2, l3))


def puma_560() -> Robot:
    """The PUMA 560 with Craig's modified DH table (seed 004), metres."""
    h = np.pi / 2
    dh = [[0, 0, 0, 0], [0, -h, 0, 0], [0.4318, 0, 0.15005, 0],
          [0.0203, -h, 0.4318, 0], [0, h, 0, 0], [0, -h, 0, 0]]
    limits = np.radians([[-160, 160], [-225, 45], [-45, 225], [-110, 170], [-100, 100], [-266, 266]])
    return robot_from_dh("PUMA 560", dh, "RRRRRR", "modified", limits)


def ur5() -> Robot:
    """Universal Robots UR5, standard DH (metres)."""
    h = np.pi / 2
    dh = [[0, h, 0.089159, 0], [-0.425, 0, 0, 0], [-0.39225, 0, 0, 0],
          [0, h, 0.10915, 0], [0, -h, 0.09465, 0], [0, 0, 0.0823, 0]]
    return robot_from_dh("UR5", dh, "RRRRRR", "standard")


def stanford_arm() -> Robot:
    """The Stanford arm (RRPRRR), standard DH (metres)."""
    h = np.pi / 2
    dh = [[0, -h, 0.412, 0], [0, h, 0.154, 0], [0, 0, 0.3, 0],
          [0, -h, 0, 0], [0, h, 0, 0], [0, 0, 0.263, 0]]
    return robot_from_dh("Stanford arm", dh, "RRPRRR", "standard")


def scara() -> Robot:
    """A SCARA (RRPR) like the Adept Cobra i600 of seed 004, standard DH (metres)."""
    dh = [[0.325, 0, 0.387, 0], [0.275, np.pi, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]
    return robot_from_dh("SCARA", dh, "RRPR", "standard")


NAMED = {
    "seed-rrp": seed_rrp,
    "seed-prpr": seed_prpr,
    "seed-ik-workspace": seed_ik_workspace,
    "planar-2r": planar_2r,
    "planar-3r": planar_3r,
    "puma-560": puma_560,
    "ur5": ur5,
    "stanford": stanford_arm,
    "scara": scara,
}


def named_robot(name: str) -> Robot:
    """One of :data:`NAMED`.

    Examples
    --------
    >>> named_robot("puma-560").joint_types
    'RRRRRR'
    """
    if name not in NAMED:
        raise ValueError(f"robot: unknown named robot {name!r}; expected one of {', '.join(NAMED)}")
    return NAMED[name]()


# --- poses ---------------------------------------------------------------------------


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


def nice_link_lengths(rng, k) -> tuple:
    """``k`` link lengths for planar arms, each 0.5, 1, 1.5 or 2."""
    return tuple(float(x) for x in rng.choice([0.5, 1.0, 1.5, 2.0], k))


def nearest_transform(T) -> np.ndarray:
    """A displayed (rounded) transform with its rotation projected onto SO(3) (the nearest rotation, by SVD)."""
    T = np.array(T, dtype=float)
    U, _, Vt = np.linalg.svd(T[:3, :3])
    T[:3, :3] = U @ Vt
    return T


def nice_degrees(rng, n, step=15) -> np.ndarray:
    """Angles that are multiples of ``step`` degrees in (−180, 180], as radians."""
    return np.radians(rng.integers(-180 // step + 1, 180 // step + 1, n) * step) + 0.0
