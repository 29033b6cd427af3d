"""The one robot model of kinegrade: :class:`Joint` and :class:`Robot`, built once, and its JSON forms."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ... import reference as ref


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
        >>> from kinegrade.problems.robots import lecture_rrp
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
