"""Screws, twists, exponentials, logarithms, adjoints and wrenches (Lynch & Park, ch. 3; Craig, §5.10)."""

from __future__ import annotations

import numpy as np

from ... import reference as ref
from ..mistakes import matrix_mistakes, swap_halves, twist_mistakes
from ..closed_form_steps import matrix_log_steps
from ..model import Kind, Mistake, Step, column, part
from ..options import HAND
from ..registry import Draft, IllPosed, Option, register
from ..robots import AXES, AXIS_ALIGNED_ROTATIONS, nice_axis, nice_rotation, transform
from ..text import CONVENTION_NOTE, GIVEN_DIGITS, num, radians, tex


def _axis(rng, hand):
    return np.array(AXES[rng.integers(6)]) if hand else np.array(nice_axis(rng))


def _point(rng, hand):
    return rng.integers(-3, 4, 3).astype(float) if hand else np.round(rng.uniform(-2, 2, 3), 1) + 0.0


def _rotation(rng, hand):
    return AXIS_ALIGNED_ROTATIONS[rng.integers(len(AXIS_ALIGNED_ROTATIONS))] if hand else nice_rotation(rng)


@register("screw-axis", "Screw axis from an axis, a point and a pitch", "screws",
          {"kind": Option("any", ("revolute", "prismatic", "general", "any")), "hand": HAND})
def screw_axis(rng, kind, hand):
    """S = [ω; v] from the axis direction ŝ, a point q and the pitch h."""
    if kind == "any":
        kind = ("revolute", "prismatic", "general")[rng.integers(3)]
    s = _axis(rng, hand)
    if kind == "prismatic":
        S = ref.prismatic_screw(s)
        given = {"s_hat": s}
        what = f"a prismatic joint sliding along $\\hat s = {tex(s)}$"
        steps = [Step("ω = 0 for a prismatic joint", r"\omega = 0"), Step("v is the unit direction", r"v = \hat s = %s" % tex(s)),
                 Step("Screw axis", r"S = %s" % tex(S))]
        mistakes = [Mistake("twist-order-swapped", swap_halves(S))]
    else:
        q = _point(rng, hand)
        h = 0.0 if kind == "revolute" else float(rng.choice([-1.0, -0.5, 0.5, 1.0, 2.0]))
        if np.linalg.norm(np.cross(s, q)) < 1e-9:
            raise IllPosed("axis through the origin: v = hω would hide the −ω × q term")
        S = ref.revolute_screw(s, q, h)
        given = {"s_hat": s, "q": q, "h": h}
        what = (f"a {'revolute joint' if h == 0 else 'screw motion'} about the axis $\\hat s = {tex(s)}$ "
                f"through the point $q = {tex(q)}$" + (f" with pitch $h = {num(h)}$" if h else ""))
        v_wrong = np.cross(s, q) + h * s
        steps = [Step("ω is the unit axis", r"\omega = \hat s = %s" % tex(s)),
                 Step("v = −ω × q + hω", r"v = -\omega \times q + h\omega = %s" % tex(S[3:])),
                 Step("Screw axis", r"S = \begin{bmatrix}\omega \\ v\end{bmatrix} = %s" % tex(S))]
        mistakes = twist_mistakes(S) + [Mistake("sign-flipped", column(np.r_[s, v_wrong]), "v = −ω × q + hω: you used ω × q.")]
    statement = f"Find the screw axis $S$ (in the fixed frame {{s}}) of {what}.\n\n{CONVENTION_NOTE}"
    return Draft(given, statement, [part("S", "The screw axis $S = [\\omega; v]$ (a 6×1 column)", Kind.SCREW, S, mistakes)], steps)


