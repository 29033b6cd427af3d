"""Worked solutions: each solver's intermediate values as named steps with LaTeX.

A step's ``value`` is the exact number (array or float) and ``latex`` how an
answer key prints it (numbers through :mod:`kinegrade.problems.text`). The steps
follow the lectures' style: for PoE FK ω, q, v = −ω × q, S, [S], each exponential,
then the product.
"""

from __future__ import annotations

import numpy as np

from ..reference import DHChain, adjoint, exp_twist, fk_body, fk_space, link_transforms, twist_matrix
from ..reference._checks import angle_list, as_angles, screw_columns, transform_tuple
from ..reference.ik import IKResult
from .model import Frame, Step
from .text import num as latex_number, tex as latex_matrix

__all__ = [
    "screw_steps",
    "fk_space_steps",
    "fk_body_steps",
    "jacobian_space_steps",
    "jacobian_body_steps",
    "ik_steps",
    "dh_fk_steps",
    "ik_branch_steps",
]


def screw_steps(S_i, index, frame=Frame.SPACE, point=None) -> list:
    """How a joint's screw axis is built: ω, q, v = −ω × q + hω (or ω = 0, v for a slider).

    The point q is ``point`` (the one the statement names, in the same frame as ``S_i``) when
    it is on the axis, else the point of the axis closest to the frame origin (q = ω × v).

    Examples
    --------
    >>> [s.title for s in screw_steps(np.array([0, 0, -1, 0, -2, 0.]), 1)]
    ['Joint 1: revolute, ω', 'Joint 1: a point q on the axis', 'Joint 1: v = −ω × q', 'Joint 1: screw axis']
    """
    w, v = S_i[:3], S_i[3:]
    name = "S" if Frame(frame) == Frame.SPACE else "B"
    label = f"Joint {index}"
    if np.linalg.norm(w) < 0.5:
        return [
            Step(f"{label}: prismatic, ω = 0", r"\omega_{%d} = %s" % (index, latex_matrix(w)), w),
            Step(f"{label}: v is the sliding direction", r"v_{%d} = %s" % (index, latex_matrix(v)), v),
            Step(f"{label}: screw axis", r"%s_{%d} = %s" % (name, index, latex_matrix(S_i)), S_i),
        ]
    h = float(w @ v)
    q = np.cross(w, v) + 0.0
    if point is not None and np.allclose(-np.cross(w, np.asarray(point, float)) + h * w, v, rtol=0, atol=1e-9):
        q = np.asarray(point, dtype=float) + 0.0
    out = [
        Step(f"{label}: revolute, ω", r"\omega_{%d} = %s" % (index, latex_matrix(w)), w),
        Step(f"{label}: a point q on the axis", r"q_{%d} = %s" % (index, latex_matrix(q)), q),
    ]
    if abs(h) > 1e-12:
        out.append(Step(f"{label}: v = −ω × q + hω (pitch h = {latex_number(h)})",
                        r"v_{%d} = -\omega_{%d} \times q_{%d} + h\,\omega_{%d} = %s" % (index, index, index, index, latex_matrix(v)), v))
    else:
        out.append(Step(f"{label}: v = −ω × q",
                        r"v_{%d} = -\omega_{%d} \times q_{%d} = %s" % (index, index, index, latex_matrix(v)), v))
    out.append(Step(f"{label}: screw axis", r"%s_{%d} = %s" % (name, index, latex_matrix(S_i)), S_i))
    return out


def _poe_steps(screws, M, theta, frame: Frame, points=None):
    name = "S" if frame == Frame.SPACE else "B"
    _, cols = screw_columns(name, screws)
    transform_tuple("M", M)  # validates M
    theta = angle_list("theta", theta, len(cols))
    screws = np.array(cols).T
    M = np.asarray(M, dtype=float)
    n = screws.shape[1]
    steps = [Step("Home pose of {b} in {s}", r"M = %s" % latex_matrix(M), M)]
    for i in range(n):
        S_i = screws[:, i]
        steps += screw_steps(S_i, i + 1, frame, None if points is None else points[i])
        steps.append(Step(f"Joint {i + 1}: matrix form", r"[%s_{%d}] = %s" % (name, i + 1, latex_matrix(twist_matrix(S_i))), twist_matrix(S_i)))
        E = exp_twist(S_i, theta[i])
        steps.append(Step(f"Joint {i + 1}: exponential at θ{i + 1} = {latex_number(theta[i])}",
                          r"e^{[%s_{%d}]\theta_{%d}} = %s" % (name, i + 1, i + 1, latex_matrix(E)), E))
    exps = " ".join(r"e^{[%s_{%d}]\theta_{%d}}" % (name, i + 1, i + 1) for i in range(n))
    if frame == Frame.SPACE:
        T, formula = fk_space(screws, M, theta), exps + " M"
    else:
        T, formula = fk_body(screws, M, theta), "M " + exps
    steps.append(Step("Product of exponentials", r"T(\theta) = %s = %s" % (formula, latex_matrix(T)), T))
    return steps


