"""Worked steps of the closed-form solutions: the matrix logarithm, planar 2R and 3R IK, the spherical wrist.

Each step holds the intermediate value a TA compares with a student's work (``Step.value``),
computed here by the textbook formula, apart from the solver that made the key; the tests
check every value against the reference solver.
"""

from __future__ import annotations

import numpy as np

from ..reference import fk_dh, frames_dh, skew, wrap_angle
from ..reference.analytic_ik import BOUNDARY_TOL
from .model import Step
from .text import num, tex

__all__ = ["matrix_log_steps", "planar_2r_steps", "planar_3r_steps", "spherical_wrist_steps", "vee"]


def vee(W) -> np.ndarray:
    """ω from a skew-symmetric [ω] (3, 3)."""
    W = np.asarray(W, dtype=float)
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def matrix_log_steps(T, S) -> list:
    """Steps of (S, θ) = log T: the trace, which branch applies (θ = 0, θ = π or 0 < θ < π), ω̂, G⁻¹(θ), v.

    Parameters
    ----------
    T : array-like, shape (4, 4)
        The transform, as given.
    S : array-like, shape (6,)
        The key's screw axis [ω; v] (fixes the sign of ω̂ at θ = π, where both signs are right).

    Returns
    -------
    list of Step; values: θ, ω̂, G⁻¹(θ), v and S (or θ, v and S for a pure translation).

    Examples
    --------
    >>> T = np.eye(4); T[:3, 3] = [0, 3, 4]
    >>> [s.title for s in matrix_log_steps(T, [0, 0, 0, 0, 0.6, 0.8])]
    ['$R = I$: the $\\\\theta = 0$ branch, a pure translation', 'Screw axis']
    """
    T = np.asarray(T, dtype=float)
    S = np.asarray(S, dtype=float).ravel()
    R, p = T[:3, :3], T[:3, 3]
    if np.abs(R - np.eye(3)).max() < 1e-9:
        theta = float(np.linalg.norm(p))
        return [Step("$R = I$: the $\\theta = 0$ branch, a pure translation",
                     r"\omega = 0,\ \theta = \|p\| = %s,\ v = p / \|p\| = %s" % (num(theta), tex(p / theta)), theta),
                Step("Screw axis", r"S = \begin{bmatrix} 0 \\ v \end{bmatrix} = %s" % tex(S), S)]
    c = (np.trace(R) - 1) / 2
    theta = float(np.arccos(np.clip(c, -1.0, 1.0)))
    steps = [Step("Rotation angle from the trace",
                  r"\cos\theta = \frac{\operatorname{tr} R - 1}{2} = %s,\ \theta = \arccos(%s) = %s" % (num(c), num(c), num(theta)), theta)]
    if c < -1 + 1e-9:  # θ = π: sin θ = 0, so ω̂ comes from R = I + 2[ω̂]²
        k = int(np.argmax(np.diag(R)))
        w = (R[:, k] + np.eye(3)[k]) / np.sqrt(2 * (1 + R[k, k]))
        if w @ S[:3] < 0:
            w = -w
        col = "123"[k]
        steps.append(Step(r"$\operatorname{tr} R = -1$: the $\theta = \pi$ branch, where $\sin\theta = 0$; $\hat\omega$ from $R = I + 2[\hat\omega]^2$",
                          r"\hat\omega = \pm\frac{1}{\sqrt{2(1 + r_{%s%s})}}\left(r_{\cdot %s} + e_{%s}\right) = %s"
                          % (col, col, col, col, tex(w)), w))
    else:
        w = vee((R - R.T) / (2 * np.sin(theta)))
        steps.append(Step(r"$R \ne I$ and $\operatorname{tr} R \ne -1$: the general branch, $0 < \theta < \pi$",
                          r"[\hat\omega] = \frac{R - R^T}{2\sin\theta},\ \hat\omega = %s" % tex(w), w))
    W = skew(w)
    G_inv = np.eye(3) / theta - W / 2 + (1 / theta - 1 / (2 * np.tan(theta / 2))) * (W @ W)
    v = G_inv @ p
    steps += [Step("The inverse of G(θ)",
                   r"G^{-1}(\theta) = \frac{1}{\theta} I - \frac{1}{2}[\hat\omega] + \left(\frac{1}{\theta} - \frac{1}{2}\cot\frac{\theta}{2}\right)[\hat\omega]^2 = %s"
                   % tex(G_inv), G_inv),
              Step("The linear part", r"v = G^{-1}(\theta)\,p = %s" % tex(v), v),
              Step("Screw axis", r"S = \begin{bmatrix} \hat\omega \\ v \end{bmatrix} = %s" % tex(S), S)]
    return steps


