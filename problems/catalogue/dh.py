"""Denavit–Hartenberg problems: link transforms, FK, the geometric Jacobian, PoE conversion (Craig, ch. 3; Corke, ch. 7)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .. import steps as rs
from ..mistakes import matrix_mistakes, swap_halves
from ..model import Figure, Kind, Mistake, Step, part
from ..options import DH_OPTIONS, dh_given, pick_dh_robot
from ..registry import Draft, IllPosed, Option, register
from ..text import CONVENTION_NOTE, angles_text, degrees, dh_text, end_frame, num, tex


def _other(convention):
    return "modified" if convention == "standard" else "standard"


def _other_chain(chain):
    """The same table read in the other convention (the mistake, not a conversion)."""
    return ref.DHChain(chain.dh, chain.joints, _other(chain.convention), chain.tool)


def dh_pose(rng, rb):
    """Joint values: multiples of 15° for revolute joints, 0.1 steps for prismatic ones."""
    q = np.where(np.array([j == "R" for j in rb.joint_types]),
                 np.radians(rng.integers(-11, 12, rb.n) * 15.0), rng.integers(1, 6, rb.n) * 0.1) + 0.0
    if np.abs(q).max() == 0:
        raise IllPosed("all joints at zero")
    return q


def _degrees_mistake(chain, q):
    """The table and angles used in degrees as if they were radians."""
    d = np.array(chain.dh)
    d[:, 1] = np.degrees(d[:, 1])
    d[:, 3] = np.degrees(d[:, 3])
    qd = np.where(np.array([j == "R" for j in chain.joints]), np.degrees(q), q)
    wrong = ref.fk_dh(ref.DHChain(d, chain.joints, chain.convention, chain.tool), qd)
    return Mistake("degrees", wrong, "Angles must be converted to radians before taking sines and cosines.")


@register("dh-link-transform", "One DH link transform", "Denavit–Hartenberg",
          {"convention": Option("standard", ("standard", "modified")), "hand": Option(True, (True, False))})
def dh_link_transform(rng, convention, hand):
    """^{i−1}T_i of one DH row, standard or modified."""
    a = float(rng.integers(1, 5)) if hand else float(np.round(rng.uniform(0.1, 2), 2))
    d = float(rng.integers(0, 4)) if hand else float(np.round(rng.uniform(0, 1), 2))
    alpha = np.radians(float(rng.choice([90.0, -90.0, 0.0] if hand else np.arange(-165.0, 180.0, 15.0))))
    theta = np.radians(float(rng.choice(np.arange(-165.0, 180.0, 15.0 if not hand else 30.0))))
    if abs(np.sin(theta)) < 1e-9 or (abs(np.sin(alpha)) < 1e-9 and hand and rng.random() < 0.5):
        raise IllPosed("a trivial row")
    T = ref.transform_from_dh(a, alpha, d, theta, convention)
    other = ref.transform_from_dh(a, alpha, d, theta, _other(convention))
    wrong_deg = ref.transform_from_dh(a, np.degrees(alpha), d, np.degrees(theta), convention)
    mistakes = [Mistake("dh-convention-swapped", other), Mistake("degrees", wrong_deg)] + matrix_mistakes(T, transform=True)
    labels = ("a_i", "\\alpha_i") if convention == "standard" else ("a_{i-1}", "\\alpha_{i-1}")
    formula = r"R_z(\theta_i) T_z(d_i) T_x(a_i) R_x(\alpha_i)" if convention == "standard" else r"R_x(\alpha_{i-1}) T_x(a_{i-1}) R_z(\theta_i) T_z(d_i)"
    statement = (f"A link has the {convention} DH parameters ${labels[0]} = {num(a)}$, ${labels[1]} = {degrees(alpha)}$, "
                 f"$d_i = {num(d)}$, $\\theta_i = {degrees(theta)}$. Find the link transform "
                 f"${{}}^{{i-1}}T_i = {formula}$.")
    steps = [Step(f"{convention} convention", r"{}^{i-1}T_i = %s = %s" % (formula, tex(T)))]
    return Draft({"dh_row": [a, alpha, d, theta], "convention": convention}, statement,
                 [part("T", "${}^{i-1}T_i$", Kind.TRANSFORM, T, mistakes)], steps)


@register("dh-fk", "Forward kinematics from a DH table", "Denavit–Hartenberg", DH_OPTIONS)
def dh_fk(rng, robot, convention, joints, n, hand):
    """^0T_n as the product of the link transforms."""
    rb = pick_dh_robot(rng, robot, convention, joints, n, hand)
    chain = rb.chain
    q = dh_pose(rng, rb)
    T = ref.fk_dh(chain, q)
    links = ref.link_transforms(chain, q)
    reverse = np.linalg.multi_dot(links[::-1]) if len(links) > 1 else links[0]
    mistakes = [Mistake("dh-convention-swapped", ref.fk_dh(_other_chain(chain), q)),
                Mistake("product-order", reverse), _degrees_mistake(chain, q)] + matrix_mistakes(T, transform=True)
    end, words = end_frame(chain)
    statement = (f"The {rb.name} has the following {chain.convention} DH table (joint variables marked):\n\n{dh_text(chain)}\n\n"
                 f"Find ${{}}^0T_{{{end}}}$, the pose of {words}, at {angles_text(q, chain.joints)}.")
    return Draft(dh_given(rb) | {"q": q}, statement,
                 [part("T_0n", f"${{}}^0T_{{{end}}}$", Kind.TRANSFORM, T, mistakes)], rs.dh_fk_steps(chain, q),
                 Figure(rb, coordinates=False))


@register("dh-jacobian", "Geometric Jacobian from DH", "Denavit–Hartenberg", DH_OPTIONS)
def dh_jacobian(rng, robot, convention, joints, n, hand):
    """The geometric Jacobian [v; ω] of the last frame's origin, in base axes (RVC jacob0)."""
    rb = pick_dh_robot(rng, robot, convention, joints, n, hand)
    chain = rb.chain
    q = dh_pose(rng, rb)
    J = ref.jacobian_dh(chain, q)
    S, _, _ = ref.dh_to_poe(chain)
    J_s = ref.jacobian_space(S, q)
    mistakes = [Mistake("geometric-vs-space-jacobian", J_s), Mistake("twist-order-swapped", swap_halves(J), "The geometric Jacobian is ordered [v; ω], linear part first."),
                Mistake("dh-convention-swapped", ref.jacobian_dh(_other_chain(chain), q)), Mistake("sign-flipped", -J)]
    frames = ref.frames_dh(chain, q)
    end, words = end_frame(chain)
    names = [str(i) for i in range(chain.n + 1)] + (["t"] if chain.tool is not None else [])
    steps = [Step(f"Frame {{{name}}}", r"{}^0T_{%s} = %s" % (name, tex(F)), F) for name, F in zip(names, frames)]
    steps.append(Step(r"Columns: $[z_i \times (o_n - o_i);\ z_i]$ for revolute, $[z_i;\ 0]$ for prismatic joints", r"J = %s" % tex(J), J))
    statement = (f"The {rb.name} has the following {chain.convention} DH table:\n\n{dh_text(chain)}\n\n"
                 f"At {angles_text(q, chain.joints)}, find the geometric Jacobian $J = \\begin{{bmatrix}} J_v \\\\ J_\\omega \\end{{bmatrix}}$ "
                 f"(rows $[v; \\omega]$: the velocity of the origin of {words} and the angular velocity, in base-frame axes).")
    return Draft(dh_given(rb) | {"q": q}, statement, [part("J", f"$J(q)$, 6×{rb.n}, rows $[v; \\omega]$", Kind.JACOBIAN, J, mistakes)],
                 steps, Figure(rb, coordinates=False))