def fk_space_steps(S, M, theta, points=None) -> list:
    """Steps of T(θ) = e^{[S1]θ1} ⋯ e^{[Sn]θn} M.

    Parameters
    ----------
    S : array-like, shape (6, n); M : (4, 4); theta : (n,)
    points : sequence of n points in {s} or None
        The points on the axes the statement names (else each axis' point nearest the origin).

    Returns
    -------
    list of Step, the last holding T(θ)

    Examples
    --------
    >>> S = [[0, 0, 0], [0, 0, 0], [-1, -1, 0], [0, 0, 0], [-2, -2, 0], [0, 0, -1]]
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> fk_space_steps(S, M, [0.25, 0.5, 0.75])[-1].value[2, 3]
    np.float64(-6.75)
    """
    return _poe_steps(S, M, theta, Frame.SPACE, points)


def fk_body_steps(B, M, theta) -> list:
    """Steps of T(θ) = M e^{[B1]θ1} ⋯ e^{[Bn]θn}.

    Examples
    --------
    >>> B = [[0, 0, 0], [0, 0, 0], [1, 1, 0], [-2, -2, 0], [0, 0, 0], [0, 0, 1]]
    >>> M = [[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]]
    >>> fk_body_steps(B, M, [0.25, 0.5, 0.75])[-1].value[2, 3]
    np.float64(-6.75)
    """
    return _poe_steps(B, M, theta, Frame.BODY)


def jacobian_space_steps(S, theta) -> list:
    """Each column J_si = [Ad_{e^{[S1]θ1}⋯e^{[S_{i−1}]θ_{i−1}}}] S_i, then J_s.

    Examples
    --------
    >>> S = [[0, -1, 0, -1], [0, 0, 0, 0], [0, 0, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 2, 0, 6]]
    >>> jacobian_space_steps(S, [0, 0.5, 0.75, 1.0])[-1].value[4, 3].round(8)
    np.float64(2.27727131)
    """
    _, cols = screw_columns("S", S)
    theta = angle_list("theta", theta, len(cols))
    S = np.array(cols).T
    n = S.shape[1]
    steps = []
    T = np.eye(4)
    columns = []
    for i in range(n):
        if i == 0:
            col = S[:, 0]
            steps.append(Step("Column 1: the first screw", r"J_{s1} = S_1 = %s" % latex_matrix(col), col))
        else:
            T = T @ exp_twist(S[:, i - 1], theta[i - 1])
            Ad = adjoint(T)
            prod = r"".join(r"e^{[S_{%d}]\theta_{%d}}" % (k + 1, k + 1) for k in range(i))
            steps.append(Step(f"Column {i + 1}: adjoint of the product up to joint {i}",
                              r"T_{%d} = %s = %s,\quad [\mathrm{Ad}_{T_{%d}}] = %s" % (i, prod, latex_matrix(T), i, latex_matrix(Ad)), Ad))
            col = Ad @ S[:, i] + 0.0
            steps.append(Step(f"Column {i + 1}", r"J_{s%d} = [\mathrm{Ad}_{T_{%d}}] S_{%d} = %s" % (i + 1, i, i + 1, latex_matrix(col)), col))
        columns.append(col)
    J = np.array(columns).T
    steps.append(Step("Space Jacobian", r"J_s(\theta) = %s" % latex_matrix(J), J))
    return steps


def jacobian_body_steps(B, theta) -> list:
    """Each column J_bi = [Ad_{e^{−[Bn]θn}⋯e^{−[B_{i+1}]θ_{i+1}}}] B_i, then J_b.

    Examples
    --------
    >>> jacobian_body_steps([[0, 0], [0, 0], [1, 1], [0, 0], [1, 0], [0, 0]], [0.5, 0])[-1].value.shape
    (6, 2)
    """
    _, cols = screw_columns("B", B)
    theta = angle_list("theta", theta, len(cols))
    B = np.array(cols).T
    n = B.shape[1]
    columns = [None] * n
    steps = []
    T = np.eye(4)
    for i in range(n - 1, -1, -1):
        if i == n - 1:
            col = B[:, i]
            steps.append(Step(f"Column {n}: the last screw", r"J_{b%d} = B_{%d} = %s" % (n, n, latex_matrix(col)), col))
        else:
            T = T @ exp_twist(-B[:, i + 1], theta[i + 1])
            Ad = adjoint(T)
            prod = r"".join(r"e^{-[B_{%d}]\theta_{%d}}" % (k + 1, k + 1) for k in range(n - 1, i, -1))
            steps.append(Step(f"Column {i + 1}: adjoint of the inverse product down to joint {i + 2}",
                              r"T = %s = %s,\quad [\mathrm{Ad}_T] = %s" % (prod, latex_matrix(T), latex_matrix(Ad)), Ad))
            col = Ad @ B[:, i] + 0.0
            steps.append(Step(f"Column {i + 1}", r"J_{b%d} = [\mathrm{Ad}_T] B_{%d} = %s" % (i + 1, i + 1, latex_matrix(col)), col))
        columns[i] = col
    J = np.array(columns).T
    steps.append(Step("Body Jacobian", r"J_b(\theta) = %s" % latex_matrix(J), J))
    return steps


