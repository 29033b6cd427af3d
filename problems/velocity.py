"""Velocity kinematics problems: joint rates, tip-speed limits, singularities, manipulability (seeds 002, 004)."""

from __future__ import annotations

import numpy as np

from .. import reference as ref
from ..reference import steps as rs

from ._build import dh_text, figure_of, num, part, tex
from .model import Mistake, Tolerance
from .registry import Draft, IllPosed, Option, register
from .robots import named_robot, nice_link_lengths, planar_2r, planar_3r


def _planar_pose(rng, k):
    return np.radians(rng.integers(-11, 12, k) * 15.0) + 0.0


def _q_deg(q):
    return "$" + ",\\ ".join(f"\\theta_{i + 1} = {num(np.degrees(v), 2)}^\\circ" for i, v in enumerate(q)) + "$"


@register("joint-rates", "Joint rates for a desired tip velocity", "velocity kinematics",
          {"case": Option("square", ("square", "under-actuated", "redundant"))})
def joint_rates(rng, case):
    """θ̇ for a desired tip velocity: square (solve), under-actuated (drop rows), redundant (pseudo-inverse)."""
    if case == "redundant":
        l = nice_link_lengths(rng, 3)
        rb, rows, labels = planar_3r(*l), [0, 1], "$(\\dot x, \\dot y)$"
    elif case == "square":
        l = nice_link_lengths(rng, 3)
        rb, rows, labels = planar_3r(*l), [0, 1, 5], "$(\\dot x, \\dot y, \\omega_z)$"
    else:
        l = nice_link_lengths(rng, 2)
        rb, rows, labels = planar_2r(*l), [0, 1], "$(\\dot x, \\dot y)$ (drop the rows of the uncontrolled directions)"
    q = _planar_pose(rng, rb.n)
    J = ref.jacobian_dh(rb.dh, q, rb.joint_types, "standard")
    A = J[rows]
    if np.linalg.svd(A, compute_uv=False)[-1] < 0.15:
        raise IllPosed("too close to a singularity")
    V = rng.integers(-3, 4, len(rows)) * 0.1 + 0.0
    if np.abs(V).max() == 0:
        raise IllPosed("tip at rest")
    theta_dot = ref.joint_rates(J, V, rows=rows)
    mistakes = [Mistake("sign-flipped", -theta_dot.reshape(-1, 1))]
    if A.shape[0] == A.shape[1]:
        mistakes.append(Mistake("transposed", (A.T @ V).reshape(-1, 1), "Joint rates need the inverse of J, not its transpose."))
    how = "J^{-1}" if A.shape[0] == A.shape[1] else "J^{+} = J^T (J J^T)^{-1}"
    statement = (f"A planar {rb.n}R arm with link lengths ${', '.join(num(x) for x in l)}$ (standard DH):\n\n{dh_text(rb.dh, rb.joint_types, 'standard')}\n\n"
                 f"is at {_q_deg(q)}. Its tip must move with {labels} $= {tex(V)}$. Find the joint rates $\\dot\\theta$ (rad/s)"
                 + (", choosing the minimum-norm solution." if case == "redundant" else "."))
    steps = [rs.Step("Geometric Jacobian", r"J = %s" % tex(J)), rs.Step("Rows of the controlled directions", r"J' = %s" % tex(A)),
             rs.Step("Joint rates", r"\dot\theta = %s v = %s" % (how, tex(theta_dot)))]
    return Draft({"robot": rb.params(), "theta": q.tolist(), "V": V.tolist(), "rows": rows}, statement,
                 [part("theta_dot", "$\\dot\\theta$ (rad/s)", "vector", theta_dot, mistakes)], steps, figure_of(rb))


@register("max-tip-speed", "Fastest tip speed under joint-rate limits", "velocity kinematics",
          {"mode": Option("component", ("component", "pure"))})
def max_tip_speed(rng, mode):
    """The fastest tip speed along a direction when every |θ̇_i| ≤ limit (seed 002, example 4)."""
    l = nice_link_lengths(rng, 2)
    rb = planar_2r(*l)
    q = _planar_pose(rng, 2)
    if abs(np.sin(q[1])) < 0.2:
        raise IllPosed("near singular")
    limit = float(rng.choice([5.0, 10.0, 20.0]))
    k = int(rng.integers(2))
    direction = np.eye(2)[k]
    J = ref.jacobian_dh(rb.dh, q, "RR", "standard")[:2]
    v = ref.max_tip_speed(J, limit, direction, mode)
    axis = "x" if k == 0 else "y"
    what = (f"the largest tip velocity component along ${axis}$ (the other component free)" if mode == "component"
            else f"the largest speed with which the tip can move purely along ${axis}$")
    statement = (f"A planar 2R arm has $a_1 = {num(l[0])}$, $a_2 = {num(l[1])}$ and is at {_q_deg(q)}. Each motor turns at most "
                 f"{num(limit)} rad/s in either direction. Find {what}.")
    steps = [rs.Step("Rows x, y of the Jacobian", r"J = %s" % tex(J))]
    if mode == "component":
        steps.append(rs.Step("Each joint at its limit with the sign of its coefficient",
                             r"v_{max} = \sum_i |J_{%s i}|\,\dot\theta_{max} = %s" % (axis, num(v))))
    else:
        steps.append(rs.Step("Linear program: max s with J θ̇ = s d, |θ̇_i| ≤ limit", r"v_{max} = %s" % num(v)))
    return Draft({"robot": rb.params(), "theta": q.tolist(), "limit": limit, "direction": direction.tolist()}, statement,
                 [part("v_max", "$v_{max}$", "scalar", [[v]])], steps, figure_of(rb))