@register("twist-matrix", "The se(3) matrix of a twist, and back", "screws", {"hand": HAND})
def twist_matrix_problem(rng, hand):
    """[V] ∈ se(3) from V, and V from [V]."""
    V1 = rng.integers(-3, 4, 6).astype(float) if hand else np.round(rng.uniform(-2, 2, 6), 1) + 0.0
    V2 = rng.integers(-3, 4, 6).astype(float) if hand else np.round(rng.uniform(-2, 2, 6), 1) + 0.0
    if np.abs(V1[:3]).sum() == 0 or np.abs(V2[:3]).sum() == 0 or np.abs(V1[3:]).sum() == 0:
        raise IllPosed("a twist without angular or linear part")
    M1, M2 = ref.twist_matrix(V1), ref.twist_matrix(V2)
    statement = (f"(a) Write the $4\\times 4$ matrix $[\\mathcal V]$ of the twist $\\mathcal V = {tex(V1)}$.\n\n"
                 f"(b) Which twist $\\mathcal V'$ has $[\\mathcal V'] = {tex(M2)}$?\n\n{CONVENTION_NOTE}")
    p1 = part("V_mat", "(a) $[\\mathcal V]$, a 4×4 matrix", Kind.MATRIX, M1,
              [Mistake("transposed", ref.twist_matrix(np.r_[-V1[:3], V1[3:]]), "The upper-left block is [ω] = [[0, −ω3, ω2], [ω3, 0, −ω1], [−ω2, ω1, 0]]; yours is its transpose."),
               Mistake("twist-order-swapped", ref.twist_matrix(np.r_[V1[3:], V1[:3]]))])
    p2 = part("V_prime", "(b) $\\mathcal V'$, a 6×1 column", Kind.TWIST, V2, twist_mistakes(V2))
    steps = [Step("(a) [ω] from ω and v in the last column", r"[\mathcal V] = \begin{bmatrix}{[\omega]} & v \\ 0 & 0\end{bmatrix} = %s" % tex(M1)),
             Step("(b) read ω from the skew block and v from the last column", r"\mathcal V' = %s" % tex(V2))]
    return Draft({"V": V1, "V_prime_mat": M2}, statement, [p1, p2], steps)


@register("screw-motion", "Pose after moving along a screw", "screws", {"hand": HAND})
def screw_motion(rng, hand):
    """T after moving along a screw: e^{[S]θ}T₀ (axis in {s}) and T₀e^{[B]θ} (axis in {b})."""
    s = _axis(rng, hand)
    q = _point(rng, hand)
    h = float(rng.choice([0.0, 0.0, 0.5, 1.0])) if hand else float(np.round(rng.uniform(-1, 1), 1))
    S = ref.revolute_screw(s, q, h)
    theta = float(rng.choice([0.5, 1.0, -0.5, np.pi / 2, -np.pi / 2, np.pi / 4]) if hand else np.round(rng.uniform(-2, 2), 2))
    T0 = transform(_rotation(rng, hand), rng.integers(-3, 4, 3).astype(float) if hand else np.round(rng.uniform(-2, 2, 3), 1))
    E = ref.exp_twist(S, theta)
    T_s, T_b = E @ T0, T0 @ E
    statement = (f"A body starts at $T_0 = {tex(T0)}$. The screw $S = {tex(S)}$ (axis $\\hat s = {tex(s)}$ through "
                 f"$q = {tex(q)}$, pitch {num(h)}) is followed for $\\theta = {radians(theta)}$.\n\n"
                 f"(a) Find the final pose when $S$ is expressed in the fixed frame {{s}}.\n\n"
                 f"(b) Find the final pose when the same 6-vector is a screw $\\mathcal B$ expressed in the body frame.\n\n{CONVENTION_NOTE}")
    parts = [
        part("T_space", "(a) $e^{[S]\\theta} T_0$", Kind.TRANSFORM, T_s, [Mistake("product-order", T_b)] + matrix_mistakes(T_s, transform=True)),
        part("T_body", "(b) $T_0 e^{[\\mathcal B]\\theta}$", Kind.TRANSFORM, T_b, [Mistake("product-order", T_s)] + matrix_mistakes(T_b, transform=True)),
    ]
    steps = [Step("The exponential", r"e^{[S]\theta} = %s" % tex(E)),
             Step("(a) premultiply: the screw is fixed in {s}", r"T = e^{[S]\theta} T_0 = %s" % tex(T_s)),
             Step("(b) postmultiply: the screw moves with the body", r"T = T_0 e^{[\mathcal B]\theta} = %s" % tex(T_b))]
    return Draft({"S": S, "theta": theta, "T0": T0}, statement, parts, steps)


@register("matrix-log", "Matrix logarithm: screw and distance from a transform", "screws",
          {"case": Option("rotation", ("rotation", "translation", "near-pi")), "hand": HAND})
