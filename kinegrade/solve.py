"""Solve an instructor's own robot: read a robot description, compute the answers and steps.

This is the library behind ``kinegrade solve``. A robot file is JSON in one of
three forms (angles in radians unless ``"degrees": true``):

- joints by geometry, as drawn on the board::

    {"joints": [{"type": "R", "axis": [0, 0, -1], "point": [-2, 0, -2]},
                {"type": "P", "axis": [0, 0, -1]}],
     "M": [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]}

- space screws: ``{"S": [[...], ...6 rows...], "M": [...]}`` (6×n, a column per joint)
- a DH table: ``{"dh": [[a, alpha, d, theta], ...], "joints": "RRP", "convention": "standard"}``
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import reference as ref
from .reference import steps as st
from .reference._checks import as_angles, as_screws

WHAT = (
    "screws",
    "fk",
    "jacobian-space",
    "jacobian-body",
    "twist",
    "ik",
    "dh-fk",
    "dh-jacobian",
    "manipulability",
)


@dataclass(frozen=True)
class Robot:
    """A robot read from a file: its PoE description, and its DH table when it has one.

    Attributes
    ----------
    name : str
    S, B : ndarray, shape (6, n), space and body screws [ω; v]
    M : ndarray, shape (4, 4), home pose of {b} in {s}
    dh : ndarray, shape (n, 4), or None
    joints : str, n letters R or P
    convention : str or None
    """

    name: str
    S: np.ndarray
    B: np.ndarray
    M: np.ndarray
    joints: str
    dh: np.ndarray | None = None
    convention: str | None = None


@dataclass(frozen=True)
class Report:
    """Answers (name → 2-D array, vectors as columns) and worked steps (name → list of Step)."""

    robot: Robot
    answers: dict = field(default_factory=dict)
    steps: dict = field(default_factory=dict)
    notes: tuple = ()


def robot_from_dict(data: dict, name: str = "robot") -> Robot:
    """A :class:`Robot` from the JSON forms described in this module's docstring.

    Examples
    --------
    >>> r = robot_from_dict({"dh": [[1, 0, 0, 0], [1, 0, 0, 0]], "joints": "RR", "convention": "standard"})
    >>> r.S.shape, r.M[0, 3]
    ((6, 2), np.float64(2.0))
    """
    if not isinstance(data, dict):
        raise ValueError(f"robot file: expected a JSON object; got {type(data).__name__}")
    known = {"name", "joints", "M", "S", "dh", "convention", "degrees"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"robot file: unknown key {unknown[0]!r}; expected some of {sorted(known)}")
    name = str(data.get("name", name))
    degrees = data.get("degrees", False)
    if not isinstance(degrees, bool):
        raise ValueError(f"robot file: 'degrees' must be true or false; got {degrees!r}")
    if "dh" in data:
        dh = np.asarray(ref.dh_from_degrees(data["dh"]) if degrees else data["dh"], dtype=float)
        if "convention" not in data:
            raise ValueError("robot file: a DH table needs 'convention': 'standard' or 'modified'")
        joints = data.get("joints")
        if joints is None:
            raise ValueError("robot file: a DH table needs 'joints', a string such as 'RRP'")
        S, B, M = ref.dh_to_poe(dh, joints, data["convention"])
        return Robot(name, S, B, M, joints.upper(), dh, data["convention"])
    if "M" not in data:
        raise ValueError("robot file: expected 'M' (the 4×4 home pose) with 'joints' or 'S', or a 'dh' table")
    M = ref.inverse_transform(ref.inverse_transform(data["M"]))  # validates M
    if "S" in data:
        S = as_screws("S", data["S"])
    elif isinstance(data.get("joints"), list):
        cols = []
        for i, joint in enumerate(data["joints"]):
            if not isinstance(joint, dict) or joint.get("type") not in ("R", "P"):
                raise ValueError(f"robot file: joints[{i}] must be an object with 'type' 'R' or 'P'; got {joint!r}")
            axis = joint.get("axis")
            if axis is None:
                raise ValueError(f"robot file: joints[{i}] needs an 'axis'")
            if joint["type"] == "R":
                if "point" not in joint:
                    raise ValueError(f"robot file: revolute joints[{i}] needs a 'point' on its axis")
                cols.append(ref.revolute_screw(axis, joint["point"], joint.get("pitch", 0.0)))
            else:
                cols.append(ref.prismatic_screw(axis))
        if not cols:
            raise ValueError("robot file: 'joints' is empty")
        S = np.array(cols).T
    else:
        raise ValueError("robot file: expected 'S' (6×n screws) or 'joints' (a list of joint objects)")
    joints = "".join("R" if np.linalg.norm(S[:3, i]) > 0.5 else "P" for i in range(S.shape[1]))
    return Robot(name, S, ref.body_screws_from_space(S, M), M, joints)


def load_robot(path) -> Robot:
    """Read a robot JSON file (see :func:`robot_from_dict`)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"ROBOT: no such file {str(path)!r}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"ROBOT: {str(path)!r} is not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return robot_from_dict(data, name=path.stem)


