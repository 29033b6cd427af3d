"""Robots for problems: the Robot model, random generators and the named robots.

Random robots are drawn from an injected ``numpy.random.Generator`` and are
exact as displayed: hand-solvable robots have axes along ±x/±y/±z, integer
offsets and an axis-aligned tool frame (like the lectures' RRP and PRPR robots);
general robots use unit vectors and rotations whose entries are exact short
decimals (rational points on the sphere with denominators dividing a power of
ten), so what the student reads is exactly what the key was computed from.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache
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


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial robot, built once: joints at home in {s}, the home pose M of {b}, its DH chain if it has one.

    The one robot model of kinegrade: problems, figures, ``kinegrade solve`` and the
    grader's IK checks all take it (or its dict). Like Robotics Toolbox's robots, only
    the joint values vary: ``robot.fk(theta)``, ``robot.jacobian_space(theta)``.

    Attributes
    ----------
    name : str
        How a student would name it ("RRP robot", "PUMA 560").
    joints : tuple of Joint
    M : ndarray, shape (4, 4)
    chain : DHChain or None
        The DH description, for robots given by a DH table.
    link_lengths : tuple of float
        For planar arms.
    """

    name: str
    joints: tuple
    M: np.ndarray
    chain: ref.DHChain | None = None
    link_lengths: tuple = field(default=())

    def __post_init__(self):
        M = np.array(self.M, dtype=float)
        M.setflags(write=False)
        object.__setattr__(self, "M", M)
        object.__setattr__(self, "joints", tuple(self.joints))

    @property
    def n(self) -> int:
        return len(self.joints)

    @property
    def joint_types(self) -> str:
        return "".join(j.type for j in self.joints)

    @property
    def dh(self):
        return None if self.chain is None else self.chain.dh

    @property
    def convention(self):
        return None if self.chain is None else self.chain.convention

    @cached_property
    def _S(self) -> np.ndarray:
        S = np.array([j.screw() for j in self.joints]).T + 0.0
        S.setflags(write=False)
        return S

    def screws_space(self) -> np.ndarray:
        """S, 6×n, one [ω; v] column per joint."""
        return self._S.copy()

    def screws_body(self) -> np.ndarray:
        """B = [Ad_{M⁻¹}] S, 6×n."""
        return ref.body_screws_from_space(self._S, self.M)

    def revolute(self) -> np.ndarray:
        """Which joints are revolute with zero pitch (their angles wrap modulo 2π)."""
        return np.array([j.type == "R" and j.pitch == 0 for j in self.joints])

    def fk(self, theta) -> np.ndarray:
        """T_sb(θ) by the space product of exponentials."""
        return ref.fk_space(self._S, self.M, theta)

    def joint_poses(self, theta) -> tuple:
        """(poses, T_sb): for each joint the product of the exponentials of the joints before it (the identity
        for the first; joint i's axis and point at θ are its home ones moved by it), and T_sb(θ)."""
        T = np.eye(4)
        poses = []
        for S_i, t in zip(self._S.T, np.asarray(theta, dtype=float)):
            poses.append(T)
            T = T @ ref.exp_twist(S_i, t)
        return poses, T @ self.M

    def jacobian_space(self, theta) -> np.ndarray:
        return ref.jacobian_space(self._S, theta)

    def jacobian_body(self, theta) -> np.ndarray:
        return ref.jacobian_body(self.screws_body(), theta)

    def to_dict(self) -> dict:
        """The one serialised form (also a valid robot file for ``kinegrade solve``)."""
        d = {"name": self.name, "joints": [j.to_dict() for j in self.joints], "M": self.M.tolist()}
        if self.chain is not None:
            d["dh"] = self.chain.dh.tolist()
            d["convention"] = self.chain.convention
            if self.chain.tool is not None:
                d["tool"] = self.chain.tool.tolist()
        if self.link_lengths:
            d["link_lengths"] = [float(x) for x in self.link_lengths]
        return d

    @classmethod
    def from_dict(cls, data: dict, name: str = "robot") -> "Robot":
        """A robot from :meth:`to_dict`'s form or from a robot file's.

        A robot file is JSON in one of three forms (angles in radians unless
        ``"degrees": true``):

        - joints by geometry, as drawn on the board:
          ``{"joints": [{"type": "R", "axis": [0, 0, -1], "point": [-2, 0, -2]}, {"type": "P", "axis": [0, 0, -1]}], "M": [...]}``
        - space screws: ``{"S": [[...], ...6 rows...], "M": [...]}`` (6×n, a column per joint)
        - a DH table: ``{"dh": [[a, alpha, d, theta], ...], "joints": "RRP", "convention": "standard"}``

        Examples
        --------
        >>> r = Robot.from_dict({"dh": [[1, 0, 0, 0], [1, 0, 0, 0]], "joints": "RR", "convention": "standard"})
        >>> r.screws_space().shape, float(r.M[0, 3])
        ((6, 2), 2.0)
        >>> Robot.from_dict(lecture_rrp().to_dict()).joint_types
        'RRP'
        """
        if not isinstance(data, dict):
            raise ValueError(f"robot file: expected a JSON object; got {type(data).__name__}")
        known = {"name", "joints", "M", "S", "dh", "convention", "degrees", "tool", "link_lengths"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"robot file: unknown key {unknown[0]!r}; expected some of {sorted(known)}")
        name = str(data.get("name", name))
        degrees = data.get("degrees", False)
        if not isinstance(degrees, bool):
            raise ValueError(f"robot file: 'degrees' must be true or false; got {degrees!r}")
        lengths = tuple(float(x) for x in data.get("link_lengths", ()))
        if "dh" in data:
            if "convention" not in data:
                raise ValueError("robot file: a DH table needs 'convention': 'standard' or 'modified'")
            joints, limits = data.get("joints"), None
            if isinstance(joints, list):
                if joints and all(isinstance(j, dict) and j.get("limits") is not None for j in joints):
                    limits = [tuple(float(x) for x in j["limits"]) for j in joints]  # as to_dict writes them
                joints = "".join(j.get("type", "?") if isinstance(j, dict) else "?" for j in joints)
            if not isinstance(joints, str):
                raise ValueError("robot file: a DH table needs 'joints', a string such as 'RRP'")
            make = ref.DHChain.from_degrees if degrees else ref.DHChain
            chain = make(data["dh"], joints, data["convention"], data.get("tool"))
            return robot_from_dh(name, chain, limits if limits and len(limits) == chain.n else None, link_lengths=lengths)
        if "M" not in data:
            raise ValueError("robot file: expected 'M' (the 4×4 home pose) with 'joints' or 'S', or a 'dh' table")
        ref.inverse_transform(data["M"])  # validates M as a transform
        M = np.array(data["M"], dtype=float)
        if "S" in data:
            S = ref.body_screws_from_space(data["S"], np.eye(4))  # validates S (6×n, unit axes)
            joints = tuple(_joint_from_screw(S[:, i]) for i in range(S.shape[1]))
            return cls(name, joints, M, None, lengths)
        if not isinstance(data.get("joints"), list) or not data["joints"]:
            raise ValueError("robot file: expected 'S' (6×n screws) or 'joints' (a non-empty list of joint objects)")
        joints = []
        for i, joint in enumerate(data["joints"]):
            if not isinstance(joint, dict) or joint.get("type") not in ("R", "P"):
                raise ValueError(f"robot file: joints[{i}] must be an object with 'type' 'R' or 'P'; got {joint!r}")
            if joint.get("axis") is None:
                raise ValueError(f"robot file: joints[{i}] needs an 'axis'")
            if joint["type"] == "R" and "point" not in joint:
                raise ValueError(f"robot file: revolute joints[{i}] needs a 'point' on its axis")
            j = Joint.from_dict(joint)
            j.screw()  # validates the axis, point and pitch
            joints.append(j)
        return cls(name, tuple(joints), M, None, lengths)


