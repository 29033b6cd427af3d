"""Solve an instructor's own robot: read a robot description, compute the answers and steps.

This is the library behind ``kinegrade solve``. A robot file is JSON in one of the forms
:meth:`kinegrade.problems.robots.Robot.from_dict` reads: joints by axis and point, space
screws ``S`` with ``M``, or a DH table.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import reference as ref
from .problems import steps as st
from .problems.model import Frame, column
from .problems.robots import Robot
from .reference._checks import as_angles


@dataclass(frozen=True)
class Report:
    """Answers (name → 2-D array, vectors as columns) and worked steps (name → list of Step)."""

    robot: Robot
    answers: dict = field(default_factory=dict)
    steps: dict = field(default_factory=dict)
    notes: tuple = ()
    failures: tuple = ()  # what could not be solved (an unreachable IK target): the command exits non-zero


def load_robot(path) -> Robot:
    """Read a robot JSON file (see :meth:`Robot.from_dict`)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"ROBOT: no such file {str(path)!r}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"ROBOT: {str(path)!r} is not valid JSON ({exc.msg} at line {exc.lineno})") from None
    return Robot.from_dict(data, name=path.stem)


@dataclass
class _Work:
    robot: Robot
    theta: np.ndarray
    theta_dot: np.ndarray | None
    T_target: np.ndarray | None
    theta0: np.ndarray | None
    answers: dict = field(default_factory=dict)
    steps: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    failures: list = field(default_factory=list)
    rows: tuple | None = None


def _screws(w: _Work):
    S, B = w.robot.screws_space(), w.robot.screws_body()
    w.answers.update(S=S, B=B, M=np.array(w.robot.M))
    w.steps["S"] = [s for i in range(w.robot.n) for s in st.screw_steps(S[:, i], i + 1, Frame.SPACE)]
    w.steps["B"] = [s for i in range(w.robot.n) for s in st.screw_steps(B[:, i], i + 1, Frame.BODY)]


def _fk(w: _Work):
    S, B, M = w.robot.screws_space(), w.robot.screws_body(), w.robot.M
    w.answers["T_sb"] = ref.fk_space(S, M, w.theta)
    w.steps["T_sb (space form)"] = st.fk_space_steps(S, M, w.theta)
    w.steps["T_sb (body form)"] = st.fk_body_steps(B, M, w.theta)


def _jacobian_space(w: _Work):
    w.answers["J_s"] = w.robot.jacobian_space(w.theta)
    w.steps["J_s"] = st.jacobian_space_steps(w.robot.screws_space(), w.theta)


def _jacobian_body(w: _Work):
    w.answers["J_b"] = w.robot.jacobian_body(w.theta)
    w.steps["J_b"] = st.jacobian_body_steps(w.robot.screws_body(), w.theta)


def _twist(w: _Work):
    if w.theta_dot is None:
        raise ValueError("--theta-dot: needed for 'twist' (one joint rate per joint)")
    theta_dot = as_angles("theta_dot", w.theta_dot, w.robot.n)
    w.answers["V_s"] = column(w.robot.jacobian_space(w.theta) @ theta_dot)
    w.answers["V_b"] = column(w.robot.jacobian_body(w.theta) @ theta_dot)


def _ik(w: _Work):
    if w.T_target is None:
        raise ValueError("--target: needed for 'ik' (a JSON file holding the 4×4 T_sd)")
    n = w.robot.n
    start = np.zeros(n) if w.theta0 is None else w.theta0
    robust = ref.solve_ik(w.robot.screws_space(), w.robot.M, w.T_target, start)
    w.answers["theta_ik"] = column(robust.theta)
    w.notes.append(f"solve_ik: {'converged' if robust.success else 'did not converge'} "
                   f"(‖ω_b‖ = {robust.error_omega:.2e}, ‖v_b‖ = {robust.error_v:.2e}, {robust.restarts} restarts)")
    if not robust.success:
        w.failures.append("ik: no joint values reach the target (unreachable, or outside the joint limits): "
                          "theta_ik is the closest the solver got, not a solution")
    nr = ref.ik_body(w.robot.screws_body(), w.robot.M, w.T_target, start)
    w.steps["Newton–Raphson (body, as IKinBody)"] = st.ik_steps(nr)


def _needs_dh(w: _Work):
    if w.robot.chain is None:
        raise ValueError("--what: 'dh-fk' and 'dh-jacobian' need a robot given by a DH table")


