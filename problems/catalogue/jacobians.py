"""Space and body Jacobians and twists from joint rates (Lynch & Park, ch. 5)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .. import steps as rs
from ..mistakes import jacobian_mistakes, twist_mistakes
from ..model import Figure, Kind, Step, part
from ..options import JACOBIAN_N, ROBOT_OPTIONS, is_random, pick_robot, require_conditioned, robot_given
from ..registry import Draft, IllPosed, Option, register
from ..robots import ALIASES, nice_theta
from ..text import CONVENTION_NOTE, home_text, robot_text, tex


def _setup(rng, robot, joints, n):
    rb, hand = pick_robot(rng, robot, joints, n)
    theta = nice_theta(rng, rb, hand)
    S, B, M = rb.screws_space(), rb.screws_body(), rb.M
    J_s, J_b = ref.jacobian_space(S, theta), ref.jacobian_body(B, theta)
    if is_random(robot):
        require_conditioned(J_s, "the asked pose", 1e-6)  # no two columns dependent at θ
    T = ref.fk_space(S, M, theta)
    J_g = ref.geometric_from_space_jacobian(J_s, T[:3, 3])
    return rb, hand, theta, J_s, J_b, J_g


def _given(rb, theta):
    return f"For the robot in the figure:\n\n{robot_text(rb)}\n\n{home_text(rb)}\n\nThe joints are at $\\theta = {tex(theta)}$."


JACOBIAN_OPTIONS = ROBOT_OPTIONS | {
    "n": JACOBIAN_N,
    # The lecture's RRP robot is left out: its joints 1 and 2 are coaxial and joint 3 slides along that axis,
    # so its Jacobian equals its screw list at every pose (the answer would be given).
    "robot": Option("random", ("random", "general", "lecture-prpr", "lecture-ik-6r"), aliases=ALIASES,
                    help="random hand-solvable, random general, or a named robot"),
}


@register("jacobian-space", "Space Jacobian", "Jacobians", JACOBIAN_OPTIONS)
def jacobian_space(rng, robot, joints, n):
    """J_s(θ): column i is [Ad_{e^{[S1]θ1}⋯e^{[S_{i−1}]θ_{i−1}}}] S_i."""
    rb, _, theta, J_s, J_b, J_g = _setup(rng, robot, joints, n)
    statement = f"{_given(rb, theta)}\n\nFind the space Jacobian $J_s(\\theta)$ ($6\\times{rb.n}$, rows $[\\omega; v]$).\n\n{CONVENTION_NOTE}"
    p = part("J_s", "$J_s(\\theta)$", Kind.JACOBIAN, J_s, jacobian_mistakes(J_s, J_b, J_g))
    return Draft(robot_given(rb) | {"theta": theta}, statement, [p], rs.jacobian_space_steps(rb.screws_space(), theta),
                 Figure(rb))


@register("jacobian-body", "Body Jacobian", "Jacobians", JACOBIAN_OPTIONS)
def jacobian_body(rng, robot, joints, n):
    """J_b(θ), directly from the body screws or as [Ad_{T_bs}] J_s."""
    rb, _, theta, J_s, J_b, J_g = _setup(rng, robot, joints, n)
    statement = (f"{_given(rb, theta)}\n\nFind the body Jacobian $J_b(\\theta)$ ($6\\times{rb.n}$, rows $[\\omega; v]$), "
                 f"either from the body screws or as $[\\mathrm{{Ad}}_{{T_{{bs}}}}] J_s$.\n\n{CONVENTION_NOTE}")
    p = part("J_b", "$J_b(\\theta)$", Kind.JACOBIAN, J_b, jacobian_mistakes(J_b, J_s, J_g))
    return Draft(robot_given(rb, screws=("S", "B")) | {"theta": theta}, statement, [p],
                 rs.jacobian_body_steps(rb.screws_body(), theta), Figure(rb))


@register("twist-from-rates", "Twists from joint rates", "Jacobians", JACOBIAN_OPTIONS)
def twist_from_rates(rng, robot, joints, n):
    """V_s = J_s θ̇ and V_b = J_b θ̇."""
    rb, _, theta, J_s, J_b, _ = _setup(rng, robot, joints, n)
    theta_dot = rng.integers(-4, 5, rb.n) * 0.1 + 0.0
    if np.abs(theta_dot).max() == 0:
        raise IllPosed("all joints at rest")
    V_s, V_b = J_s @ theta_dot, J_b @ theta_dot
    statement = (f"{_given(rb, theta)}\n\nThe joint rates are $\\dot\\theta = {tex(theta_dot)}$.\n\n"
                 f"(a) Find the spatial twist $\\mathcal V_s$ of the tool.\n\n(b) Find its body twist $\\mathcal V_b$.\n\n{CONVENTION_NOTE}")
    parts = [part("V_s", "(a) $\\mathcal V_s = J_s\\dot\\theta$", Kind.TWIST, V_s, twist_mistakes(V_s, V_b)),
             part("V_b", "(b) $\\mathcal V_b = J_b\\dot\\theta$", Kind.TWIST, V_b, twist_mistakes(V_b, V_s))]
    steps = rs.jacobian_space_steps(rb.screws_space(), theta) + [
        Step("Spatial twist", r"\mathcal V_s = J_s\dot\theta = %s" % tex(V_s)),
        Step("Body Jacobian", r"J_b = [\mathrm{Ad}_{T_{bs}}] J_s = %s" % tex(J_b)),
        Step("Body twist", r"\mathcal V_b = J_b\dot\theta = %s" % tex(V_b))]
    return Draft(robot_given(rb, screws=("S", "B")) | {"theta": theta, "theta_dot": theta_dot}, statement, parts, steps,
                 Figure(rb))
