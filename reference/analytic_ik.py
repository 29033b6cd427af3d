"""Closed-form inverse kinematics: planar 2R and 3R arms, and 6R arms with a spherical wrist.

Every function returns *all* solutions as a list of joint vectors (1-D arrays),
revolute angles wrapped to (−π, π], duplicates removed. An empty list means the
target is unreachable.
"""

from __future__ import annotations

from math import atan2, cos, pi, sin, sqrt

import numpy as np

from ._checks import as_positive, as_scalar, as_transform
from .dh import DHChain, as_chain, fk_dh
from .se3 import _rot_x as _rx, _rot_z as _rz, _trans_x as _tx, _trans_z as _tz, wrap_angle

__all__ = ["ik_planar_2r", "ik_planar_3r", "ik_spherical_wrist", "wrap_angle"]

#: Tolerance on cos θ2 beyond ±1 (and on a vanishing discriminant) within which
#: a target on the workspace boundary still counts as reached, with one solution.
BOUNDARY_TOL = 1e-9


def _unique(solutions, tol=1e-9):
    out = []
    for s in solutions:
        s = wrap_angle(s)
        if not any(np.abs(wrap_angle(s - o)).max() < tol for o in out):
            out.append(s)
    return out


def ik_planar_2r(l1, l2, x, y) -> list:
    """Both branches of a planar 2R arm reaching (x, y).

    c2 = (x² + y² − l1² − l2²) / (2 l1 l2), θ2 = atan2(±√(1 − c2²), c2),
    θ1 = atan2(y, x) − atan2(l2 s2, l1 + l2 c2) (Craig, ch. 4).

    Parameters
    ----------
    l1, l2 : float, link lengths (> 0)
    x, y : float, target of the tip in the base frame

    Returns
    -------
    list of ndarray, shape (2,)
        Two solutions inside the workspace (elbow-down θ2 > 0 first), one on its
        boundary, none outside.

    Examples
    --------
    >>> [s.round(6) for s in ik_planar_2r(1, 1, 1, 1)]
    [array([0.      , 1.570796]), array([ 1.570796, -1.570796])]
    >>> ik_planar_2r(1, 1, 3, 0)
    []
    """
    l1 = as_positive("l1", l1)
    l2 = as_positive("l2", l2)
    x = as_scalar("x", x)
    y = as_scalar("y", y)
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(c2) > 1 + BOUNDARY_TOL:
        return []
    c2 = min(1.0, max(-1.0, c2))
    s2 = sqrt(max(0.0, 1 - c2 * c2))
    boundary = s2 < sqrt(BOUNDARY_TOL)
    if boundary:  # on the workspace's edge: the one solution is the arm straight (or folded), exactly
        c2, s2 = (1.0 if c2 > 0 else -1.0), 0.0
    out = []
    for sign in (1.0, -1.0):
        t2 = atan2(sign * s2, c2)
        t1 = atan2(y, x) - atan2(l2 * sin(t2), l1 + l2 * cos(t2))
        out.append(np.array([t1, t2]))
    if boundary:
        out = out[:1]
    return _unique(out)


def ik_planar_3r(l1, l2, l3, x, y, phi) -> list:
    """All solutions of a planar 3R arm reaching the tool pose (x, y, φ).

    The wrist point (x − l3 cos φ, y − l3 sin φ) is solved as a 2R problem,
    then θ3 = φ − θ1 − θ2.

    Parameters
    ----------
    l1, l2, l3 : float, link lengths (> 0)
    x, y : float, tool position
    phi : float, tool orientation θ1 + θ2 + θ3 (radians)

    Returns
    -------
    list of ndarray, shape (3,)

    Examples
    --------
    >>> [s.round(6) for s in ik_planar_3r(1, 1, 1, 1, 2, np.pi / 2)]
    [array([0.      , 1.570796, 0.      ]), array([ 1.570796, -1.570796,  1.570796])]
    """
    l3 = as_positive("l3", l3)
    phi = as_scalar("phi", phi)
    x = as_scalar("x", x)
    y = as_scalar("y", y)
    out = []
    for t1, t2 in ik_planar_2r(l1, l2, x - l3 * cos(phi), y - l3 * sin(phi)):
        out.append(np.array([t1, t2, phi - t1 - t2]))
    return _unique(out)


