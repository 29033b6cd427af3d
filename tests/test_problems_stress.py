"""Every problem type and option set over many seeds: no error, well-posed, fair, and each answer
re-derived independently.

Each check starts from the given data, what the student receives, and never calls the
generator's own computation: modern_robotics for PoE quantities, elementary rotation and
translation matrices for DH, finite differences for Jacobians and velocities, closed forms
from the lectures, brute force, many-start numerical IK (modern_robotics' IKinSpace) for
solution sets. Beside the answers, every variant is checked for fairness: independent screw
axes where dependence is not the point, a well-conditioned Newton–Raphson start, complete
solution sets, one part layout per type and option set, given data that is exactly what the
statement prints, and keys that reproduce exact data exactly.

Default options run over ``KINEGRADE_STRESS_SEEDS`` seeds (40), every other option set over
``KINEGRADE_STRESS_OPTION_SEEDS`` (a fifth of them, at least 12); ``.ci/run`` sets 500, so defaults
get 500 there and every other set 100. Set both to 1000 for the full fairness run.
"""

import json

import modern_robotics as mr
import numpy as np
import pytest

from kinegrade import problems
from kinegrade.problems.registry import Draft, check_draft as assert_well_posed
from figure_routes import assert_figure_gives_nothing_away
from helpers import dh_fk, option_sets

