"""Statics and velocity propagation (Craig, ch. 5)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from .. import steps as rs
from ..model import Figure, Kind, Mistake, Step, part
from ..options import dh_given, require_independent_axes, robot_given
from ..registry import Draft, IllPosed, Option, register
from ..robots import hand_robot, nice_degrees, nice_link_lengths, nice_theta, robot_from_dh
from ..text import CONVENTION_NOTE, angles_text, dh_text, home_text, num, robot_text, tex

#: The sign mistake of a torque answer: the joints hold the force the tip exerts (the axes are not the point here).
SIGN_HINT = ("Your torques have the opposite sign: τ = Jᵀ F are the torques the joints exert so that the tip applies F; "
             "check the direction of the force.")


def _craig_planar(l):
    """Craig's planar arm: modified DH rows (a_{i−1}, 0, 0, θ_i) and the tool frame at the tip."""
    k = len(l)
    dh = [[0.0, 0, 0, 0]] + [[l[i], 0, 0, 0] for i in range(k - 1)]
    tool = np.eye(4)
    tool[0, 3] = l[-1]
    return robot_from_dh(f"planar {k}R arm", ref.DHChain(dh, "R" * k, "modified", tool), link_lengths=tuple(l))


@register("static-torques", "Joint torques for a tip wrench", "statics",
          {"robot": Option("planar-2r", ("planar-2r", "random"))})
def static_torques(rng, robot):
    """τ = Jᵀ F for a tip force; force propagation link to link (Craig) for planar arms."""
    if robot == "planar-2r":
        l = nice_link_lengths(rng, 2)
        rb = _craig_planar(l)
        q = nice_degrees(rng, 2)
        f = rng.integers(-4, 5, 2).astype(float)
        if np.abs(f).max() == 0 or abs(np.sin(q[1])) < 0.2:
            raise IllPosed("no force, or near singular")
        F_tip = np.r_[f, 0.0, 0.0, 0.0, 0.0]
        r = ref.propagate_forces(rb.chain, q, F_tip)
        tau = r.tau
        s2, c2 = np.sin(q[1]), np.cos(q[1])
        J3 = np.array([[l[0] * s2, 0.0], [l[0] * c2 + l[1], l[1]]])  # ³J, rows x, y of the tip frame
        J0 = ref.jacobian_dh(rb.chain, q)  # at the tip frame's origin, base axes
        mistakes = [Mistake("space-body-swapped", (J0[:2].T @ f).reshape(-1, 1), "The force is given in the tip frame {3}; use ³J (or rotate the force to {0})."),
                    Mistake("transposed", (J3 @ f).reshape(-1, 1), "τ = Jᵀ F: you multiplied by J."),
                    Mistake("sign-flipped", -tau.reshape(-1, 1), SIGN_HINT)]
        statement = (f"A planar 2R arm (Craig's two-link example) has $l_1 = {num(l[0])}$, $l_2 = {num(l[1])}$ and is at "
                     f"{angles_text(q)}. Its tip exerts the force "
                     f"${{}}^3F = {tex(f)}$ (in the tip frame {{3}}, whose $x$ axis points along link 2). Find the joint torques $\\tau$ that hold it.")
        steps = [Step(f"Link {i + 1}: force and moment in frame {i + 1}", r"{}^{%d}f = %s,\ {}^{%d}n = %s" % (i + 1, tex(r.f[i]), i + 1, tex(r.n[i])))
                 for i in reversed(range(2))]  # in the order the method runs: from the tip inward
        steps.append(Step("Torques about each joint axis", r"\tau = {}^3J^T\,{}^3F = %s" % tex(tau)))
        given = {"link_lengths": list(l), "theta": q, "F_tip": f}
        figure = Figure(rb, tuple(q), tuple(F_tip[:3]), "tip", coordinates=False, tool_name="3")  # the statement's tip frame {3}
    else:
        rb = hand_robot(rng, None, 3)
        require_independent_axes(rb)
        q = nice_theta(rng, rb)
        S, B = rb.screws_space(), rb.screws_body()
        J_s, J_b = ref.jacobian_space(S, q), ref.jacobian_body(B, q)
        F_s = rng.integers(-3, 4, 6).astype(float)
        if np.abs(F_s).max() == 0:
            raise IllPosed("no wrench")
        tau = J_s.T @ F_s
        mistakes = [Mistake("space-body-swapped", (J_b.T @ F_s).reshape(-1, 1), "The wrench is in {s}: use J_sᵀ, not J_bᵀ."),
                    Mistake("twist-order-swapped", (J_s.T @ np.r_[F_s[3:], F_s[:3]]).reshape(-1, 1), "Wrenches are ordered [m; f], moment first."),
                    Mistake("sign-flipped", -tau.reshape(-1, 1), SIGN_HINT)]
        statement = (f"For the robot in the figure:\n\n{robot_text(rb)}\n\n{home_text(rb)}\n\nAt $\\theta = {tex(q)}$ the tool applies the "
                     f"wrench $\\mathcal F_s = {tex(F_s)}$ (in {{s}}, ordered $[m; f]$). Find the joint torques/forces $\\tau = J_s^T \\mathcal F_s$.\n\n{CONVENTION_NOTE}")
        steps = rs.jacobian_space_steps(S, q) + [Step("Torques", r"\tau = J_s^T \mathcal F_s = %s" % tex(tau))]
        given = robot_given(rb) | {"theta": q, "F_s": F_s}
        figure = Figure(rb)
    return Draft(given, statement, [part("tau", "$\\tau$", Kind.VECTOR, tau, mistakes)], steps, figure)