def _joint_from_screw(S_i) -> Joint:
    w, v = S_i[:3], S_i[3:]
    if np.linalg.norm(w) > 0.5:
        h = float(w @ v)
        return Joint("R", tuple(np.round(w, 15) + 0.0), tuple(np.round(np.cross(w, v), 15) + 0.0), h)
    return Joint("P", tuple(np.round(v, 15) + 0.0))


def robot_from_dh(name, chain, limits=None, link_lengths=()) -> Robot:
    """A Robot whose joints and M come from a DH chain (via ``dh_to_poe``; M includes the chain's tool).

    Examples
    --------
    >>> r = robot_from_dh("2R arm", ref.DHChain([[1, 0, 0, 0], [1, 0, 0, 0]], "RR", "standard"))
    >>> r.joint_types, r.M[:3, 3].tolist()
    ('RR', [2.0, 0.0, 0.0])
    """
    S, _, M = ref.dh_to_poe(chain)
    out = []
    for i in range(chain.n):
        j = _joint_from_screw(S[:, i])
        lim = tuple(limits[i]) if limits is not None else None
        out.append(Joint(j.type, j.axis, j.point, 0.0, lim))
    return Robot(name, tuple(out), np.round(M, 15) + 0.0, chain, tuple(link_lengths))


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
    """[[R, p], [0, 1]] for exact data (no validation: R is built exact here)."""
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


# --- named robots ------------------------------------------------------------------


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