N_SEEDS = int(__import__("os").environ.get("KINEGRADE_STRESS_SEEDS", "40"))
#: Seeds for every option set other than the defaults (a fifth of N_SEEDS, at least 12, unless set).
N_OPTION_SEEDS = int(__import__("os").environ.get("KINEGRADE_STRESS_OPTION_SEEDS", max(12, N_SEEDS // 5)))


def fd_geometric(f, q, h=1e-6):
    """[v; ω] of the frame f(q) by central differences."""
    q = np.asarray(q, float)
    T = f(q)
    cols = []
    for i in range(len(q)):
        d = np.zeros(len(q))
        d[i] = h
        Tp, Tm = f(q + d), f(q - d)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = ((Tp[:3, :3] - Tm[:3, :3]) / (2 * h)) @ T[:3, :3].T
        cols.append(np.r_[v, W[2, 1], W[0, 2], W[1, 0]])
    return np.array(cols).T


def close(a, b, tol=1e-6):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and np.abs(a - b).max() <= tol * max(1.0, np.abs(b).max())


def ans(inst, name):
    return inst.part(name).answer


def robot_poe(p):
    """S and M from the given data (a screw list, or joint geometry)."""
    M = np.array(p["M"])
    if "S" in p:
        return np.array(p["S"]), M
    cols = []
    for k, s, q in zip(p["joints"], np.array(p["s_hat"]), np.array(p["q"])):
        cols.append(np.r_[s, -np.cross(s, q)] if k == "R" else np.r_[0, 0, 0, s])
    return np.array(cols).T, M


def check_screw_axis(i, p):
    s = np.array(p["s_hat"])
    expect = np.r_[0, 0, 0, s] if "q" not in p else np.r_[s, -np.cross(s, np.array(p["q"])) + p["h"] * s]
    assert close(ans(i, "S").ravel(), expect)


def check_twist_matrix(i, p):
    assert close(ans(i, "V_mat"), mr.VecTose3(np.array(p["V"])))
    assert close(ans(i, "V_prime").ravel(), mr.se3ToVec(np.array(p["V_prime_mat"])))


def check_screw_motion(i, p):
    E = mr.MatrixExp6(mr.VecTose3(np.array(p["S"])) * p["theta"])
    T0 = np.array(p["T0"])
    assert close(ans(i, "T_space"), E @ T0) and close(ans(i, "T_body"), T0 @ E)


def check_matrix_log(i, p):
    S, t = ans(i, "S").ravel(), ans(i, "theta")[0, 0]
    exact = i.options["hand"]  # exact data: the key reproduces the printed T exactly (no rounding residue)
    assert close(mr.MatrixExp6(mr.VecTose3(S * t)), np.array(p["T"]), 1e-9 if exact else 2e-4)
    assert t <= np.pi or i.options["case"] == "translation"
    # A student's route on the printed numbers: MR's MatrixLog6 of T as printed earns full marks (issue 26).
    V = mr.se3ToVec(mr.MatrixLog6(np.array(p["T"])))
    norm = np.linalg.norm(V[:3]) or np.linalg.norm(V[3:])
    assert_full_marks(i, {"S": (V / norm).reshape(-1, 1), "theta": [[norm]]})


def assert_full_marks(inst, answers):
    """What a student computes from the statement's own numbers scores 1 on each part named."""
    from kinegrade.grader import grade

    for name, value in answers.items():
        g = grade(inst.part(name), np.asarray(value, float))
        assert g.score == 1, f"{name}: the student's route on the printed data scores {g.score} ({g.feedback})"


def check_adjoint_twist(i, p):
    T = np.array(p["T_sb"])
    assert close(ans(i, "V_s").ravel(), mr.Adjoint(T) @ np.array(p["V_b"]))
    assert close(ans(i, "V_b_prime").ravel(), mr.Adjoint(mr.TransInv(T)) @ np.array(p["V_s_prime"]))


def check_wrench_transform(i, p):
    assert close(ans(i, "F_a").ravel(), mr.Adjoint(np.array(p["T_ba"])).T @ np.array(p["F_b"]))


def check_poe_home(i, p):
    M = ans(i, "M")
    assert close(M, i.figure.robot.M) and close(M[:3, :3].T @ M[:3, :3], np.eye(3))
    assert close(M[:3, 3], np.array(p["p"]))
    assert set(np.abs(M[:3, :3]).ravel()) <= {0.0, 1.0}


def independent_axes(S, inst=None):
    """Fairness: no two screw axes dependent (the Jacobian would repeat a column at every pose), for
    random robots (the lecture's named robots are as the decks draw them)."""
    if inst is not None and inst.options.get("robot") not in ("random", "general"):
        return
    S = np.asarray(S, float)
    assert np.linalg.matrix_rank(S, tol=1e-9) == min(S.shape[1], 6), "dependent screw axes"
    assert not coaxial(S), f"joints {coaxial(S)[0]} share an axis"


def coaxial(S):
    """Pairs of joints (1-based) whose screws are parallel (written here apart from the generator's rule)."""
    S = np.asarray(S, float)
    out = []
    for a in range(S.shape[1]):
        for b in range(a + 1, S.shape[1]):
            u, v = S[:, a] / np.linalg.norm(S[:, a]), S[:, b] / np.linalg.norm(S[:, b])
            if min(np.abs(u - v).max(), np.abs(u + v).max()) < 1e-9:
                out.append((a + 1, b + 1))
    return out


def dh_independent(i, p):
    """Fairness for random DH tables: no joints on one line and a full-rank Jacobian at generic joint values,
    by finite differences of the table's own forward kinematics."""
    if i.options.get("robot") != "random":
        return
    rng = np.random.default_rng(7)
    f = literal_fk(i, p) if i.type in ("dh-fk", "dh-jacobian", "dh-to-poe") else (lambda q: dh_tool_fk(p, q))
    J = fd_geometric(f, rng.uniform(-np.pi, np.pi, len(p["joints"])))
    assert np.linalg.matrix_rank(J, tol=1e-5) == min(J.shape[1], 6), "joints dependent at every pose"
    w = np.vstack([J[3:], J[:3]])  # as twists [ω; v] of the tool point: coaxial revolute joints give equal columns
    assert not coaxial(w), f"DH joints {coaxial(w)[0]} on one line"


def full_rank_at(S, theta, inst=None):
    if inst is not None and inst.options.get("robot") not in ("random", "general"):
        return
    J = mr.JacobianSpace(np.asarray(S, float), np.asarray(theta, float))
    assert np.linalg.matrix_rank(J, tol=1e-6) == min(J.shape[1], 6), "a singular Jacobian at the asked pose"


def check_poe_screws(i, p):
    S, M = robot_poe(p)
    independent_axes(S, i)
    assert close(ans(i, "S"), S)
    assert close(ans(i, "B"), mr.Adjoint(mr.TransInv(M)) @ S)
    q = np.linspace(-1, 1, S.shape[1])
    assert close(mr.FKinBody(M, ans(i, "B"), q), mr.FKinSpace(M, S, q))


def check_poe_fk(i, p):
    th = np.array(p["theta"])
    independent_axes(p["S"] if "S" in p else p["B"], i)
    if "B" in p:
        assert close(ans(i, "T_sb"), mr.FKinBody(np.array(p["M"]), np.array(p["B"]), th))
    else:
        S, M = robot_poe(p)
        assert close(ans(i, "T_sb"), mr.FKinSpace(M, S, th))


def check_jacobian_space(i, p):
    S, M = robot_poe(p)
    independent_axes(S, i)
    full_rank_at(S, p["theta"], i)
    assert close(ans(i, "J_s"), mr.JacobianSpace(S, np.array(p["theta"])))


def check_jacobian_body(i, p):
    S, M = robot_poe(p)
    independent_axes(S, i)
    full_rank_at(S, p["theta"], i)
    B = mr.Adjoint(mr.TransInv(M)) @ S
    assert close(ans(i, "J_b"), mr.JacobianBody(B, np.array(p["theta"])))


def check_twist_from_rates(i, p):
    S, M = robot_poe(p)
    independent_axes(S, i)
    full_rank_at(S, p["theta"], i)
    th, td = np.array(p["theta"]), np.array(p["theta_dot"])
    B = mr.Adjoint(mr.TransInv(M)) @ S
    assert close(ans(i, "V_s").ravel(), mr.JacobianSpace(S, th) @ td)
    assert close(ans(i, "V_b").ravel(), mr.JacobianBody(B, th) @ td)


def check_dh_link_transform(i, p):
    a, al, d, th = p["dh_row"]
    assert close(ans(i, "T"), dh_fk([[a, al, d, th]], [0], "R", p["convention"]))


def _dh(p):
    """(dh, joints, convention) from the given table, or from the link lengths of a planar arm."""
    if "dh" in p:
        return p["dh"], p["joints"], p["convention"]
    lengths = p["link_lengths"]
    return [[l, 0, 0, 0] for l in lengths], "R" * len(lengths), "standard"


def _tool(p):
    return np.array(p["tool"]) if "tool" in p else np.eye(4)


def dh_tool_fk(p, q):
    dh, jt, conv = _dh(p)
    return dh_fk(dh, q, jt, conv) @ _tool(p)


def _q(p):
    return p["q"] if "q" in p else p["theta"]


def _convention_honoured(i, p):
    """The table shown is in the convention asked, and describes the same arm as the robot's own table."""
    asked = i.options["convention"]
    if asked != "auto":
        assert p["convention"] == asked
    if i.options["robot"] != "random" and asked != "auto":
        native = problems.generate(i.type, 0, **(dict(i.options) | {"convention": "auto"})).given
        q = np.linspace(-1.1, 0.8, len(p["joints"]))
        assert close(dh_tool_fk(p, q), dh_tool_fk(native, q))


def literal_fk(i, p):
    """FK of the frame the statement itself names, read from its words (issue 26): the tool frame {t} when it
    asks for ⁰T_t (or the velocity of its origin) and prints ⁿT_t, else frame n, with no tool at all."""
    import re

    n = len(p["joints"])
    asked = re.search(r"\{\}\^0T_\{(\w+)\}|origin of (the tool frame|frame \d+)", i.statement)
    assert asked, "the statement names no frame"
    tool = (asked.group(1) or asked.group(2)) in ("t", "the tool frame")
    if tool:
        assert "tool" in p and ("{}^{%d}T_{t} = " % n) in i.statement, "asks for the tool frame without defining it"
    else:
        assert (asked.group(1) or asked.group(2)) in (str(n), f"frame {n}") and "tool" not in p and "T_{t}" not in i.statement
    dh, jt, conv = _dh(p)
    return lambda q: dh_fk(dh, q, jt, conv) @ (np.array(p["tool"]) if tool else np.eye(4))


def check_dh_fk(i, p):
    _convention_honoured(i, p)
    dh_independent(i, p)
    assert close(ans(i, "T_0n"), literal_fk(i, p)(_q(p)))
    assert close(i.steps[-1].value, ans(i, "T_0n"))  # the worked steps end on the key


def check_dh_jacobian(i, p):
    _convention_honoured(i, p)
    dh_independent(i, p)
    J = fd_geometric(literal_fk(i, p), _q(p))
    assert np.abs(ans(i, "J") - J).max() < 1e-6


def check_dh_to_poe(i, p):
    _convention_honoured(i, p)
    dh_independent(i, p)
    dh, jt, conv = _dh(p)
    S, M = ans(i, "S"), ans(i, "M")
    assert close(M, literal_fk(i, p)(np.zeros(len(jt))))
    q = np.linspace(-1.2, 0.9, len(jt))
    assert close(mr.FKinSpace(M, S, q), dh_tool_fk(p, q))


def _planar_J(p, rows):
    dh, jt, conv = _dh(p)
    return fd_geometric(lambda q: dh_fk(dh, q, jt, conv), _q(p))[rows]


def check_joint_rates(i, p):
    A = _planar_J(p, p["rows"])
    td = ans(i, "theta_dot").ravel()
    assert np.abs(A @ td - np.array(p["V"])).max() < 1e-6
    if A.shape[0] < A.shape[1]:  # minimum norm: orthogonal to the null space
        null = np.linalg.svd(A)[2][A.shape[0]:]
        assert np.abs(null @ td).max() < 1e-6


def check_max_tip_speed(i, p):
    J = _planar_J(p, [0, 1])
    d, lim = np.array(p["direction"]), p["limit"]
    corners = [np.array(c) * lim for c in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
    if i.options["mode"] == "component":
        assert abs(ans(i, "v_max")[0, 0] - max(d @ J @ c for c in corners)) < 1e-6
    else:
        v = ans(i, "v_max")[0, 0]
        assert 0 <= v <= max(d @ J @ c for c in corners) + 1e-6
        td = np.linalg.solve(J, v * d)  # the 2×2 case: θ̇ is determined, and one limit is active
        assert np.abs(td).max() == pytest.approx(lim, rel=1e-6)


def check_singularities(i, p):
    dh, jt, conv = _dh(p)
    J = fd_geometric(lambda q: dh_fk(dh, q, jt, conv), _q(p))
    if len(jt) == 2:
        J = J[:2]
        assert abs(ans(i, "det")[0, 0] - np.linalg.det(J)) < 1e-6
    smin = np.linalg.svd(J, compute_uv=False)[-1]
    yes = next(c.number for c in i.part("singular").choices if c.text == "yes")
    assert (ans(i, "singular")[0, 0] == yes) == (smin < 1e-5)
    why = i.part("why")
    assert (why.answer[0, 0] == why.choices[0].number) == (smin >= 1e-5)  # "not singular" is the first reason


def check_manipulability(i, p):
    rows = [0, 1] if len(p["link_lengths"]) == 2 else [0, 1, 5]
    J = _planar_J(p, rows)
    assert abs(ans(i, "w")[0, 0] - np.sqrt(abs(np.linalg.det(J @ J.T)))) < 1e-6
    assert close(ans(i, "axes").ravel(), np.sqrt(np.sort(np.linalg.eigvalsh(J @ J.T))[::-1]), 1e-5)


def check_static_torques(i, p):
    tau = ans(i, "tau").ravel()
    if "link_lengths" in p:
        F = np.array(p["F_tip"])
        l1, l2 = p["link_lengths"]
        s2, c2 = np.sin(p["theta"][1]), np.cos(p["theta"][1])
        assert close(tau, [l1 * s2 * F[0] + (l2 + l1 * c2) * F[1], l2 * F[1]])  # Craig's closed form
    else:
        S, M = robot_poe(p)
        independent_axes(S, i)
        assert close(tau, mr.JacobianSpace(S, np.array(p["theta"])).T @ np.array(p["F_s"]))


def check_velocity_propagation(i, p):
    dh, jt, conv = _dh(p)
    tool = np.array(p["tool"])

    def tip(q):
        return dh_fk(dh, q, jt, conv) @ tool

    J = fd_geometric(tip, p["theta"])
    v0 = J[:3] @ np.array(p["theta_dot"])
    assert np.abs(ans(i, "v_base").ravel() - v0).max() < 1e-6
    assert np.abs(ans(i, "v_tip").ravel() - tip(np.array(p["theta"]))[:3, :3].T @ v0).max() < 1e-6


def _pose_ok(S, M, q, T, position_only=False, tol=1e-9):
    Tq = mr.FKinSpace(M, S, q)
    pos = np.linalg.norm(Tq[:3, 3] - T[:3, 3]) < tol
    return pos if position_only else pos and np.abs(Tq[:3, :3] - T[:3, :3]).max() < tol


def check_ik_numerical(i, p):
    S, M = robot_poe(p)
    B = mr.Adjoint(mr.TransInv(M)) @ S
    T = np.array(p["T_sd"])
    U, _, Vt = np.linalg.svd(T[:3, :3])  # the key is computed from the nearest exact transform to what is shown
    T[:3, :3] = U @ Vt
    th0 = np.array(p["theta0"])
    frame = i.options["frame"]
    theta = ans(i, "theta").ravel()
    Tq = mr.FKinSpace(M, S, theta)
    independent_axes(S, i)
    # Exact data (hand robots: quarter turns): the key reaches the printed pose exactly; else within the rounding.
    assert np.abs(Tq - np.array(p["T_sd"])).max() < (1e-9 if i.options["robot"] == "random" else 5e-3)
    J0 = mr.JacobianBody(B, th0) if frame == "body" else mr.JacobianSpace(S, th0)
    sv = np.linalg.svd(J0, compute_uv=False)
    assert sv[min(len(th0), 6) - 1] / sv[0] >= 0.01, "Newton-Raphson starts at a (near-)singular Jacobian"
    assert np.abs(ans(i, "theta1").ravel() - th0).max() <= 1.0, "the first step is huge"
    T_printed = np.array(p["T_sd"])
    mr_theta, ok = (mr.IKinBody(B, M, T_printed, th0, 1e-3, 1e-3) if frame == "body"
                    else mr.IKinSpace(S, M, T_printed, th0, 1e-3, 1e-3))
    polished = i.steps[-1].title.startswith("Polished")
    # the key: where IKin converges on the printed T (exact data: polished to the exact root)
    assert ok and np.abs(mr_theta - theta).max() < (1e-2 if polished else 1e-6)
    J = mr.JacobianBody(B, th0) if frame == "body" else mr.JacobianSpace(S, th0)
    Vb = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(mr.FKinSpace(M, S, th0)) @ np.array(p["T_sd"])))  # as printed
    V = Vb if frame == "body" else mr.Adjoint(mr.FKinSpace(M, S, th0)) @ Vb
    assert np.abs(ans(i, "theta1").ravel() - (th0 + np.linalg.pinv(J) @ V)).max() < 1e-4  # MR and we log a rounded T alike to 1e-5
    # The student's route (issue 26): MR's own loop on T_sd as printed takes as many iterations as the steps show,
    # and what it gives scores full marks; the steps end on the graded value, or say it was polished and show it.
    th, k = th0.copy(), 0
    while True:
        T_sb = mr.FKinBody(M, B, th)
        Vb = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(T_sb) @ T_printed))
        Vk = Vb if frame == "body" else mr.Adjoint(T_sb) @ Vb
        if (np.linalg.norm(Vk[:3]) <= 1e-3 and np.linalg.norm(Vk[3:]) <= 1e-3) or k == 20:
            break
        Jk = mr.JacobianBody(B, th) if frame == "body" else mr.JacobianSpace(S, th)
        th, k = th + np.linalg.pinv(Jk) @ Vk, k + 1
    result = next(s for s in i.steps if s.title.startswith("Result: converged after"))
    assert result.title == f"Result: converged after {k} iterations", (result.title, k)
    assert_full_marks(i, {"theta": th.reshape(-1, 1)})
    if polished:
        assert close(i.steps[-1].value, theta) and np.abs(result.value - theta).max() < 1e-2
    else:
        assert result is i.steps[-1] and close(result.value, theta)