REASONS_2R = ("not singular", "the arm is fully stretched (θ2 = 0)", "the arm is folded back on itself (θ2 = 180°)")
REASONS_PUMA = ("not singular", "wrist singularity: axes 4 and 6 line up (θ5 = 0)",
                "elbow singularity: the arm is fully stretched or folded (wrist centre at the edge of reach)")


@register("singularities", "Singular configurations and why", "velocity kinematics",
          {"robot": Option("planar-2r", ("planar-2r", "puma-560"))})
def singularities(rng, robot):
    """Whether a configuration is singular, and why (workspace boundary, aligned axes)."""
    if robot == "planar-2r":
        l = nice_link_lengths(rng, 2)
        rb = planar_2r(*l)
        which = int(rng.integers(3))
        q = _planar_pose(rng, 2)
        if which == 1:
            q[1] = 0.0
        elif which == 2:
            q[1] = np.pi
        elif abs(np.sin(q[1])) < 0.2:
            raise IllPosed("near singular but not exactly")
        J = ref.jacobian_dh(rb.dh, q, "RR", "standard")[:2]
        det = float(np.linalg.det(J))
        reasons = REASONS_2R
        extra = [part("det", "$\\det J$ of the $(x, y)$ rows", "scalar", [[det]], tolerance=Tolerance("relabs", 1e-2, 1e-3 * l[0] * l[1]))]
        what = f"A planar 2R arm with $a_1 = {num(l[0])}$, $a_2 = {num(l[1])}$ is at {_q_deg(q)}."
        J_show = J
    else:
        rb = named_robot("puma-560")
        which = int(rng.integers(3))
        q = np.radians(rng.integers(-8, 9, 6) * 15.0)
        if which == 1:
            q[4] = 0.0
        elif which == 2:
            q[2] = np.arctan2(-0.4318, 0.0203) + (np.pi if rng.random() < 0.5 else 0.0)
        if which != 2 and abs(np.sin(q[4])) < 0.2 and which == 0:
            raise IllPosed("near a wrist singularity")
        J_show = ref.jacobian_dh(rb.dh, q, rb.joint_types, "modified")
        s = np.linalg.svd(J_show, compute_uv=False)
        if which == 0 and s[-1] < 0.02:
            raise IllPosed("near singular")
        reasons = REASONS_PUMA
        extra = []
        what = f"The PUMA 560 (Craig's table, metres) is at $q = {tex(np.round(np.degrees(q), 2))}$ degrees."
    choices = reasons
    statement = (f"{what} Is the configuration singular? If it is, say why.\n\n" +
                 "\n".join(f"{i}. {c}" for i, c in enumerate(choices)))
    singular_part = part("singular", "Singular? (0 = no, 1 = yes)", "choice", [[1.0 if which else 0.0]], choices=("no", "yes"))
    why = part("why", "The reason (the number of the statement above)", "choice", [[float(which)]], choices=choices)
    steps = [rs.Step("Jacobian at this configuration", r"J = %s" % tex(J_show)),
             rs.Step("Singular values", r"\sigma = %s" % tex(np.linalg.svd(J_show, compute_uv=False))),
             rs.Step("Verdict", r"\text{%s}" % choices[which])]
    return Draft({"robot": rb.params(), "theta": np.asarray(q).tolist()}, statement, [singular_part, why] + extra, steps, figure_of(rb))


@register("manipulability", "Manipulability measure and ellipsoid", "velocity kinematics",
          {"robot": Option("planar-2r", ("planar-2r", "planar-3r"))})
def manipulability(rng, robot):
    """Yoshikawa's w = √det(JJᵀ) and the semi-axes of the velocity ellipsoid."""
    if robot == "planar-2r":
        l = nice_link_lengths(rng, 2)
        rb, rows = planar_2r(*l), [0, 1]
        label = "the $(x, y)$ rows"
    else:
        l = nice_link_lengths(rng, 3)
        rb, rows = planar_3r(*l), [0, 1, 5]
        label = "the $(\\dot x, \\dot y, \\omega_z)$ rows"
    q = _planar_pose(rng, rb.n)
    J = ref.jacobian_dh(rb.dh, q, rb.joint_types, "standard")[rows]
    E = ref.manipulability_ellipsoid(J)
    if E.lengths[-1] < 0.05 or E.lengths[0] - E.lengths[-1] < 0.05:
        raise IllPosed("near singular or isotropic (axes not distinct)")
    statement = (f"A planar {rb.n}R arm with link lengths ${', '.join(num(x) for x in l)}$ is at {_q_deg(q)}. Using {label} of its "
                 f"geometric Jacobian, find (a) Yoshikawa's manipulability $w = \\sqrt{{\\det(JJ^T)}}$ and (b) the semi-axis lengths "
                 f"of the velocity manipulability ellipsoid, longest first.")
    steps = [rs.Step("Jacobian rows", r"J = %s" % tex(J)), rs.Step("Singular values of J", r"\sigma = %s" % tex(E.lengths)),
             rs.Step("Measure", r"w = \prod_i \sigma_i = %s" % num(E.measure))]
    axes = E.lengths.reshape(-1, 1)
    return Draft({"robot": rb.params(), "theta": q.tolist()}, statement,
                 [part("w", "(a) $w$", "scalar", [[E.measure]]),
                  part("axes", "(b) semi-axis lengths, longest first", "vector", axes)],
                 steps, figure_of(rb))
