"""Product of exponentials: home pose, screw lists, forward kinematics (Lynch & Park, ch. 4)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .. import steps as rs
from ..mistakes import matrix_mistakes, swap_halves, v_sign_mistake
from ..model import Figure, Kind, Mistake, Step, part
from ..options import ROBOT_OPTIONS, pick_robot, robot_given
from ..registry import Draft, Option, register
from ..robots import ALIASES, nice_theta
from ..text import CONVENTION_NOTE, home_text, robot_text, tex


def _direction(v) -> str:
    names = ("x_s", "y_s", "z_s")
    k = int(np.argmax(np.abs(v)))
    return ("" if v[k] > 0 else "-") + names[k]


@register("poe-home", "Home pose M of the tool frame", "product of exponentials",
          ROBOT_OPTIONS | {"robot": Option("random", ("random", "lecture-rrp", "lecture-prpr"), aliases=ALIASES)})
def poe_home(rng, robot, joints, n):
    """M of the tool frame from the robot's description (axis-aligned tool frame)."""
    rb, _ = pick_robot(rng, robot, joints, n)
    M = rb.M
    R, p = M[:3, :3], M[:3, 3]
    words = ", ".join(f"${a}$ points along ${_direction(R[:, k])}$" for k, a in enumerate(("x_b", "y_b", "z_b")))
    statement = (f"At the home position of the robot in the figure, {words}, and the origin of {{b}} is at "
                 f"$p = {tex(p)}$ in {{s}}. Write the home pose $M = T_{{sb}}(0)$.")
    R_rows = M.copy()
    R_rows[:3, :3] = R.T
    mistakes = [Mistake("transposed", R_rows, "The columns of R are the axes of {b} written in {s}; you wrote them as rows.")]
    mistakes += [m for m in matrix_mistakes(M, transform=True) if m.code == "inverse"]
    steps = [Step("Columns of R: the axes of {b} in {s}", r"R = %s" % tex(R)), Step("Home pose", r"M = %s" % tex(M))]
    return Draft({"p": p}, statement, [part("M", "$M$, a 4×4 transform", Kind.TRANSFORM, M, mistakes)],
                 steps, Figure(rb))


@register("poe-screws", "Space and body screw axes of a robot", "product of exponentials", ROBOT_OPTIONS)
def poe_screws(rng, robot, joints, n):
    """The space screws S (in {s}) and the body screws B (in {b}) of every joint."""
    rb, hand = pick_robot(rng, robot, joints, n)
    S, B = rb.screws_space(), rb.screws_body()
    statement = (f"The robot in the figure has {rb.n} joints:\n\n{robot_text(rb)}\n\n{home_text(rb)}\n\n"
                 f"(a) Write the space screw axes $S$ (a $6\\times {rb.n}$ matrix, one column per joint).\n\n"
                 f"(b) Write the body screw axes $\\mathcal B$ (expressed in {{b}} at home).\n\n{CONVENTION_NOTE}")
    parts = [
        part("S", f"(a) $S$, 6×{rb.n}", Kind.MATRIX, S, [Mistake("space-body-swapped", B), Mistake("twist-order-swapped", swap_halves(S)), v_sign_mistake(S)]),
        part("B", f"(b) $\\mathcal B$, 6×{rb.n}", Kind.MATRIX, B, [Mistake("space-body-swapped", S), Mistake("twist-order-swapped", swap_halves(B)), v_sign_mistake(B)]),
    ]
    steps = [s for i in range(rb.n) for s in rs.screw_steps(S[:, i], i + 1, point=rb.joints[i].point)]
    steps.append(Step("Body screws", r"\mathcal B = [\mathrm{Ad}_{M^{-1}}] S = %s" % tex(B)))
    return Draft(robot_given(rb, screws=()), statement, parts, steps, Figure(rb))


@register("poe-fk", "Forward kinematics by the product of exponentials", "product of exponentials",
          ROBOT_OPTIONS | {"form": Option("space", ("space", "body"))})
def poe_fk(rng, robot, joints, n, form):
    """T(θ) by the space form e^{[S1]θ1}⋯e^{[Sn]θn}M or the body form M e^{[B1]θ1}⋯e^{[Bn]θn}."""
    rb, hand = pick_robot(rng, robot, joints, n)
    S, B, M = rb.screws_space(), rb.screws_body(), rb.M
    theta = nice_theta(rng, rb, hand)
    T = ref.fk_space(S, M, theta)
    exps = [ref.exp_twist(S[:, i], theta[i]) for i in range(rb.n)]
    reversed_product = np.linalg.multi_dot(exps[::-1] + [M]) if rb.n > 1 else exps[0] @ M
    without_home = np.linalg.multi_dot(exps) if rb.n > 1 else exps[0]
    body_with_space = M @ (np.linalg.multi_dot(exps) if rb.n > 1 else exps[0])
    mistakes = [Mistake("product-order", reversed_product), Mistake("missing-home", without_home),
                Mistake("space-body-swapped", body_with_space)] + matrix_mistakes(T, transform=True)
    if form == "space":
        given = "the space screw axes $S$ and $M$"
        steps = rs.fk_space_steps(S, M, theta, [j.point for j in rb.joints])
    else:
        given = "the body screw axes $\\mathcal B$ and $M$"
        steps = rs.fk_body_steps(B, M, theta)
    statement = (f"For the robot in the figure:\n\n{robot_text(rb)}\n\n{home_text(rb)}\n\n"
                 f"Using {given}, find the pose $T_{{sb}}(\\theta)$ of the tool at $\\theta = {tex(theta)}$ "
                 f"(radians for revolute joints).\n\n{CONVENTION_NOTE}")
    data = robot_given(rb, screws=("S",) if form == "space" else ("B",)) | {"theta": theta}
    return Draft(data, statement, [part("T_sb", "$T_{sb}(\\theta)$, a 4×4 transform", Kind.TRANSFORM, T, mistakes)],
                 steps, Figure(rb))