def matrix_log(rng, case, hand):
    """(S, θ) from T, including pure translations and rotations near π."""
    if case == "translation":
        d = _axis(rng, hand) if hand else np.array(nice_axis(rng))
        dist = float(rng.integers(1, 5)) if hand else float(np.round(rng.uniform(0.5, 3), 1))
        S, theta = np.r_[0, 0, 0, d], dist
    elif hand:
        # Exact data: an axis-aligned axis through an integer point, an angle whose cosine and sine are exact
        # (a quarter turn, the 3-4-5 or, near π, the 7-24-25 triangle) and an integer slide along the axis,
        # so every entry of T is an exact short decimal and the key is the log of exactly what is printed.
        s_hat, q = _axis(rng, hand), _point(rng, hand)
        cosines = (-0.96,) if case == "near-pi" else (0.0, 0.6, -0.6, 0.8, -0.8)
        theta = float(np.arccos(rng.choice(cosines)))
        c, si = round(float(np.cos(theta)), 12), round(float(np.sin(theta)), 12)
        K = ref.skew(s_hat)
        R = np.eye(3) + si * K + (1 - c) * (K @ K)
        slide = float(rng.choice([0.0, 0.0, 1.0, 2.0]))
        T_shown = np.round(transform(R, (np.eye(3) - R) @ q + slide * s_hat), 12) + 0.0
        S = None
    else:
        s = _axis(rng, hand)
        q = _point(rng, hand)
        S = ref.revolute_screw(s, q, float(rng.choice([0.0, 0.5, 1.0])) if hand else float(np.round(rng.uniform(-1, 1), 1)))
        if case == "near-pi":
            theta = float(np.round(np.pi - rng.uniform(0.05, 0.3), 2))
        else:
            theta = float(rng.choice([np.pi / 6, np.pi / 4, np.pi / 3, np.pi / 2, 2 * np.pi / 3]) if hand
                          else np.round(rng.uniform(0.3, 2.6), 2))
    # Near π the angle is acos((tr R − 1)/2), whose slope there is 1/sin θ: a rotation rounded to 4 decimals moves
    # the log a student (or MR's MatrixLog6) takes of the printed T by up to 2e-2. Six decimals keep it under 1e-4.
    digits = GIVEN_DIGITS if case == "near-pi" and not hand else 4
    if S is not None:
        T_shown = np.round(ref.exp_twist(S, theta), digits) + 0.0
    # The key is the log of what is displayed: for rounded data, T with its rotation
    # projected onto SO(3) (the nearest rotation, by SVD).
    T = ref.project_to_se3(T_shown)
    S_key, theta_key = ref.log_transform(T)
    if case != "translation" and theta_key > np.pi - 0.02 or abs(theta_key) < 1e-9:
        raise IllPosed("θ too close to π: the axis sign is ambiguous")
    statement = (f"Find the unit screw axis $S$ and the distance $\\theta$ with $e^{{[S]\\theta}} = T$ for\n\n"
                 f"$$T = {tex(T_shown, digits)}$$\n\nTake $\\|\\omega\\| = 1$ and $\\theta \\in [0, \\pi]$ when $T$ rotates, "
                 f"or $\\omega = 0$, $\\|v\\| = 1$ for a pure translation.\n\n{CONVENTION_NOTE}")
    parts = [part("S", "The unit screw axis $S$", Kind.SCREW, S_key, twist_mistakes(S_key)),
             part("theta", "The distance $\\theta$", Kind.SCALAR, [[theta_key]],
                  [Mistake("degrees", [[np.degrees(theta_key)]])] + _wrapped_angles(theta_key) if case != "translation" else [])]
    steps = matrix_log_steps(T, S_key)
    return Draft({"T": T_shown}, statement, parts, steps)


def _wrapped_angles(theta):
    """Equivalent logarithms outside θ ∈ [0, π]: θ + 2π, and with the axis reversed −θ, 2π − θ."""
    feedback = "That is an equivalent angle, but the question asks for θ in [0, π] (with ‖ω‖ = 1)."
    return [Mistake("angle-wrapped", [[t]], feedback) for t in (theta + 2 * np.pi, -theta, 2 * np.pi - theta)]