def _wrapped_gap(a, b):
    d = np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)
    return float(d.max())


#: The many-start search (slow: modern_robotics is pure Python) runs on every SEARCH_EVERY-th seed; the
#: generator itself checks every served key against its own many-start search.
SEARCH_EVERY = 20


def many_start_solutions(S, M, T, rng, starts=24):
    """Solutions found by modern_robotics' IKinSpace from random starts, polished (no knowledge of branches)."""
    found = []
    for _ in range(starts):
        th, ok = mr.IKinSpace(S, M, T, rng.uniform(-np.pi, np.pi, S.shape[1]), 1e-10, 1e-10)
        if ok and _pose_ok(S, M, th, T, tol=1e-7):
            found.append(th)
    return found


def _check_sets(i, position_only=False, search=False):
    """The set (present in every variant: one layout) lists every solution once; an empty one when there is none."""
    assert [p.name for p in i.parts] == ["count", "solutions"]
    chk = i.part("solutions").check
    S, M, T = chk.S, chk.M, chk.T_target
    sols = ans(i, "solutions")
    assert sols.shape == (S.shape[1], i.part("count").answer[0, 0])
    if sols.shape[1] == 0:
        if search:  # no start of the many-start search reaches the target either
            assert many_start_solutions(S, M, T, np.random.default_rng(i.seed), starts=8) == []
        return
    assert np.isfinite(sols).all() and sols.shape[1] <= 8
    for k in range(sols.shape[1]):
        assert _pose_ok(S, M, sols[:, k], T, position_only)  # exact data: reached to 1e-9
        for j in range(k):
            assert _wrapped_gap(sols[:, k], sols[:, j]) > 1e-4, "a solution listed twice"
    if search and i.seed % SEARCH_EVERY == 0:  # complete: every solution another method finds is in the key
        double = sols.shape[1] == 1  # a boundary's double root: Newton's error there is the square root of its residual
        for th in many_start_solutions(S, M, T, np.random.default_rng(i.seed)):
            assert min(_wrapped_gap(th, sols[:, k]) for k in range(sols.shape[1])) < (1e-4 if double else 1e-5), f"key misses {th}"