def _dh_fk(w: _Work):
    _needs_dh(w)
    w.answers["T_0n"] = ref.fk_dh(w.robot.chain, w.theta)
    w.steps["T_0n"] = st.dh_fk_steps(w.robot.chain, w.theta)


def _dh_jacobian(w: _Work):
    _needs_dh(w)
    w.answers["J_geometric"] = ref.jacobian_dh(w.robot.chain, w.theta)


#: Rows of a Jacobian [ω; v], by name.
ROWS = ("wx", "wy", "wz", "vx", "vy", "vz")


def moving_rows(robot: Robot, rng=None) -> tuple:
    """The rows of J_b that are not zero at every configuration: the directions the arm moves its tool in.

    A planar arm moves in (ωz, vx, vy) only; with the other rows, det(J Jᵀ) would be 0 everywhere.
    """
    rng = np.random.default_rng(0) if rng is None else rng
    J = np.array([robot.jacobian_body(rng.uniform(-np.pi, np.pi, robot.n)) for _ in range(8)])
    return tuple(i for i in range(6) if np.abs(J[:, i, :]).max() > 1e-9)


def _manipulability(w: _Work):
    J = w.answers.get("J_b", w.robot.jacobian_body(w.theta))
    rows = w.rows if w.rows is not None else moving_rows(w.robot)
    J_r = J[list(rows), :]
    sigma = np.linalg.svd(J_r, compute_uv=False)  # the product of its singular values: √det(J Jᵀ), or √det(Jᵀ J) if tall
    w.answers["manipulability"] = np.array([[float(np.prod(sigma))]])
    form = "√det(J Jᵀ)" if J_r.shape[0] <= J_r.shape[1] else "√det(Jᵀ J)"
    w.notes.append(f"manipulability: {form} of J_b's rows {', '.join(ROWS[i] for i in rows)}"
                   + ("" if w.rows is not None else " (the rows the arm moves in; --rows chooses others)"))


#: What ``solve`` can compute, each a small function of the work in hand, run in this order.
WHAT = {
    "screws": _screws,
    "fk": _fk,
    "jacobian-space": _jacobian_space,
    "jacobian-body": _jacobian_body,
    "twist": _twist,
    "ik": _ik,
    "dh-fk": _dh_fk,
    "dh-jacobian": _dh_jacobian,
    "manipulability": _manipulability,
}


#: What needs joint values θ.
NEEDS_THETA = ("fk", "jacobian-space", "jacobian-body", "twist", "dh-fk", "dh-jacobian", "manipulability")


def solve(robot: Robot, theta=None, theta_dot=None, T_target=None, theta0=None, what=None, rows=None) -> Report:
    """Answers and worked steps for ``robot``.

    Parameters
    ----------
    robot : Robot
    theta : array-like, shape (n,), optional; needed for everything but ``screws`` and ``ik``
    theta_dot : array-like, shape (n,), optional; needed for ``twist``
    T_target : array-like, shape (4, 4), optional; needed for ``ik``
    theta0 : array-like, shape (n,), optional; NR start for ``ik`` (zeros)
    what : sequence of str, optional; a subset of :data:`WHAT`
    rows : sequence of str, optional; the Jacobian rows (:data:`ROWS`) for ``manipulability``
        (default: the rows the arm moves in)

    Returns
    -------
    Report

    Examples
    --------
    >>> r = Robot.from_dict({"S": [[0], [0], [1], [0], [0], [0]], "M": np.eye(4).tolist()})
    >>> solve(r, theta=[np.pi / 2], what=["fk"]).answers["T_sb"].round(6)[:2, :2] + 0.0
    array([[ 0., -1.],
           [ 1.,  0.]])
    """
    n = robot.n
    if what is None:
        what = ["screws"] + (["fk", "jacobian-space", "jacobian-body"] if theta is not None else [])
        if theta_dot is not None:
            what.append("twist")
        if T_target is not None:
            what.append("ik")
        if robot.chain is not None and theta is not None:
            what += ["dh-fk", "dh-jacobian"]
    for item in what:
        if item not in WHAT:
            raise ValueError(f"--what: unknown item {item!r}; expected some of {', '.join(WHAT)}")
    if theta is None:
        needs = [item for item in what if item in NEEDS_THETA]
        if needs:
            raise ValueError(f"--theta: needed for {', '.join(repr(x) for x in needs)} (one value per joint; "
                             f"nothing is assumed)")
        theta = np.zeros(n)  # only screws and ik run: neither reads θ
    theta = as_angles("theta", theta, n)
    if rows is not None:
        bad = [r for r in rows if r not in ROWS]
        if bad or not rows or len(set(rows)) != len(rows):
            raise ValueError(f"--rows: expected distinct names among {', '.join(ROWS)}; got {','.join(rows)!r}")
        rows = tuple(ROWS.index(r) for r in rows)
    work = _Work(robot, theta, theta_dot, T_target, theta0, rows=rows)
    if "twist" in what:
        what = list(what) + [w for w in ("jacobian-space", "jacobian-body") if w not in what]
    for item in WHAT:
        if item in what:
            WHAT[item](work)
    return Report(robot, work.answers, work.steps, tuple(work.notes), tuple(work.failures))


