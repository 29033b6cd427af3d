"""A DH chain: a serial arm described by a Denavit–Hartenberg table, validated once.

The robot is built once and only the joint values vary, as in Robotics Toolbox's
``DHRobot.fkine(q)``: every DH function takes the chain first and the joint values
last (``fk_dh(chain, q)``), and the convention is a property of the chain, not an
argument threaded through every call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_convention, as_dh_table, as_joints, as_transform

__all__ = ["DHChain"]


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
        from .se3 import rot_x, trans_x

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
        from .dh import fk_dh

        return fk_dh(self, q)

    def jacobian(self, q) -> np.ndarray:
        """The geometric Jacobian [v; ω] at q: :func:`kinegrade.reference.jacobian_dh`."""
        from .dh import jacobian_dh

        return jacobian_dh(self, q)

    def __repr__(self):
        return f"DHChain(joints={self.joints!r}, convention={self.convention!r}, dh={self.dh.tolist()!r}" + \
            (f", tool={self.tool.tolist()!r})" if self.tool is not None else ")")


def _tidy(T):
    T = np.round(np.asarray(T, dtype=float), 15) + 0.0
    return None if np.allclose(T, np.eye(4), rtol=0, atol=1e-15) else T