def check_ik_planar_2r(i, p):
    l1, l2 = p["link_lengths"]
    x, y = p["target"]
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    expected = 0 if abs(c2) > 1 + 1e-9 else (1 if abs(abs(c2) - 1) < 1e-9 else 2)
    assert ans(i, "count")[0, 0] == expected
    _check_sets(i, position_only=True)


def check_ik_planar_3r(i, p):
    _check_sets(i, search=True)
    x, y, phi = p["target"]
    assert abs(phi * 2 / np.pi - round(phi * 2 / np.pi)) < 1e-12  # a quarter turn: printed exactly in degrees


def check_ik_spherical_wrist(i, p):
    _check_sets(i, search=True)
    sols = ans(i, "solutions")
    for k in range(sols.shape[1]):  # and by elementary DH matrices, to the printed pose exactly
        assert np.abs(dh_tool_fk(p, sols[:, k]) - np.array(p["T_sd"])).max() < 1e-9
    if i.options["robot"] == "puma-560" and sols.shape[1]:
        assert sols.shape[1] == 8  # generic: 2 shoulders × 2 elbows × 2 wrists


def check_workspace_planar(i, p):
    l = np.array(p["link_lengths"])
    # The tip's distance from the base does not depend on θ1: brute force over θ2 (and θ3), 1° steps;
    # θ2 = 0 and π (the extremes of reach) are on the grid.
    grid = np.linspace(-np.pi, np.pi, 361)
    q = np.array(np.meshgrid(*[grid] * (len(l) - 1), indexing="ij")).reshape(len(l) - 1, -1)
    phi = np.vstack([np.zeros(q.shape[1]), np.cumsum(q, axis=0)])
    x, y = (l[:, None] * np.cos(phi)).sum(0), (l[:, None] * np.sin(phi)).sum(0)
    r = np.hypot(x, y)
    assert ans(i, "r_max")[0, 0] == pytest.approx(r.max(), abs=1e-3)
    assert ans(i, "r_min")[0, 0] == pytest.approx(r.min(), abs=2e-2)
    if len(l) == 3:  # dexterous: the 2R wrist annulus must hold the whole circle of radius l3
        l1, l2, l3 = l
        assert ans(i, "d_max")[0, 0] == pytest.approx(l1 + l2 - l3) and ans(i, "d_min")[0, 0] == pytest.approx(abs(l1 - l2) + l3)