def _elbows(l1, l2, x, y):
    """(c2, [θ2 ...]) of a 2R arm reaching (x, y): the law of cosines and the elbow angles (up first)."""
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    if abs(c2) > 1 + BOUNDARY_TOL:  # the reference's boundary rule, so the steps list the key's branches
        return c2, []
    a = float(np.arccos(np.clip(c2, -1.0, 1.0)))
    return c2, [a] if np.sqrt(max(0.0, 1 - min(1.0, c2 * c2))) < np.sqrt(BOUNDARY_TOL) else [a, -a]


def _two_r(l1, l2, x, y, wrist=False) -> tuple:
    """Steps and branches (θ1, θ2) of a 2R arm (or the 2R part of a 3R arm, to its wrist point)."""
    point, X, Y = ("(x_w, y_w)", "x_w", "y_w") if wrist else ("(x, y)", "x", "y")
    c2, elbows = _elbows(l1, l2, x, y)
    steps = [Step("Law of cosines", r"c_2 = \frac{%s^2 + %s^2 - l_1^2 - l_2^2}{2 l_1 l_2} = %s" % (X, Y, num(c2)), c2)]
    if not elbows:
        steps.append(Step(f"$|c_2| > 1$: ${point}$ is out of reach, no solution", r"|c_2| = %s > 1" % num(abs(c2)), abs(c2)))
        return steps, []
    if len(elbows) == 1:
        steps.append(Step("$|c_2| = 1$: on the workspace boundary, one solution (stretched or folded)",
                          r"\theta_2 = \arccos(%s) = %s" % (num(c2), num(elbows[0])), np.array(elbows)))
    else:
        steps.append(Step("Elbow angle: two branches (elbow up and elbow down)",
                          r"\theta_2 = \pm\arccos(c_2) = \pm %s" % num(elbows[0]), np.array(elbows)))
    branches = []
    for k, t2 in enumerate(elbows, 1):
        t1 = float(wrap_angle(np.arctan2(y, x) - np.arctan2(l2 * np.sin(t2), l1 + l2 * np.cos(t2))))
        steps.append(Step(f"Branch {k}: shoulder angle for θ2 = {num(t2)}",
                          r"\theta_1 = \operatorname{atan2}(%s, %s) - \operatorname{atan2}(l_2 \sin\theta_2,\ l_1 + l_2\cos\theta_2) = %s"
                          % (Y, X, num(t1)), t1))
        branches.append((t1, float(t2)))
    return steps, branches


def planar_2r_steps(l1, l2, x, y) -> list:
    """Steps of a planar 2R arm's IK: c2 by the law of cosines, θ2 = ±arccos c2, θ1 per branch, each branch.

    Examples
    --------
    >>> [s.title for s in planar_2r_steps(1, 1, 1, 1)][:2]
    ['Law of cosines', 'Elbow angle: two branches (elbow up and elbow down)']
    """
    steps, branches = _two_r(float(l1), float(l2), float(x), float(y))
    for k, (t1, t2) in enumerate(branches, 1):
        q = np.array([t1, t2])
        steps.append(Step(f"Branch {k}", r"(\theta_1, \theta_2) = (%s, %s)" % (num(t1), num(t2)), q))
    return steps


