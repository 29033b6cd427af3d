"""Inverse kinematics problems: Newton–Raphson, planar 2R/3R, spherical wrists, planar workspaces."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .. import steps as rs
from ..closed_form_steps import planar_2r_steps, planar_3r_steps, reach_bound, spherical_wrist_steps
from ..model import Figure, IKCheck, Kind, Mistake, Step, Tolerance, part
from ..options import dh_given, pick_robot, require_conditioned, require_generic_rank, robot_given, with_convention
from ..solution_sets import check_solution_set
from ..registry import Draft, IllPosed, Option, register
from ..robots import (ALIASES, EXACT_DIRECTIONS, exact_angles, exact_point, named_robot, nice_link_lengths, nice_theta, planar_2r,
                      planar_3r, random_dh_robot, robot_from_dh)
from ..text import CONVENTION_NOTE, GIVEN_DIGITS, degrees, dh_text, home_text, num, robot_text, tex


#: The largest first Newton–Raphson step (radians or length units) a variant may ask for by hand.
MAX_FIRST_STEP = 1.0
#: How far (radians or length units, per joint) the converged θ may be from θ⁰: the start is drawn within
#: 0.3 of a solution, so a method that ends farther has wandered, along a path no other library follows.
MAX_WANDER = 1.5


def ik_check(robot, T_target, position_only=False) -> IKCheck:
    """What the grader needs to grade joint angles by forward kinematics."""
    return IKCheck(robot.screws_space(), robot.M, T_target, tuple(robot.revolute()), position_only)


@register("ik-numerical", "Newton–Raphson inverse kinematics", "inverse kinematics",
          {"robot": Option("random", ("random", "general", "lecture-prpr", "lecture-ik-6r"), aliases=ALIASES),
           "frame": Option("body", ("body", "space")), "n": Option(3, (2, 3, 4, 5, 6), kind=int), "joints": Option("", kind=str)})
def ik_numerical(rng, robot, frame, n, joints):
    """Newton–Raphson IK from a given θ⁰ (IKinBody/IKinSpace), and its first iterate by hand."""
    rb, hand = pick_robot(rng, robot, joints, n)
    S, B, M = rb.screws_space(), rb.screws_body(), rb.M
    if hand:  # quarter turns (and steps of 0.25 for prismatic joints): the target pose is exact, so is the key
        true = np.where(rb.revolute(), rng.integers(-2, 3, rb.n) * (np.pi / 2), rng.integers(-4, 5, rb.n) * 0.25) + 0.0
        T_shown = np.round(ref.fk_space(S, M, true), 12) + 0.0
    else:
        true = nice_theta(rng, rb, hand)
        T_shown = np.round(ref.fk_space(S, M, true), GIVEN_DIGITS) + 0.0  # (4 decimals shifted MR's log by 1e-4)
    T = ref.project_to_se3(T_shown)
    theta0 = np.round(true + rng.uniform(-0.3, 0.3, rb.n), 1) + 0.0
    jacobian = ref.jacobian_body(B, theta0) if frame == "body" else ref.jacobian_space(S, theta0)
    require_conditioned(jacobian, "θ⁰ (Newton–Raphson's start)")
    # The iterations run on T_sd as printed, as IKinBody/IKinSpace on the statement's numbers do: the steps show
    # the iterates a student gets, and as many of them (issue 26).
    solve = ref.ik_printed(frame, B if frame == "body" else S, M, T_shown, theta0, 1e-3, 1e-3)
    if not solve.success or solve.iterations < 2:
        raise IllPosed("Newton–Raphson does not converge from θ⁰ in 20 iterations (or needs no work)")
    ratios = [max(it.error_omega, it.error_v) / 1e-3 for it in solve.history]
    if any(0.5 < r < 2 for r in ratios):  # another library's log of the same numbers could stop one iterate apart
        raise IllPosed("an iterate's error is within a factor 2 of the tolerance (the iteration count is fragile)")
    theta1 = solve.history[1].theta
    if np.abs(solve.theta - theta0).max() > MAX_WANDER:  # chaotic: other libraries' rounding leads elsewhere
        raise IllPosed(f"Newton–Raphson wanders more than {MAX_WANDER:g} from θ⁰ before it converges")
    if np.abs(theta1 - theta0).max() > MAX_FIRST_STEP:
        raise IllPosed(f"the first Newton–Raphson step moves a joint by more than {MAX_FIRST_STEP:g}")
    require_conditioned(ref.jacobian_body(B, solve.theta), "the solution")
    polished = None
    if hand:  # exact data: the key is the solution the method converges to, polished to full precision (same branch)
        exact = ref.ik_body(B, M, T, solve.theta, 1e-13, 1e-13, 50)
        if not exact.success or np.abs(exact.theta - solve.theta).max() > 1e-2:
            raise IllPosed("the converged joint angles do not polish to an exact solution")
        polished = exact.theta + 0.0
    other = ref.ik_space(S, M, T, theta0, 1e-3, 1e-3, 1) if frame == "body" else ref.ik_body(B, M, T, theta0, 1e-3, 1e-3, 1)
    step = theta1 - theta0
    m1 = [Mistake("sign-flipped", (theta0 - step).reshape(-1, 1), "The update is θ¹ = θ⁰ + J†V, with V the twist that moves the tool toward T_sd."),
          Mistake("degrees", np.degrees(theta1).reshape(-1, 1))]
    if np.abs(other.theta - theta1).max() > 1e-2:
        m1.append(Mistake("space-body-swapped", other.theta.reshape(-1, 1)))
    key = solve.theta if polished is None else polished
    m_theta = [Mistake("degrees", np.degrees(key).reshape(-1, 1))] if np.abs(key).max() > 0.1 else []
    if (np.abs(theta1 - key) > 1e-2 + 1e-2 * np.abs(key)).any():  # outside θ's tolerance
        m_theta.append(Mistake("first-iterate", theta1.reshape(-1, 1)))
    J = "J_b" if frame == "body" else "J_s"
    V = "\\mathcal V_b" if frame == "body" else "\\mathcal V_s"
    statement = (f"For the robot in the figure:\n\n{robot_text(rb)}\n\n{home_text(rb)}\n\nThe desired pose is $T_{{sd}} = {tex(T_shown, GIVEN_DIGITS)}$. "
                 f"Newton–Raphson in the {frame} frame (as `IKin{frame.capitalize()}`) starts from $\\theta^0 = {tex(theta0)}$ with "
                 f"$\\epsilon_\\omega = \\epsilon_v = 10^{{-3}}$.\n\n(a) Compute the first iterate $\\theta^1 = \\theta^0 + {J}^\\dagger(\\theta^0)\\,{V}$.\n\n"
                 f"(b) Give the joint angles the method converges to.\n\n{CONVENTION_NOTE}")
    parts = [part("theta1", "(a) $\\theta^1$", Kind.VECTOR, theta1, m1, tolerance=Tolerance("relabs", 1e-2, 1e-2),
                  periodic=tuple(rb.revolute())),
             part("theta", "(b) the converged $\\theta$", Kind.JOINT_ANGLES, key, m_theta, check=ik_check(rb, T))]
    given = robot_given(rb, screws=("S", "B")) | {"T_sd": T_shown, "theta0": theta0, "eomg": 1e-3, "ev": 1e-3}
    steps = rs.ik_steps(solve)
    if polished is not None:  # the last iterate is within tolerance of the exact root; say which one is graded
        steps.append(Step("Polished: Newton–Raphson continued to full precision (the exact root; what is graded)",
                          r"\theta^{*} = %s" % tex(polished, 6), polished))
    return Draft(given, statement, parts, steps, Figure(rb))


def _count_and_set(sols, n, check, count_prompt="How many solutions are there?"):
    """The count and the set, in every variant (one layout): the set is empty (n × 0) for an unreachable target."""
    A = np.array(sols, dtype=float).T.reshape(n, len(sols))
    return [part("count", count_prompt, Kind.COUNT, [[float(len(sols))]]),
            part("solutions", "All solutions, one column each (any order; none if there are none)", Kind.JOINT_ANGLE_SET, A,
                 check=check)]


#: How often a class's variants of the analytic IK types have two solutions, one (a workspace boundary) or
#: none (out of reach), with ``case="any"``: the count differs across a class, the layout does not.
CASES = ("two", "two", "two", "one", "none")
CASE_OPTION = Option("any", ("any", "two", "one", "none"),
                     help="any (two, one or no solutions, drawn per variant: 60/20/20 %), or always two solutions, "
                          "one (the workspace boundary) or none (unreachable)")


def _case(rng, case) -> str:
    return CASES[int(rng.integers(len(CASES)))] if case == "any" else case


def _planar_target(rng, l, case, reach):
    """An exact point with the 2R sub-arm ``l`` at the boundary (``case="one"``) or out of reach (``"none"``)."""
    c, s_ = (float(v) for v in EXACT_DIRECTIONS[rng.integers(len(EXACT_DIRECTIONS))])
    if case == "one":
        if l[0] == l[1] and rng.random() < 0.5:
            raise IllPosed("equal links: the inner boundary is the base itself")
        r = l[0] + l[1] if rng.random() < 0.7 or l[0] == l[1] else abs(l[0] - l[1])
    else:
        r = l[0] + l[1] + reach
    return exact_point(r * c), exact_point(r * s_)


@register("ik-planar-2r", "Both IK branches of a planar 2R arm", "inverse kinematics", {"case": CASE_OPTION})
def ik_planar_2r(rng, case):
    """Both elbow branches, for targets with two, one or no solutions (one layout for all).

    Joint angles come from the 3-4-5 triangle and quarter turns, so the target is exact and the
    key's angles are exactly the ones the target was made from.
    """
    l = nice_link_lengths(rng, 2)
    rb = planar_2r(*l)
    q = exact_angles(rng, 2)
    if abs(np.sin(q[1])) < 0.5:
        raise IllPosed("too close to the boundary")
    case = _case(rng, case)  # drawn after the redraws of a two-solution target, so the shares hold
    if case == "two":
        x, y = (exact_point(v) for v in ref.fk_dh(rb.chain, q)[:2, 3])
    else:
        x, y = _planar_target(rng, l, case, float(rng.choice([0.25, 0.5, 1.0])))
    sols = ref.ik_planar_2r(l[0], l[1], x, y)
    expected = {"two": 2, "one": 1, "none": 0}[case]
    if len(sols) != expected:
        raise IllPosed("the target is not of the case asked")
    T = np.eye(4)
    T[:2, 3] = [x, y]
    statement = (f"A planar 2R arm has link lengths $l_1 = {num(l[0])}$, $l_2 = {num(l[1])}$. Its tip must reach "
                 f"$(x, y) = ({num(x, GIVEN_DIGITS)}, {num(y, GIVEN_DIGITS)})$. "
                 f"How many solutions $(\\theta_1, \\theta_2)$ are there, and what are they (radians)?")
    steps = planar_2r_steps(l[0], l[1], x, y)
    return Draft({"link_lengths": list(l), "target": [x, y]}, statement, _count_and_set(sols, 2, ik_check(rb, T, position_only=True)),
                 steps, Figure(rb))


@register("ik-planar-3r", "Analytic IK of a planar 3R arm", "inverse kinematics", {"case": CASE_OPTION})
def ik_planar_3r(rng, case):
    """(θ1, θ2, θ3) for a tool pose (x, y, φ): wrist point, then 2R, then θ3 = φ − θ1 − θ2.

    Two solutions, or one (the wrist point on the 2R boundary) or none (beyond it), under one layout.
    θ1 and θ2 come from the 3-4-5 triangle and quarter turns and φ is a quarter turn, so the
    pose is exact and so is the key.
    """
    l = nice_link_lengths(rng, 3)
    rb = planar_3r(*l)
    phi = float(rng.integers(-1, 3)) * (np.pi / 2)
    q12 = exact_angles(rng, 2)
    if abs(np.sin(q12[1])) < 0.5:
        raise IllPosed("near the boundary")
    case = _case(rng, case)  # drawn after the redraws of a two-solution target, so the shares hold
    if case == "two":
        q = np.array([q12[0], q12[1], ref.wrap_angle(phi - q12[0] - q12[1])])
        Tq = ref.fk_dh(rb.chain, q)
        x, y = exact_point(Tq[0, 3]), exact_point(Tq[1, 3])
    else:  # the wrist point on the boundary of (or beyond) the 2R sub-arm's reach, the tool l3 further along φ
        xw, yw = _planar_target(rng, l[:2], case, float(rng.choice([0.25, 0.5, 1.0])))
        x, y = exact_point(xw + l[2] * np.cos(phi)), exact_point(yw + l[2] * np.sin(phi))
    sols = ref.ik_planar_3r(*l, x, y, phi)
    if len(sols) != {"two": 2, "one": 1, "none": 0}[case]:
        raise IllPosed("the target is not of the case asked")
    T = np.eye(4)
    T[:3, :3] = np.round(ref.exp_rotation([0, 0, 1], phi), 12) + 0.0
    T[:2, 3] = [x, y]
    statement = (f"A planar 3R arm has link lengths ${', '.join(num(v) for v in l)}$. Find every $(\\theta_1, \\theta_2, \\theta_3)$ that puts its tool at "
                 f"$(x, y) = ({num(x, GIVEN_DIGITS)}, {num(y, GIVEN_DIGITS)})$ with orientation "
                 f"$\\phi = \\theta_1 + \\theta_2 + \\theta_3 = {degrees(phi)}$.")
    steps = planar_3r_steps(l, x, y, phi)
    return Draft({"link_lengths": list(l), "target": [x, y, phi]}, statement, _count_and_set(sols, 3, ik_check(rb, T)), steps,
                 Figure(rb))


#: The share of ``ik-spherical-wrist`` variants (``case="any"``) whose pose is out of reach.
UNREACHABLE_SHARE = 0.2


def _beyond_reach(rng, chain) -> np.ndarray:
    """An exact point farther from the base than :func:`reach_bound`: no joint values reach it."""
    c, s_ = (float(v) for v in EXACT_DIRECTIONS[rng.integers(len(EXACT_DIRECTIONS))])
    r = np.ceil(reach_bound(chain) * 4) / 4 + float(rng.choice([0.25, 0.5]))
    return np.array([exact_point(r * c), exact_point(r * s_), 0.0])


@register("ik-spherical-wrist", "All IK solutions of a 6R arm with a spherical wrist", "inverse kinematics",
          {"robot": Option("puma-560", ("puma-560", "random")),
           "convention": Option("auto", ("auto", "standard", "modified"),
                                help="the DH convention of the table shown (auto: the PUMA's own modified table, standard for random arms)"),
           "case": Option("any", ("any", "reachable", "none"),
                          help="any (a reachable pose, or one out of reach in a fifth of the variants), always reachable, or none")})
def ik_spherical_wrist(rng, robot, convention, case):
    """Kinematic decoupling / Pieper: the wrist centre gives θ1..θ3, then two wrist solutions each (up to 8).

    The target is the pose at quarter-turn joint values (θ5 = ±90°), so every entry of it is exact;
    the key is checked against a many-start numerical search, so it lists every solution, once.
    """
    case = {"any": "any", "reachable": "two"}.get(case, case)
    if robot == "puma-560":
        rb = with_convention(named_robot("puma-560"), convention)
    else:
        conv = "standard" if convention == "auto" else convention
        rb = random_dh_robot(rng, "RRRRRR", 6, conv, hand=True)
        dh = rb.dh.copy()
        h = np.pi / 2
        if conv == "modified":
            dh[4, 0] = dh[5, 0] = dh[4, 2] = 0.0
            dh[4, 1], dh[5, 1] = h, -h
        else:
            dh[3, 0] = dh[4, 0] = dh[4, 2] = 0.0
            dh[3, 1], dh[4, 1] = -h, h
        rb = robot_from_dh("6R arm with a spherical wrist", ref.DHChain(dh, "RRRRRR", conv))
        require_generic_rank(rb, rng)
    q = rng.integers(-1, 3, 6) * (np.pi / 2)
    q[4] = float(rng.choice([-1.0, 1.0])) * np.pi / 2  # away from the wrist singularity
    T_shown = np.round(ref.fk_dh(rb.chain, q), 12) + 0.0
    T = ref.project_to_se3(T_shown)
    try:
        sols = ref.ik_spherical_wrist(rb.chain, T)
    except ValueError as exc:
        raise IllPosed(str(exc)) from None
    if len(sols) < 2 or len(sols) > 8 or any(abs(np.sin(s[4])) < 0.05 for s in sols):
        raise IllPosed("near a wrist singularity, too few branches or too many")
    S, M = rb.screws_space(), rb.M
    for sol in sols:
        require_conditioned(ref.jacobian_space(S, sol), "a solution (a singular target pose)")
    # Decided once the reachable pose passed (so redraws do not tilt the share): the same orientation, the tool
    # beyond any place the arm reaches.
    if (rng.random() < UNREACHABLE_SHARE) if case == "any" else case == "none":
        T_shown[:3, 3] = _beyond_reach(rng, rb.chain)
        T = ref.project_to_se3(T_shown)
        sols = ref.ik_spherical_wrist(rb.chain, T)
        if sols:
            raise ValueError(f"ik-spherical-wrist: a target beyond {reach_bound(rb.chain):g} has solutions (the reach bound is wrong)")
    key = np.array(sols, dtype=float).T.reshape(6, len(sols))
    flaw = check_solution_set(key, S, M, T, [True] * 6, np.random.default_rng(int(rng.integers(2 ** 32))))
    if flaw:
        raise IllPosed(f"analytic key: {flaw}")
    statement = (f"The {rb.name} has the {rb.convention} DH table\n\n{dh_text(rb.chain)}\n\n"
                 f"Find all joint vectors $q$ with ${{}}^0T_6(q) = {tex(T_shown, GIVEN_DIGITS)}$ (radians), by kinematic decoupling: "
                 f"the wrist centre fixes $q_1, q_2, q_3$, then ${{}}^3R_6 = ({{}}^0R_3)^T R$ gives two wrist solutions each.")
    steps = spherical_wrist_steps(rb.chain, T, sols)
    return Draft(dh_given(rb) | {"T_sd": T_shown}, statement, _count_and_set(sols, 6, ik_check(rb, T)), steps, Figure(rb, coordinates=False))


@register("workspace-planar", "Reachable and dexterous workspace of planar arms", "inverse kinematics",
          {"robot": Option("planar-2r", ("planar-2r", "planar-3r"))})
def workspace_planar(rng, robot):
    """Reachable and dexterous workspace radii; the number of IK solutions at a point."""
    if robot == "planar-2r":
        l = nice_link_lengths(rng, 2)
        rb = planar_2r(*l)
        r_max, r_min = l[0] + l[1], abs(l[0] - l[1])
        r = float(np.round(rng.uniform(0, r_max + 0.5), 2))
        if min(abs(r - r_max), abs(r - r_min)) < 0.05:
            raise IllPosed("point too close to a boundary")
        count = 0 if (r > r_max or r < r_min) else 2
        statement = (f"A planar 2R arm has $l_1 = {num(l[0])}$, $l_2 = {num(l[1])}$. (a) What is the outer radius of its reachable workspace? "
                     f"(b) Its inner radius? (c) How many IK solutions are there for a tip position at distance {num(r)} from the base?")
        parts = [part("r_max", "(a) outer radius", Kind.SCALAR, [[r_max]]), part("r_min", "(b) inner radius", Kind.SCALAR, [[r_min]]),
                 part("count", "(c) number of solutions", Kind.COUNT, [[float(count)]])]
        if r_min == 0:
            raise IllPosed("equal links: no hole, the inner radius is 0")
        where = ("inside the annulus: two solutions, elbow up and elbow down" if count == 2
                 else "outside the annulus: no solution")
        steps = [Step("Outer radius: the arm stretched out ($\\theta_2 = 0$)", r"r_{max} = l_1 + l_2 = %s" % num(r_max), r_max),
                 Step("Inner radius: the arm folded back ($\\theta_2 = \\pi$)", r"r_{min} = |l_1 - l_2| = %s" % num(r_min), r_min),
                 Step(f"Every point with $r_{{min}} < r < r_{{max}}$ is reached twice; $r = {num(r)}$ is {where}",
                      r"%s < %s < %s \ \Rightarrow\ %d" % ((num(r_min), num(r), num(r_max), count) if count == 2 else
                                                            ((num(r), num(r_min), num(r_max), 0) if r < r_min else (num(r_min), num(r_max), num(r), 0))),
                      float(count))]
    else:
        l1, l2 = nice_link_lengths(rng, 2)
        l3 = float(rng.choice([0.25, 0.5]))
        if l3 >= min(l1, l2) or l1 == l2:
            raise IllPosed("no dexterous workspace, or no hole")
        rb = planar_3r(l1, l2, l3)
        r_max = l1 + l2 + l3
        r_min = max(0.0, max(l1, l2, l3) - (l1 + l2 + l3 - max(l1, l2, l3)))
        d_max, d_min = l1 + l2 - l3, abs(l1 - l2) + l3
        statement = (f"A planar 3R arm has $l_1 = {num(l1)}$, $l_2 = {num(l2)}$, $l_3 = {num(l3)}$. Its reachable workspace is an annulus "
                     f"(a) of outer radius $r_{{max}}$ and (b) inner radius $r_{{min}}$; its dexterous workspace (every orientation $\\phi$ "
                     f"possible) is the annulus (c) $r \\le d_{{max}}$, (d) $r \\ge d_{{min}}$. Find the four radii.")
        parts = [part("r_max", "(a) $r_{max}$", Kind.SCALAR, [[r_max]]), part("r_min", "(b) $r_{min}$", Kind.SCALAR, [[r_min]]),
                 part("d_max", "(c) $d_{max}$", Kind.SCALAR, [[d_max]]), part("d_min", "(d) $d_{min}$", Kind.SCALAR, [[d_min]])]
        if r_min == 0:
            raise IllPosed("no hole")
        steps = [Step("Reachable: stretched out, and folded back as far as the longest link allows",
                      r"r_{max} = l_1 + l_2 + l_3 = %s,\ r_{min} = \max(0,\ l_{max} - (\textstyle\sum l - l_{max})) = %s" % (num(r_max), num(r_min)),
                      np.array([r_max, r_min])),
                 Step(r"Dexterous: as $\phi$ turns, the wrist point runs round a circle of radius $l_3$ about the tool point; "
                      r"that circle must stay in the 2R annulus $|l_1 - l_2| \le \rho \le l_1 + l_2$, so $r + l_3 \le l_1 + l_2$ "
                      r"and $r - l_3 \ge |l_1 - l_2|$",
                      r"d_{max} = l_1 + l_2 - l_3 = %s,\ d_{min} = |l_1 - l_2| + l_3 = %s" % (num(d_max), num(d_min)), np.array([d_max, d_min]))]
    given = {"link_lengths": list(l) if robot == "planar-2r" else [l1, l2, l3]} | ({"r": r} if robot == "planar-2r" else {})
    return Draft(given, statement, parts, steps, Figure(rb, coordinates=False))