def assert_no_answer_given(inst):
    """Written apart from the registry's own rule: no given array is an answer, its transpose, or its flattening."""
    for name, value in inst.given.items():
        if isinstance(value, (str, bool)):
            continue
        g = np.asarray(value, dtype=float)
        for part in inst.parts:
            a = part.answer
            if a.size < 2 or g.size != a.size:
                continue
            for form in (a, a.T):
                assert not np.allclose(g.ravel(), form.ravel(), rtol=0, atol=1e-9), (inst.type, name, part.name)


CHECKS = {name[len("check_"):].replace("_", "-"): fn for name, fn in globals().items() if name.startswith("check_")}

CASES = [(t, o) for t in problems.types() for o in option_sets(t)]


def seeds_for(options) -> range:
    return range(N_SEEDS if not options else N_OPTION_SEEDS)


def test_every_type_has_an_independent_check():
    assert sorted(CHECKS) == sorted(problems.types())


def layout(inst) -> tuple:
    return tuple((p.name, p.kind.value, round(p.points, 9), p.answer.shape if p.kind.is_number else p.answer.shape[0])
                 for p in inst.parts)


def _exact_number(v) -> bool:
    """Given data a statement can print exactly: at most 6 decimals, or a multiple of π/12 (printed in
    degrees or as a fraction of π)."""
    return abs(v - round(v, 6)) < 1e-12 or abs(v * 12 / np.pi - round(v * 12 / np.pi)) < 1e-9