@register("dh-to-poe", "PoE description of a DH robot", "Denavit–Hartenberg", DH_OPTIONS)
def dh_to_poe(rng, robot, convention, joints, n, hand):
    """M and the space screws S of a robot given by its DH table."""
    rb = pick_dh_robot(rng, robot, convention, joints, n, hand)
    chain = rb.chain
    S, B, M = ref.dh_to_poe(chain)
    _, _, M_other = ref.dh_to_poe(_other_chain(chain))
    end, words = end_frame(chain)
    S_mistakes = [Mistake("space-body-swapped", B), Mistake("twist-order-swapped", swap_halves(S)), Mistake("sign-flipped", -S)]
    M_mistakes = [Mistake("dh-convention-swapped", M_other)] + matrix_mistakes(M, transform=True)
    statement = (f"The {rb.name} has the following {chain.convention} DH table:\n\n{dh_text(chain)}\n\n"
                 f"Describe it by the product of exponentials: (a) the home pose $M = {{}}^0T_{{{end}}}(0)$ of {words} and "
                 f"(b) the space screw axes $S$ ($6\\times{rb.n}$).\n\n{CONVENTION_NOTE}")
    steps = rs.dh_fk_steps(chain, np.zeros(rb.n))
    steps += [s for i in range(rb.n) for s in rs.screw_steps(S[:, i], i + 1)]
    return Draft(dh_given(rb), statement,
                 [part("M", "(a) $M$", Kind.TRANSFORM, M, M_mistakes), part("S", "(b) $S$", Kind.MATRIX, S, S_mistakes)], steps,
                 Figure(rb, coordinates=False))
