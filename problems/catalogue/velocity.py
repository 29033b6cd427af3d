"""Velocity kinematics problems: joint rates, tip-speed limits, singularities, manipulability (Corke, ch. 8; Craig, ch. 5)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from ..model import Figure, Kind, Mistake, Step, Tolerance, numbered, part
from ..options import dh_given
from ..registry import Draft, IllPosed, Option, register
from ..robots import named_robot, nice_degrees, nice_link_lengths, planar_2r, planar_3r
from ..text import angles_text, degrees, dh_text, num, tex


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
    q = nice_degrees(rng, rb.n)
    J = ref.jacobian_dh(rb.chain, q)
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
    statement = (f"A planar {rb.n}R arm with link lengths ${', '.join(num(x) for x in l)}$ (standard DH):\n\n{dh_text(rb.chain)}\n\n"
                 f"is at {angles_text(q)}. Its tip must move with {labels} $= {tex(V)}$. Find the joint rates $\\dot\\theta$ (rad/s)"
                 + (", choosing the minimum-norm solution." if case == "redundant" else "."))
    steps = [Step("Geometric Jacobian", r"J = %s" % tex(J)), Step("Rows of the controlled directions", r"J' = %s" % tex(A)),
             Step("Joint rates", r"\dot\theta = %s v = %s" % (how, tex(theta_dot)))]
    return Draft(dh_given(rb) | {"theta": q, "V": V, "rows": rows}, statement,
                 [part("theta_dot", "$\\dot\\theta$ (rad/s)", Kind.VECTOR, theta_dot, mistakes)], steps, Figure(rb, tuple(q), coordinates=False))


@register("max-tip-speed", "Fastest tip speed under joint-rate limits", "velocity kinematics",
          {"mode": Option("component", ("component", "pure"))})
def max_tip_speed(rng, mode):
    """The fastest tip speed along a direction when every |θ̇_i| ≤ limit (as in the lecture's joint-rate-limit example)."""
    l = nice_link_lengths(rng, 2)
    rb = planar_2r(*l)
    q = nice_degrees(rng, 2)
    if abs(np.sin(q[1])) < 0.2:
        raise IllPosed("near singular")
    limit = float(rng.choice([5.0, 10.0, 20.0]))
    k = int(rng.integers(2))
    direction = np.eye(2)[k]
    J = ref.jacobian_dh(rb.chain, q)[:2]
    v = ref.max_tip_speed(J, limit, direction, mode)
    axis = "x" if k == 0 else "y"
    what = (f"the largest tip velocity component along ${axis}$ (the other component free)" if mode == "component"
            else f"the largest speed with which the tip can move purely along ${axis}$")
    statement = (f"A planar 2R arm has $a_1 = {num(l[0])}$, $a_2 = {num(l[1])}$ and is at {angles_text(q)}. Each motor turns at most "
                 f"{num(limit)} rad/s in either direction. Find {what}.")
    steps = [Step("Rows x, y of the Jacobian", r"J = %s" % tex(J))]
    if mode == "component":
        steps.append(Step("Each joint at its limit with the sign of its coefficient",
                             r"v_{max} = \sum_i |J_{%s i}|\,\dot\theta_{max} = %s" % (axis, num(v))))
    else:
        steps.append(Step("Linear program: max s with J θ̇ = s d, |θ̇_i| ≤ limit", r"v_{max} = %s" % num(v)))
    return Draft({"link_lengths": list(l), "theta": q, "limit": limit, "direction": direction}, statement,
                 [part("v_max", "$v_{max}$", Kind.SCALAR, [[v]])], steps, Figure(rb, tuple(q), coordinates=False))


REASONS_2R = ("not singular", "the arm is fully stretched (θ₂ = 0)", "the arm is folded back on itself (θ₂ = 180°)")
#: The PUMA 560's elbow is singular when the wrist centre is in line with links 2 and 3: θ3 = atan2(−d4, a3) (or + π).
ELBOW_PUMA = float(np.arctan2(-0.4318, 0.0203))
REASONS_PUMA = ("not singular", "wrist singularity: axes 4 and 6 line up (θ₅ = 0)",
                "elbow singularity: the arm is fully stretched or folded (wrist centre at the edge of reach)")


@register("singularities", "Singular configurations and why", "velocity kinematics",
          {"robot": Option("planar-2r", ("planar-2r", "puma-560"))})
def singularities(rng, robot):
    """Whether a configuration is singular, and why (workspace boundary, aligned axes)."""
    if robot == "planar-2r":
        l = nice_link_lengths(rng, 2)
        rb = planar_2r(*l)
        which = int(rng.integers(3))
        q = nice_degrees(rng, 2)
        if which == 1:
            q[1] = 0.0
        elif which == 2:
            q[1] = np.pi
        elif abs(np.sin(q[1])) < 0.2:
            raise IllPosed("near singular but not exactly")
        J = ref.jacobian_dh(rb.chain, q)[:2]
        det = float(np.linalg.det(J))
        reasons = REASONS_2R
        extra = [part("det", "$\\det J$ of the $(x, y)$ rows", Kind.SCALAR, [[det]], tolerance=Tolerance("relabs", 1e-2, 1e-3 * l[0] * l[1]))]
        what = f"A planar 2R arm with $a_1 = {num(l[0])}$, $a_2 = {num(l[1])}$ is at {angles_text(q)}."
        given = {"link_lengths": list(l), "theta": q}
        J_show = J
    else:
        rb = named_robot("puma-560")
        which = int(rng.integers(3))
        q = np.radians(rng.integers(-8, 9, 6) * 15.0)
        # θ3 is θ_e + 15°·m in every variant, with θ_e = atan2(−d4, a3) (an irrational angle, written exactly): the
        # elbow singularity is m = 0 or 12, and the statement's form is the same whichever reason is asked.
        m = int(rng.choice([0, 12])) if which == 2 else int(rng.integers(-12, 13))
        q[2] = ELBOW_PUMA + np.radians(15.0 * m)
        if which == 1:
            q[4] = 0.0
        # Each reason tested on its own: a pose that is singular for two reasons (or near one it is not
        # asked about) is redrawn, so exactly one listed reason is true.
        wrist = abs(np.sin(q[4])) < 1e-9
        elbow = abs(np.sin(q[2] - ELBOW_PUMA)) < 1e-9
        if (which, wrist, elbow) not in ((0, False, False), (1, True, False), (2, False, True)):
            raise IllPosed("singular for another reason as well")
        if abs(np.sin(q[4])) < 0.2 and which != 1 or abs(np.sin(q[2] - ELBOW_PUMA)) < 0.2 and which != 2:
            raise IllPosed("near a singularity it is not asked about")
        J_show = ref.jacobian_dh(rb.chain, q)
        s = np.linalg.svd(J_show, compute_uv=False)
        if which == 0 and s[-1] < 0.02:
            raise IllPosed("near singular")
        if which and s[-2] < 1e-3:
            raise IllPosed("singular in more than one direction")
        reasons = REASONS_PUMA
        extra = []
        shown = angles_text(q)
        offset = "" if m == 0 else f" {'+' if m > 0 else '-'} {degrees(np.radians(15.0 * abs(m)))}"
        shown = shown.replace(f"\\theta_3 = {degrees(q[2])}", f"\\theta_3 = \\theta_e{offset}")
        what = (f"The PUMA 560 has the {dh_text(rb.chain)}\n\nIt is at {shown}, where "
                f"$\\theta_e = \\operatorname{{atan2}}(-d_4, a_3)$.")
        given = dh_given(rb) | {"q": q}
    choices = numbered(*reasons)
    statement = f"{what} Is the configuration singular? If it is, say why."
    answer = numbered("no", "yes")  # numbered from 1, as every list in every output
    singular_part = part("singular", "Is it singular?", Kind.CHOICE, [[float(answer[1 if which else 0].number)]], choices=answer)
    why = part("why", "The reason", Kind.CHOICE, [[float(choices[which].number)]], choices=choices)
    steps = [Step("Jacobian at this configuration", r"J = %s" % tex(J_show)),
             Step("Singular values", r"\sigma = %s" % tex(np.linalg.svd(J_show, compute_uv=False))),
             Step("Verdict", r"\text{%s}" % reasons[which])]
    return Draft(given, statement, [singular_part, why] + extra, steps, Figure(rb, tuple(q), coordinates=False))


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
    q = nice_degrees(rng, rb.n)
    J = ref.jacobian_dh(rb.chain, q)[rows]
    E = ref.manipulability_ellipsoid(J)
    if E.lengths[-1] < 0.05 or E.lengths[0] - E.lengths[-1] < 0.05:
        raise IllPosed("near singular or isotropic (axes not distinct)")
    statement = (f"A planar {rb.n}R arm with link lengths ${', '.join(num(x) for x in l)}$ is at {angles_text(q)}. Using {label} of its "
                 f"geometric Jacobian, find (a) Yoshikawa's manipulability $w = \\sqrt{{\\det(JJ^T)}}$ and (b) the semi-axis lengths "
                 f"of the velocity manipulability ellipsoid, longest first.")
    steps = [Step("Jacobian rows", r"J = %s" % tex(J)), Step("Singular values of J", r"\sigma = %s" % tex(E.lengths)),
             Step("Measure", r"w = \prod_i \sigma_i = %s" % num(E.measure))]
    axes = E.lengths.reshape(-1, 1)
    return Draft({"link_lengths": list(l), "theta": q}, statement,
                 [part("w", "(a) $w$", Kind.SCALAR, [[E.measure]]),
                  part("axes", "(b) semi-axis lengths, longest first", Kind.VECTOR, axes, [Mistake("order-reversed", axes[::-1])])],
                 steps, Figure(rb, tuple(q), coordinates=False))