def _exact_expression(inst, name, v) -> bool:
    """Values a statement writes as an exact expression: the PUMA's θ3 = θ_e + 15°·m, θ_e = atan2(−d4, a3)."""
    if inst.type == "singularities" and name == "q" and "dh" in inst.given:
        dh = np.array(inst.given["dh"])
        elbow = np.arctan2(-dh[3, 2], dh[3, 0])
        m = (v - elbow) * 12 / np.pi
        return abs(m - round(m)) < 1e-9 and "\\theta_e = \\operatorname{atan2}(-d_4, a_3)" in inst.statement
    return False


def assert_given_is_printed_exactly(inst):
    """What the statement prints is exactly what the key uses: every given number is exact at 6 decimals
    (or a π/12 multiple), and one needing 5 or 6 decimals appears in the statement with all of them."""
    for name, value in inst.given.items():
        if isinstance(value, (str, bool)):
            continue
        for v in np.asarray(value, dtype=float).ravel():
            if _exact_expression(inst, name, v):
                continue
            assert _exact_number(v), f"given {name} holds {v!r}, which no statement prints exactly"
            if abs(v - round(v, 4)) > 1e-12 and abs(v * 12 / np.pi - round(v * 12 / np.pi)) > 1e-9 and name not in ("S", "B"):
                text = f"{v:.6f}".rstrip("0")
                assert text in inst.statement or text.replace("-", "") in inst.statement, f"{name}: {text} is not printed"