def column(v) -> np.ndarray:
    """A vector as an (n, 1) column, as PrairieLearn expects."""
    return np.asarray(v, dtype=float).reshape(-1, 1)


def solve(robot: Robot, theta=None, theta_dot=None, T_target=None, theta0=None, what=None) -> Report:
    """Answers and worked steps for ``robot``.

    Parameters
    ----------
    robot : Robot
    theta : array-like, shape (n,), optional; zeros when omitted
    theta_dot : array-like, shape (n,), optional; needed for ``twist``
    T_target : array-like, shape (4, 4), optional; needed for ``ik``
    theta0 : array-like, shape (n,), optional; NR start for ``ik`` (zeros)
    what : sequence of str, optional; a subset of :data:`WHAT`

    Returns
    -------
    Report

    Examples
    --------
    >>> r = robot_from_dict({"S": [[0], [0], [1], [0], [0], [0]], "M": np.eye(4).tolist()})
    >>> solve(r, theta=[np.pi / 2], what=["fk"]).answers["T_sb"].round(6)[:2, :2] + 0.0
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    n = robot.S.shape[1]
    theta = np.zeros(n) if theta is None else as_angles("theta", theta, n)
    if what is None:
        what = ["screws", "fk", "jacobian-space", "jacobian-body"]
        if theta_dot is not None:
            what.append("twist")
        if T_target is not None:
            what.append("ik")
        if robot.dh is not None:
            what += ["dh-fk", "dh-jacobian"]
    for w in what:
        if w not in WHAT:
            raise ValueError(f"--what: unknown item {w!r}; expected some of {', '.join(WHAT)}")
    answers, steps, notes = {}, {}, []
    S, B, M = robot.S, robot.B, robot.M
    if "screws" in what:
        answers["S"] = S
        answers["B"] = B
        answers["M"] = M
        steps["S"] = [s for i in range(n) for s in st.screw_steps(S[:, i], i + 1, "s")]
        steps["B"] = [s for i in range(n) for s in st.screw_steps(B[:, i], i + 1, "b")]
    if "fk" in what:
        answers["T_sb"] = ref.fk_space(S, M, theta)
        steps["T_sb (space form)"] = st.fk_space_steps(S, M, theta)
        steps["T_sb (body form)"] = st.fk_body_steps(B, M, theta)
    if "jacobian-space" in what or "twist" in what:
        answers["J_s"] = ref.jacobian_space(S, theta)
        steps["J_s"] = st.jacobian_space_steps(S, theta)
    if "jacobian-body" in what or "twist" in what:
        answers["J_b"] = ref.jacobian_body(B, theta)
        steps["J_b"] = st.jacobian_body_steps(B, theta)
    if "twist" in what:
        if theta_dot is None:
            raise ValueError("--theta-dot: needed for 'twist' (one joint rate per joint)")
        theta_dot = as_angles("theta_dot", theta_dot, n)
        answers["V_s"] = column(answers["J_s"] @ theta_dot)
        answers["V_b"] = column(answers["J_b"] @ theta_dot)
    if "ik" in what:
        if T_target is None:
            raise ValueError("--target: needed for 'ik' (a JSON file holding the 4×4 T_sd)")
        start = np.zeros(n) if theta0 is None else theta0
        robust = ref.solve_ik(S, M, T_target, start)
        answers["theta_ik"] = column(robust.theta)
        notes.append(
            f"solve_ik: {'converged' if robust.success else 'did not converge'} "
            f"(‖ω_b‖ = {robust.error_omega:.2e}, ‖v_b‖ = {robust.error_v:.2e}, {robust.restarts} restarts)"
        )
        nr = ref.ik_body(B, M, T_target, start)
        steps["Newton–Raphson (body, as IKinBody)"] = st.ik_steps(nr)
    if robot.dh is not None and ("dh-fk" in what or "dh-jacobian" in what):
        if "dh-fk" in what:
            answers["T_0n"] = ref.fk_dh(robot.dh, theta, robot.joints, robot.convention)
            steps["T_0n"] = st.dh_fk_steps(robot.dh, theta, robot.joints, robot.convention)
        if "dh-jacobian" in what:
            answers["J_geometric"] = ref.jacobian_dh(robot.dh, theta, robot.joints, robot.convention)
    elif "dh-fk" in what or "dh-jacobian" in what:
        raise ValueError("--what: 'dh-fk' and 'dh-jacobian' need a robot given by a DH table")
    if "manipulability" in what:
        J = answers.get("J_b", ref.jacobian_body(B, theta))
        answers["manipulability"] = np.array([[ref.manipulability(J)]])
    return Report(robot, answers, steps, tuple(notes))


def format_prairielearn(A, digits=8) -> str:
    """A 2-D array in PrairieLearn's Python-list form, e.g. ``[[0.1], [0.2]]``.

    Examples
    --------
    >>> format_prairielearn(np.array([[0.5], [-1e-17]]))
    '[[0.5], [0]]'
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    rows = ", ".join("[" + ", ".join(st.latex_number(x, digits) for x in row) + "]" for row in A)
    return "[" + rows + "]"