# --- the command ---------------------------------------------------------------------------

def register(commands) -> None:
    """``kinegrade solve ROBOT.json``: answers and worked steps for an instructor's own robot."""
    p = commands.add("solve", "answers and worked steps for your own robot (JSON)", _command)
    p.add_argument("robot", metavar="ROBOT.json")
    p.add_argument("--theta", help="joint values, comma-separated (radians unless --degrees); needed for all but "
                                   "screws and ik")
    p.add_argument("--theta-dot", help="joint rates, comma-separated")
    p.add_argument("--theta0", help="initial guess for --what ik")
    p.add_argument("--target", metavar="T.json", help="desired pose T_sd (a 4×4 JSON list) for ik")
    p.add_argument("--what", help=f"comma-separated subset of: {', '.join(WHAT)}")
    p.add_argument("--degrees", action="store_true",
                   help="revolute joints' --theta/--theta-dot/--theta0 values are degrees (prismatic ones stay lengths)")
    p.add_argument("--rows", metavar="ROWS", help="Jacobian rows for --what manipulability, e.g. wz,vx,vy "
                                                   "(default: the rows the arm moves in)")
    p.add_argument("--steps", action="store_true", help="print the worked steps")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")


def _numbers(name, text):
    try:
        return np.array([float(x) for x in text.replace(";", ",").split(",") if x.strip()])
    except ValueError:
        raise ValueError(f"{name}: expected comma-separated numbers such as 0.5,0.25,0.75; got {text!r}") from None


def _matrix_file(name, path):
    from .files import read_json

    data = read_json(name, path)
    if isinstance(data, dict):
        data = data.get("T_sd", data.get("T"))
    return np.asarray(data, dtype=float)


def _joint_values(name, text, robot, degrees):
    """Joint values from the command line; with --degrees, revolute joints' values are degrees (prismatic stay lengths)."""
    values = _numbers(name, text)
    if degrees and len(values) == robot.n:
        revolute = np.array([t == "R" for t in robot.joint_types])
        values = np.where(revolute, np.radians(values), values)
    return values


def _print_steps(steps):
    from .render.answers import typed

    for s in steps:
        shown = typed(np.atleast_2d(s.value), 8) if isinstance(s.value, np.ndarray) else ""
        print(f"  - {s.title}: {shown}")


def _command(args):
    import sys

    from .render.answers import typed

    robot = load_robot(args.robot)
    values = {name: _joint_values(f"--{name.replace('_', '-')}", getattr(args, name), robot, args.degrees)
              if getattr(args, name) else None for name in ("theta", "theta_dot", "theta0")}
    target = _matrix_file("--target", args.target) if args.target else None
    what = [w.strip() for w in args.what.split(",") if w.strip()] if args.what else None
    rows = [r.strip() for r in args.rows.split(",") if r.strip()] if args.rows else None
    report = solve(robot, values["theta"], values["theta_dot"], target, values["theta0"], what, rows)
    if args.json:
        out = {"robot": report.robot.name, "answers": {k: v.tolist() for k, v in report.answers.items()},
               "notes": list(report.notes)}
        if args.steps:
            out["steps"] = {k: [{"title": s.title, "latex": s.latex} for s in v] for k, v in report.steps.items()}
        out["failures"] = list(report.failures)
        print(json.dumps(out, indent=2))
        return 1 if report.failures else 0
    print(f"# {report.robot.name} ({report.robot.joint_types})")
    for name, value in report.answers.items():
        print(f"{name} = {typed(value, 8)}")
        if args.steps and name in report.steps:
            _print_steps(report.steps[name])
    if args.steps:
        for name, steps in report.steps.items():
            if name not in report.answers:
                print(f"\n## {name}")
                _print_steps(steps)
    for note in report.notes:
        print(f"note: {note}")
    for failure in report.failures:
        print(f"kinegrade solve: {failure}", file=sys.stderr)
    return 1 if report.failures else 0