@pytest.mark.parametrize("type_id, options", CASES, ids=[f"{t}-{'-'.join(f'{k}={v}' for k, v in o.items()) or 'default'}"
                                                        for t, o in CASES])
def test_stress(type_id, options):
    check = CHECKS[type_id]
    layouts, counts = set(), set()
    for seed in seeds_for(options):
        inst = problems.generate(type_id, seed, **options)
        counts |= {float(p.answer[0, 0]) for p in inst.parts if p.kind == "count" and "solutions" in [q.name for q in inst.parts]}
        text = inst.to_json()
        assert "NaN" not in text and "Infinity" not in text
        back = problems.Instance.from_dict(json.loads(text))
        assert back.to_json() == text
        assert_well_posed(Draft(inst.given, inst.statement, list(inst.parts)))  # still well-posed after the round trip
        assert_no_answer_given(inst)
        layouts.add(layout(inst))
        for part in inst.parts:
            assert part.answer.ndim == 2 and part.points > 0
            if part.kind in ("vector", "twist", "screw", "joint-angles"):
                assert part.answer.shape[1] == 1
        try:
            assert_given_is_printed_exactly(inst)
            if inst.figure is not None:
                assert_figure_gives_nothing_away(inst)
            check(inst, inst.given)
        except AssertionError as exc:
            raise AssertionError(f"{type_id} {options} seed {seed}: {exc}") from exc
    # Fair: every variant of a type and option set has the same parts, points and answer shapes.
    assert len(layouts) == 1 or type_id in VARIABLE_SHAPE, layouts
    if options.get("case", "any") == "any" and len(counts) and len(seeds_for(options)) >= 12:
        assert len(counts) > 1, f"every variant has {counts.pop():g} solutions: the count is free points for the class"


#: Types whose answer shape follows the drawn robot (n joints) when the options leave n free.
VARIABLE_SHAPE = set()