@register("adjoint-twist", "Changing the frame of a twist with the adjoint", "screws", {"hand": HAND})
def adjoint_twist(rng, hand):
    """V_s = [Ad_{T_sb}] V_b, and V_b = [Ad_{T_bs}] V_s."""
    R = _rotation(rng, hand)
    p = rng.integers(-3, 4, 3).astype(float) if hand else np.round(rng.uniform(-2, 2, 3), 1)
    T_sb = transform(R, p)
    V_b = rng.integers(-2, 3, 6).astype(float) if hand else np.round(rng.uniform(-2, 2, 6), 1) + 0.0
    V_s2 = rng.integers(-2, 3, 6).astype(float) if hand else np.round(rng.uniform(-2, 2, 6), 1) + 0.0
    if np.abs(V_b[:3]).sum() == 0 or np.abs(V_s2[:3]).sum() == 0:
        raise IllPosed("twist without rotation")
    Ad, Ad_inv = ref.adjoint(T_sb), ref.adjoint(ref.inverse_transform(T_sb))
    V_s, V_b2 = Ad @ V_b, Ad_inv @ V_s2
    statement = (f"The body frame is at $T_{{sb}} = {tex(T_sb)}$.\n\n(a) A body twist is $\\mathcal V_b = {tex(V_b)}$. "
                 f"Find the spatial twist $\\mathcal V_s$.\n\n(b) Another motion has spatial twist $\\mathcal V_s' = {tex(V_s2)}$. "
                 f"Find its body twist $\\mathcal V_b'$.\n\nUse $[\\mathrm{{Ad}}_T] = \\begin{{bmatrix}} R & 0 \\\\ {{[p]}}R & R\\end{{bmatrix}}$. {CONVENTION_NOTE}")
    parts = [part("V_s", "(a) $\\mathcal V_s$", Kind.TWIST, V_s, twist_mistakes(V_s, Ad_inv @ V_b)),
             part("V_b_prime", "(b) $\\mathcal V_b'$", Kind.TWIST, V_b2, twist_mistakes(V_b2, Ad @ V_s2))]
    steps = [Step("The adjoint of $T_{sb}$", r"[\mathrm{Ad}_{T_{sb}}] = %s" % tex(Ad)),
             Step("(a)", r"\mathcal V_s = [\mathrm{Ad}_{T_{sb}}]\mathcal V_b = %s" % tex(V_s)),
             Step("(b) with $T_{bs} = T_{sb}^{-1}$", r"\mathcal V_b' = [\mathrm{Ad}_{T_{bs}}]\mathcal V_s' = %s" % tex(V_b2))]
    return Draft({"T_sb": T_sb, "V_b": V_b, "V_s_prime": V_s2}, statement, parts, steps)


@register("wrench-transform", "A wrench in another frame", "screws", {"hand": HAND})
def wrench_transform(rng, hand):
    """F_a = [Ad_{T_ba}]ᵀ F_b, wrenches ordered [m; f]."""
    T_ba = transform(_rotation(rng, hand), rng.integers(-2, 3, 3).astype(float) if hand else np.round(rng.uniform(-1, 1, 3), 1))
    F_b = rng.integers(-3, 4, 6).astype(float) if hand else np.round(rng.uniform(-3, 3, 6), 1) + 0.0
    if np.abs(F_b[3:]).sum() == 0 or np.abs(T_ba[:3, 3]).sum() == 0:
        raise IllPosed("no force or no offset: the moment term would vanish")
    Ad = ref.adjoint(T_ba)
    F_a = Ad.T @ F_b
    statement = (f"Frame {{a}} has pose $T_{{ba}} = {tex(T_ba)}$ in frame {{b}}. A wrench $\\mathcal F_b = {tex(F_b)}$ "
                 f"(moment first: $[m; f]$) acts in {{b}}. Find the same wrench expressed in {{a}}, $\\mathcal F_a$.")
    mistakes = [Mistake("transposed", column(Ad @ F_b), "Wrenches transform with the transpose of the adjoint: F_a = [Ad_{T_ba}]ᵀ F_b."),
                Mistake("inverse", column(ref.adjoint(ref.inverse_transform(T_ba)).T @ F_b)),
                Mistake("wrench-as-twist", column(ref.adjoint(ref.inverse_transform(T_ba)) @ F_b)),
                Mistake("twist-order-swapped", swap_halves(F_a), "Wrenches are ordered [m; f], moment first."),
                Mistake("sign-flipped", -column(F_a))]
    steps = [Step("The adjoint of $T_{ba}$", r"[\mathrm{Ad}_{T_{ba}}] = %s" % tex(Ad)),
             Step(r"Power is frame-invariant, so $\mathcal F_a = [\mathrm{Ad}_{T_{ba}}]^T \mathcal F_b$", r"\mathcal F_a = [\mathrm{Ad}_{T_{ba}}]^T \mathcal F_b = %s" % tex(F_a))]
    return Draft({"T_ba": T_ba, "F_b": F_b}, statement, [part("F_a", "$\\mathcal F_a = [m_a; f_a]$", Kind.VECTOR, F_a, mistakes)], steps)