def _trig_poly_roots(h, degree):
    """Roots θ ∈ (−π, π] of h, a trigonometric polynomial of at most ``degree``.

    h is sampled and fitted as c0 + Σ a_k cos kθ + b_k sin kθ; with u = tan(θ/2),
    cos kθ + i sin kθ = (1 + iu)^{2k} / (1 + u²)^k, so (1 + u²)^degree h is a
    polynomial in u of degree 2·degree. Its real roots are polished by Newton's
    method on h itself and kept only if h vanishes there; θ = π (u = ∞) is
    checked directly.
    """
    P = np.polynomial.polynomial
    m = 4 * degree + 3
    grid = np.linspace(-pi, pi, m, endpoint=False) + 0.123
    values = np.array([h(t) for t in grid])
    basis = [np.ones(m)]
    for k in range(1, degree + 1):
        basis += [np.cos(k * grid), np.sin(k * grid)]
    coef = np.linalg.lstsq(np.array(basis).T, values, rcond=None)[0]
    one_plus = np.array([1.0, 0.0, 1.0])
    numerator = coef[0] * P.polypow(one_plus, degree)
    c_k, s_k = np.array([1.0]), np.array([0.0])
    for k in range(1, degree + 1):
        c_k, s_k = (
            P.polysub(P.polymul(c_k, [1.0, 0.0, -1.0]), P.polymul(s_k, [0.0, 2.0])),
            P.polyadd(P.polymul(s_k, [1.0, 0.0, -1.0]), P.polymul(c_k, [0.0, 2.0])),
        )
        term = P.polyadd(coef[2 * k - 1] * c_k, coef[2 * k] * s_k)
        numerator = P.polyadd(numerator, P.polymul(term, P.polypow(one_plus, degree - k)))
    numerator = np.trim_zeros(numerator, "b")
    candidates = []
    if numerator.size > 1:
        for u in P.polyroots(numerator):
            if abs(u.imag) < 1e-6 * max(1.0, abs(u.real)):
                candidates.append(2.0 * atan2(u.real, 1.0))
    candidates.append(pi)
    scale = max(1.0, float(np.abs(values).max()))
    roots = []
    for t in candidates:
        t = _newton(h, t)
        if abs(h(t)) < 1e-9 * scale and not any(abs(wrap_angle(t - r)) < 1e-9 for r in roots):
            roots.append(float(wrap_angle(t)))
    return roots


def _newton(h, t, steps=8):
    for _ in range(steps):
        f = h(t)
        eps = 1e-7
        df = (h(t + eps) - h(t - eps)) / (2 * eps)
        if df == 0 or not np.isfinite(df):
            break
        dt = f / df
        if abs(dt) > 0.1:
            break
        t -= dt
        if abs(dt) < 1e-15:
            break
    return t


def _solve_sin_cos(a, b, c):
    """θ with a cos θ + b sin θ = c (0, 1 or 2 solutions)."""
    r = sqrt(a * a + b * b)
    if r < 1e-12:
        return []
    ratio = c / r
    if abs(ratio) > 1 + BOUNDARY_TOL:
        return []
    ratio = min(1.0, max(-1.0, ratio))
    base = atan2(b, a)
    delta = np.arccos(ratio)
    return [base + delta] if delta < 1e-9 else [base + delta, base - delta]