def planar_3r_steps(l, x, y, phi) -> list:
    """Steps of a planar 3R arm's IK: the wrist point, the 2R steps to it, then θ3 = φ − θ1 − θ2 per branch.

    Examples
    --------
    >>> [s.title for s in planar_3r_steps([1, 1, 0.5], 1.5, 1, 0)][0]
    'Wrist point: back from the tool along φ by l3'
    """
    l1, l2, l3 = (float(v) for v in l)
    xw, yw = x - l3 * np.cos(phi), y - l3 * np.sin(phi)
    steps = [Step("Wrist point: back from the tool along φ by l3",
                  r"(x_w, y_w) = (x - l_3\cos\phi,\ y - l_3\sin\phi) = (%s, %s)" % (num(xw), num(yw)), np.array([xw, yw]))]
    more, branches = _two_r(l1, l2, xw, yw, wrist=True)
    steps += more
    for k, (t1, t2) in enumerate(branches, 1):
        t3 = float(wrap_angle(phi - t1 - t2))
        steps.append(Step(f"Branch {k}: the tool angle", r"\theta_3 = \phi - \theta_1 - \theta_2 = %s,\quad "
                          r"(\theta_1, \theta_2, \theta_3) = (%s, %s, %s)" % (num(t3), num(t1), num(t2), num(t3)), np.array([t1, t2, t3])))
    return steps


def _axes(chain, q):
    """(points, directions) of the joint axes 1..n in {0} at q."""
    frames = frames_dh(chain, q)
    idx = range(chain.n) if chain.convention == "standard" else range(1, chain.n + 1)  # standard: joint i turns about z_{i-1}
    return [frames[i][:3, 3] for i in idx], [frames[i][:3, 2] for i in idx]


def _meeting_point(points, directions):
    """The point nearest (least squares) to lines through ``points`` along unit ``directions``."""
    A = sum(np.eye(3) - np.outer(d, d) for d in directions)
    b = sum((np.eye(3) - np.outer(d, d)) @ p for p, d in zip(points, directions))
    return np.linalg.solve(A, b)


def _distinct(values, tol=1e-6):
    out = []
    for v in values:
        if all(abs(float(wrap_angle(v - o))) > tol for o in out):
            out.append(float(v))
    return out


def reach_bound(chain) -> float:
    """An upper bound on the distance of a DH arm's last frame (or tool) from the base: each link moves it by at most
    |a| + |d|.

    Examples
    --------
    >>> from kinegrade.reference import DHChain
    >>> reach_bound(DHChain([[1, 0, 0.5, 0], [2, 0, 0, 0]], "RR", "standard"))
    3.5
    """
    bound = float(np.abs(chain.dh[:, 0]).sum() + np.abs(chain.dh[:, 2]).sum())
    return bound + (float(np.linalg.norm(chain.tool[:3, 3])) if chain.tool is not None else 0.0)