def ik_steps(result: IKResult) -> list:
    """Each Newton–Raphson iterate: θ^i, the error twist and its norms.

    Examples
    --------
    >>> from kinegrade.reference.ik import ik_body
    >>> B = np.array([[0, 0, -1, 2, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 1, 0, 0, 0.1]]).T
    >>> M = [[-1, 0, 0, 0], [0, 1, 0, 6], [0, 0, -1, 2], [0, 0, 0, 1]]
    >>> T = [[0, 1, 0, -5], [1, 0, 0, 4], [0, 0, -1, 1.6858], [0, 0, 0, 1]]
    >>> len(ik_steps(ik_body(B, M, T, [1.5, 2.5, 3], 0.01, 0.001)))
    4
    """
    body = Frame(result.frame) == Frame.BODY
    V = "V_b" if body else "V_s"
    update = r"J_b^{\dagger}(\theta^{%d}) V_b" if body else r"J_s^{\dagger}(\theta^{%d}) V_s"
    steps = []
    for it in result.history:
        i = it.iteration
        how = "initial guess" if i == 0 else f"θ{i} = θ{i - 1} + pseudo-inverse step"
        latex = r"\theta^{%d} = %s,\quad %s = %s,\quad \|\omega\| = %s,\ \|v\| = %s" % (
            i, latex_matrix(it.theta), V, latex_matrix(it.twist), latex_number(it.error_omega, 6), latex_number(it.error_v, 6))
        if i > 0:
            latex = (r"\theta^{%d} = \theta^{%d} + " % (i, i - 1)) + (update % (i - 1)) + r",\quad " + latex
        steps.append(Step(f"Iteration {i}: {how}", latex, it.theta))
    verdict = "converged" if result.success else "did not converge"
    steps.append(Step(f"Result: {verdict} after {result.iterations} iterations",
                      r"\theta = %s" % latex_matrix(result.theta), result.theta))
    return steps


def dh_fk_steps(chain: DHChain, q) -> list:
    """Each link transform ^{i−1}T_i, then ^0T_n as their product (then ^0T_t when the chain has a tool).

    Examples
    --------
    >>> s = dh_fk_steps(DHChain([[3, 0, 0, 0], [4, 0, 0, 0]], "RR", "standard"), np.radians([25, 40]))
    >>> [x.title for x in s]
    ['Link 1 transform', 'Link 2 transform', 'Forward kinematics']
    """
    q = as_angles("q", q, chain.n)
    steps = []
    T = np.eye(4)
    for i, A in enumerate(link_transforms(chain, q)):
        steps.append(Step(f"Link {i + 1} transform", r"{}^{%d}T_{%d} = %s" % (i, i + 1, latex_matrix(A)), A))
        T = T @ A
    n = chain.n
    prod = r" ".join(r"{}^{%d}T_{%d}" % (i, i + 1) for i in range(n))
    steps.append(Step("Forward kinematics", r"{}^{0}T_{%d} = %s = %s" % (n, prod, latex_matrix(T)), T))
    if chain.tool is not None:  # the key is the tool frame's pose: the steps end on it
        T = T @ chain.tool
        steps.append(Step("Tool frame", r"{}^{0}T_{t} = {}^{0}T_{%d}\,{}^{%d}T_{t} = %s" % (n, n, latex_matrix(T)), T))
    return steps


def ik_branch_steps(solutions, names=None) -> list:
    """One step per analytic IK branch (joint vector), in the order returned.

    Examples
    --------
    >>> from kinegrade.reference import ik_planar_2r
    >>> [s.title for s in ik_branch_steps(ik_planar_2r(1, 1, 1, 1))]
    ['Branch 1 (θ2 > 0)', 'Branch 2 (θ2 < 0)']
    """
    steps = []
    for k, q in enumerate(solutions):
        q = np.asarray(q, dtype=float)
        label = f"Branch {k + 1}"
        if names is not None:
            label += f" ({names[k]})"
        elif q.size in (2, 3):
            label += " (θ2 > 0)" if q[1] > 0 else " (θ2 < 0)" if q[1] < 0 else " (θ2 = 0)"
        steps.append(Step(label, r"\theta = %s" % latex_matrix(q), q))
    return steps