def ik_spherical_wrist(chain, T_target, *legacy) -> list:
    """All IK solutions of a 6R arm whose last three axes intersect (Pieper; PUMA-type).

    Kinematic decoupling: the wrist centre (origin of frame 4, Craig) fixes
    θ1..θ3 through Pieper's equations — r = ‖p‖² and z, which do not involve θ1,
    reduce to a quartic in tan(θ3/2) — then ^3R_6 = (^0R_3)ᵀ R gives two wrist
    solutions (θ4, θ5, θ6) per arm solution: up to 8 in all (4 arm × 2 wrist for
    the PUMA 560).

    Parameters
    ----------
    chain : DHChain
        A six-joint arm, all joints revolute.
    T_target : array-like, shape (4, 4), desired ^0T_6 (^0T_tool when the chain has a tool)

    Returns
    -------
    list of ndarray, shape (6,)
        Each reproduces T_target with fk_dh to better than 1e-9; wrist-singular
        targets (θ5 = 0) return one representative with θ4 = 0.

    Raises
    ------
    ValueError
        If the table does not describe a spherical wrist.

    Examples
    --------
    The PUMA 560 (Craig's table, metres) at a generic pose has 8 solutions:

    >>> puma = DHChain([[0, 0, 0, 0], [0, -np.pi/2, 0, 0], [0.4318, 0, 0.15005, 0],
    ...                 [0.0203, -np.pi/2, 0.4318, 0], [0, np.pi/2, 0, 0], [0, -np.pi/2, 0, 0]], "RRRRRR", "modified")
    >>> q = np.array([0.3, -0.5, 0.2, 0.4, 0.6, -0.3])
    >>> sols = ik_spherical_wrist(puma, fk_dh(puma, q))
    >>> len(sols), any(np.allclose(s, q) for s in sols)
    (8, True)
    """
    if legacy:  # the old (dh, T_target, convention) form
        legacy = ("RRRRRR", legacy[0])
    chain = as_chain("ik_spherical_wrist", chain, legacy)
    if chain.n != 6 or chain.joints != "RRRRRR":
        raise ValueError(f"chain: expected a six-joint arm with revolute joints; got joints {chain.joints!r}")
    T = as_transform("T_target", T_target)
    modified = chain.with_convention("modified")
    mod = modified.dh.copy()
    tool = np.eye(4) if modified.tool is None else np.array(modified.tool)
    # Move d6 into the tool (Rz and Tz commute), so frame 6 sits on the wrist centre.
    tool = _tz(mod[5, 2]) @ tool
    mod[5, 2] = 0.0
    if max(abs(mod[4, 0]), abs(mod[5, 0]), abs(mod[4, 2])) > 1e-12:
        raise ValueError(
            "dh: the last three axes must intersect (a spherical wrist: in Craig's form "
            f"a4 = a5 = d5 = 0); got a4 = {mod[4, 0]:g}, a5 = {mod[5, 0]:g}, d5 = {mod[4, 2]:g}"
        )
    if abs(sin(mod[4, 1])) < 1e-9 or abs(sin(mod[5, 1])) < 1e-9:
        raise ValueError("dh: the wrist axes must not be parallel (α4 and α5 must not be 0 or π)")
    T06 = T @ np.linalg.inv(tool)
    base = _rx(mod[0, 1]) @ _tx(mod[0, 0])
    # Wrist centre in the frame where joint 1 is a pure Rz: p' = Rz(θ1) g(θ2, θ3)
    p = (np.linalg.inv(base) @ np.append(T06[:3, 3], 1.0))[:3] - np.array([0, 0, mod[0, 2]])
    offs = mod[:, 3]
    a1, al1, d2 = mod[1, 0], mod[1, 1], mod[1, 2]
    a2, al2, d3 = mod[2, 0], mod[2, 1], mod[2, 2]
    a3, al3, d4 = mod[3, 0], mod[3, 1], mod[3, 2]
    P3 = np.array([a3, -sin(al3) * d4, cos(al3) * d4, 1.0])

    def f_of(t3):
        T23 = _rx(al2) @ _tx(a2) @ _rz(t3 + offs[2]) @ _tz(d3)
        return (T23 @ P3)[:3]

    r, z = float(p @ p), float(p[2])
    s1, c1 = sin(al1), cos(al1)

    def g_of(t2, f):
        return (_rx(al1) @ _tx(a1) @ _rz(t2 + offs[1]) @ _tz(d2) @ np.append(f, 1.0))[:3]

    if abs(s1) < 1e-12 and abs(sin(al2)) < 1e-12:
        raise ValueError(
            "dh: axes 1, 2 and 3 are parallel (α1 = α2 = 0), so the wrist centre does not "
            "determine θ3 by Pieper's method; use solve_ik for this arm"
        )
    if abs(a1) < 1e-12 and abs(s1) < 1e-12:
        raise ValueError("dh: joints 1 and 2 are parallel and coincident (a1 = 0, α1 = 0): the arm is degenerate")
    if abs(a1) < 1e-12:
        h = lambda t3: float(f_of(t3) @ f_of(t3)) + d2 * d2 + 2 * d2 * f_of(t3)[2] - r  # noqa: E731
    elif abs(s1) < 1e-12:
        h = lambda t3: c1 * (f_of(t3)[2] + d2) - z  # noqa: E731
    else:
        def h(t3):
            f = f_of(t3)
            k3 = float(f @ f) + a1 * a1 + d2 * d2 + 2 * d2 * f[2]
            k4 = c1 * (f[2] + d2)
            return ((r - k3) / (2 * a1)) ** 2 + ((z - k4) / s1) ** 2 - (f[0] ** 2 + f[1] ** 2)
    arm = []
    for t3 in _trig_poly_roots(h, 2):
        f = f_of(t3)
        # g1 = c2' f1 − s2' f2 + a1 ; g3 = s1 (s2' f1 + c2' f2) + c1 (f3 + d2), θ2' = θ2 + offset
        if abs(a1) >= 1e-12:
            k3 = float(f @ f) + a1 * a1 + d2 * d2 + 2 * d2 * f[2]
            cands = _solve_sin_cos(f[0], -f[1], (r - k3) / (2 * a1))
        else:
            cands = _solve_sin_cos(f[1] * s1, f[0] * s1, z - c1 * (f[2] + d2))
        for t2p in cands:
            t2 = t2p - offs[1]
            g = g_of(t2, f)
            if abs(g[2] - z) > 1e-7 * max(1.0, abs(z)) or abs(float(g @ g) - r) > 1e-7 * max(1.0, r):
                continue
            if g[0] ** 2 + g[1] ** 2 < 1e-18:
                t1p = 0.0  # shoulder singularity: wrist centre on axis 1
            else:
                t1p = atan2(p[1], p[0]) - atan2(g[1], g[0])
            arm.append((t1p - offs[0], t2, t3))
    solutions = []
    joints = "RRRRRR"
    for t1, t2, t3 in arm:
        q = np.array([t1, t2, t3, 0.0, 0.0, 0.0])
        T03 = fk_dh(DHChain(mod[:3], "RRR", "modified"), q[:3])
        W = (_rx(al3)[:3, :3]).T @ T03[:3, :3].T @ T06[:3, :3]
        for wrist in _wrist(W, mod[4, 1], mod[5, 1]):
            q = np.array([t1, t2, t3, *(np.array(wrist) - offs[3:])])
            solutions.append(q)
    good = []
    arm6 = DHChain(mod, joints, "modified")
    for q in _unique(solutions):
        Tq = fk_dh(arm6, q) @ tool
        if np.abs(Tq - T).max() < 1e-9 * max(1.0, np.abs(T[:3, 3]).max()):
            good.append(q)
    return good