def spherical_wrist_steps(chain, T, solutions) -> list:
    """Steps of kinematic decoupling: wrist centre, θ1, θ3, θ2, ³R_6 per arm solution, two wrists each, the count.

    Parameters
    ----------
    chain : DHChain
        A 6R arm whose last three axes meet (a spherical wrist).
    T : array-like, shape (4, 4)
        The target pose (of frame 6, or of the tool when the chain has one).
    solutions : sequence of joint vectors, shape (6,)
        The key's solutions (the steps derive their intermediate values, and group them).

    Returns
    -------
    list of Step; values: p_w, the θ1 values, θ3 per θ1, θ2 per (θ1, θ3), ³R_6 and the wrist pair
    per arm solution, and the count.
    """
    T = np.asarray(T, dtype=float)
    sols = [np.asarray(s, dtype=float) for s in solutions]
    q = sols[0] if sols else np.zeros(6)
    pts, dirs = _axes(chain, q)
    T_q = fk_dh(chain, q)
    p_w6 = np.linalg.solve(T_q, np.r_[_meeting_point(pts[3:], dirs[3:]), 1.0])[:3]  # the wrist centre in the last frame: constant
    p_w = (T @ np.r_[p_w6, 1.0])[:3]
    last = "t" if chain.tool is not None else "6"
    steps = [Step("Wrist centre: where axes 4, 5 and 6 meet; fixed in the last frame, so it follows from T alone",
                  r"p_w = R\,{}^{%s}p_w + p,\ {}^{%s}p_w = %s,\ p_w = %s" % (last, last, tex(p_w6), tex(p_w)), p_w)]
    if not sols:
        far = float(np.linalg.norm(T[:3, 3]))
        bound = reach_bound(chain)
        tool = r" (plus the tool's offset)" if chain.tool is not None else ""
        steps.append(Step(f"Out of reach: the target is {num(far)} from the base, but no link moves the last frame more than "
                          r"$|a_i| + |d_i|$, so the arm reaches at most $\sum (|a_i| + |d_i|)%s = %s$: no $\theta_1, \theta_2, \theta_3$ "
                          "place the wrist centre" % (tool, num(bound)), r"%s > %s" % (num(far), num(bound)), far))
        steps.append(Step("Why 0 solutions: the pose is out of reach", r"\#\text{solutions} = 0", 0.0))
        return steps
    theta1 = _distinct([s[0] for s in sols])
    steps.append(Step("Shoulder: θ1 turns the arm's plane onto the wrist centre (front and back: %d values)" % len(theta1),
                      r"\theta_1 \in \{%s\}" % ", ".join(num(t) for t in theta1), np.array(theta1)))
    arms = []
    for t1 in theta1:
        group = [s for s in sols if abs(float(wrap_angle(s[0] - t1))) < 1e-6]
        theta3 = _distinct([s[2] for s in group])
        steps.append(Step(f"Elbow: θ3 for θ1 = {num(t1)}, from the distance of the wrist centre to the shoulder (up and down)",
                          r"\theta_3 \in \{%s\}" % ", ".join(num(t) for t in theta3), np.array(theta3)))
        for t3 in theta3:
            sub = [s for s in group if abs(float(wrap_angle(s[2] - t3))) < 1e-6]
            t2 = float(sub[0][1])
            steps.append(Step(f"θ2 for (θ1, θ3) = ({num(t1)}, {num(t3)}): the wrist centre's height and reach",
                              r"\theta_2 = %s" % num(t2), t2))
            arms.append(((t1, t2, t3), sub))
    for (t1, t2, t3), sub in arms:
        q = np.array([t1, t2, t3, 0.0, 0.0, 0.0])
        R_03 = frames_dh(chain, q)[3][:3, :3]
        R_06 = frames_dh(chain, sub[0])[6][:3, :3]
        R_36 = R_03.T @ R_06
        wrists = np.array([s[3:] for s in sub]).T
        steps.append(Step(f"Wrist for (θ1, θ2, θ3) = ({num(t1)}, {num(t2)}, {num(t3)}): "
                          r"${}^3R_6 = ({}^0R_3)^T\,{}^0R_6$, then two wrist solutions ($\pm\theta_5$, with $\theta_4$ and $\theta_6$ moved by $\pi$)",
                          r"{}^3R_6 = %s,\quad (\theta_4, \theta_5, \theta_6) \text{ columns: } %s" % (tex(R_36), tex(wrists)), R_36))
    count = len(sols)
    why = (f"{len(theta1)} shoulder × 2 elbow × 2 wrist = {count}" if count == 8
           else f"{len(arms)} arm solutions reach the wrist centre, each with {count // max(1, len(arms))} wrist solutions: {count}")
    steps.append(Step(f"Why {count} solutions: {why}", r"\#\text{solutions} = %d" % count, float(count)))
    return steps