@register("velocity-propagation", "Velocity propagation link to link", "velocity kinematics",
          {"robot": Option("planar-2r", ("planar-2r", "planar-3r"))})
def velocity_propagation(rng, robot):
    """ω and v link by link (Craig); the tip velocity in the tip frame and in the base frame."""
    k = 2 if robot == "planar-2r" else 3
    l = nice_link_lengths(rng, k)
    rb = _craig_planar(l)
    q = nice_degrees(rng, k)
    qd = rng.integers(-3, 4, k) * 0.5 + 0.0
    if np.abs(qd).max() == 0:
        raise IllPosed("at rest")
    r = ref.propagate_velocities(rb.chain, q, qd)
    v_tip, v_base = r.v[-1], r.v_base
    if np.abs(v_tip).max() < 1e-6:
        raise IllPosed("tip at rest")
    t = k + 1
    statement = (f"A planar {k}R arm has the modified (Craig) DH table\n\n{dh_text(rb.chain, str(t))}\n\n"
                 f"(the tip frame {{{t}}}, at distance $l_{k} = {num(l[-1])}$ along $x_{k}$). At "
                 + angles_text(q)
                 + f" the joints move at $\\dot\\theta = {tex(qd)}$ rad/s. Propagating velocities link by link, find the velocity of the "
                 f"tip (a) in the tip frame, ${{}}^{t}v_{t}$, and (b) in the base frame, ${{}}^0v_{t}$.")
    steps = [Step(f"Frame {i}", r"{}^{%d}\omega_{%d} = %s,\ {}^{%d}v_{%d} = %s" % (i, i, tex(r.omega[i]), i, i, tex(r.v[i])))
             for i in range(1, len(r.v))]
    steps.append(Step("In the base frame", r"{}^0v_{%d} = {}^0_{%d}R\,{}^{%d}v_{%d} = %s" % (t, t, t, t, tex(v_base))))
    parts = [part("v_tip", f"(a) ${{}}^{t}v_{t}$", Kind.VECTOR, v_tip, [Mistake("space-body-swapped", v_base.reshape(-1, 1), "This is the tip velocity in the base frame; (a) asks for it in the tip frame.")]),
             part("v_base", f"(b) ${{}}^0v_{t}$", Kind.VECTOR, v_base, [Mistake("space-body-swapped", v_tip.reshape(-1, 1), "This is the tip velocity in the tip frame; (b) asks for it in the base frame.")])]
    return Draft(dh_given(rb) | {"theta": q, "theta_dot": qd}, statement, parts, steps, Figure(rb, tuple(q), coordinates=False, tool_name=str(t)))