def _wrist(W, al4, al5):
    """(θ4, θ5, θ6) with Rz(θ4) Rx(α4) Rz(θ5) Rx(α5) Rz(θ6) = W."""
    sa4, ca4, sa5, ca5 = sin(al4), cos(al4), sin(al5), cos(al5)
    c5 = (ca4 * ca5 - W[2, 2]) / (sa4 * sa5)
    if abs(c5) > 1 + 1e-9:
        return []
    c5 = min(1.0, max(-1.0, c5))
    out = []
    for t5 in {float(np.arccos(c5)), -float(np.arccos(c5))}:
        s5 = sin(t5)
        u1, u2 = sa5 * s5, -ca4 * sa5 * cos(t5) - sa4 * ca5
        if u1 * u1 + u2 * u2 < 1e-18:
            t4 = 0.0
        else:
            t4 = atan2(W[1, 2], W[0, 2]) - atan2(u2, u1)
        m1 = sa4 * s5
        m2 = sa4 * cos(t5) * ca5 + ca4 * sa5
        den = m1 * m1 + m2 * m2
        if den < 1e-18:
            R = _rz(t4)[:3, :3] @ _rx(al4)[:3, :3] @ _rz(t5)[:3, :3] @ _rx(al5)[:3, :3]
            R6 = R.T @ W
            t6 = atan2(R6[1, 0], R6[0, 0])
        else:
            c6 = (m1 * W[2, 0] + m2 * W[2, 1]) / den
            s6 = (m2 * W[2, 0] - m1 * W[2, 1]) / den
            t6 = atan2(s6, c6)
        if abs(s5) < 1e-12:
            # Wrist singular: θ4 and θ6 turn about one line; keep θ4 = 0.
            R = _rx(al4)[:3, :3] @ _rz(t5)[:3, :3] @ _rx(al5)[:3, :3]
            R6 = R.T @ W
            t4, t6 = 0.0, atan2(R6[1, 0], R6[0, 0])
        out.append((t4, t5, t6))
    return out
