"""Classic wrong answers, built independently of kinegrade's own mistake factories.

Each builder takes an instance and returns (part name, expected diagnosis, wrong answer)
triples computed from the given data with modern_robotics and plain numpy, never from
the part's stored mistakes. Used by the grader-accuracy tests and by
``benchmarks/bench_diagnosis.py``.
"""

import modern_robotics as mr
import numpy as np
from helpers import dh_fk


def swap(a):
    return np.vstack([a[3:], a[:3]])


def _poe(given):
    M = np.array(given["M"])
    if "S" in given:
        S = np.array(given["S"])
    elif "B" in given:
        S = mr.Adjoint(M) @ np.array(given["B"])
    else:
        cols = [np.r_[s, -np.cross(s, q)] if k == "R" else np.r_[0, 0, 0, s]
                for k, s, q in zip(given["joints"], np.array(given["s_hat"]), np.array(given["q"]))]
        S = np.array(cols).T
    return S, M


def generic(inst):
    """Mistakes any part of its kind can make: transposes, sign, [v; ω], inverses, degrees, rows."""
    out = []
    for p in inst.parts:
        a, kind = p.answer, p.kind.value
        if kind in ("choice", "count") or a.size == 0:  # an empty set has no entry to get wrong
            continue
        if a.shape[0] > 1 and a.shape[1] > 1 and kind != "joint-angle-set":
            out.append((p.name, "transposed", a.T))
        if kind in ("screw", "twist", "jacobian") and a.shape[0] == 6:
            out.append((p.name, "twist-order-swapped", swap(a)))
        if np.abs(a).max() > 1e-6 and kind not in ("joint-angles", "joint-angle-set"):
            out.append((p.name, "sign-flipped", -a))
        if kind == "transform":
            out.append((p.name, "inverse", np.linalg.inv(a)))
        if kind in ("joint-angles", "joint-angle-set") and np.abs(a).max() > 0.2:
            out.append((p.name, "degrees", np.degrees(a)))
        if kind == "joint-angle-set" and a.shape[0] != a.shape[1]:
            out.append((p.name, "row-vector", a.T))
        if a.shape[1] == 1 and a.shape[0] > 1 and kind != "joint-angles":
            out.append((p.name, "row-vector", a.T))
    return out


def specific(inst):
    """Mistakes of the topic: frames, product order, M, DH convention, geometric Jacobian, first iterate, angle wrap."""
    g, t, out = inst.given, inst.type, []
    if t in ("jacobian-space", "jacobian-body", "twist-from-rates"):
        S, M = _poe(g)
        th = np.array(g["theta"])
        B = mr.Adjoint(mr.TransInv(M)) @ S
        Js, Jb = mr.JacobianSpace(S, th), mr.JacobianBody(B, th)
        p = mr.FKinSpace(M, S, th)[:3, 3]
        Jg = np.vstack([Js[3:] + np.cross(Js[:3].T, p).T, Js[:3]])
        if t == "jacobian-space":
            out += [("J_s", "space-body-swapped", Jb), ("J_s", "geometric-vs-space-jacobian", Jg)]
            wrong = Js.copy()
            wrong[:, -1] += 0.5
            out.append(("J_s", "wrong-columns", wrong))
        elif t == "jacobian-body":
            out.append(("J_b", "space-body-swapped", Js))
        else:
            td = np.array(g["theta_dot"])
            out += [("V_s", "space-body-swapped", (Jb @ td).reshape(-1, 1)), ("V_b", "space-body-swapped", (Js @ td).reshape(-1, 1))]
    if t == "poe-fk":
        S, M = _poe(g)
        th = np.array(g["theta"])
        exps = [mr.MatrixExp6(mr.VecTose3(S[:, i]) * th[i]) for i in range(len(th))]
        prod = np.eye(4)
        for E in exps:
            prod = prod @ E
        rev = np.eye(4)
        for E in exps[::-1]:
            rev = rev @ E
        out += [("T_sb", "missing-home", prod), ("T_sb", "product-order", rev @ M)]
    if t == "dh-fk":
        other = "modified" if g["convention"] == "standard" else "standard"
        out.append(("T_0n", "dh-convention-swapped", dh_fk(g["dh"], g["q"], g["joints"], other)))
    if t == "ik-numerical":
        S, M = np.array(g["S"]), np.array(g["M"])
        B = np.array(g["B"])
        T = np.array(g["T_sd"])
        U, _, Vt = np.linalg.svd(T[:3, :3])
        T[:3, :3] = U @ Vt
        th0 = np.array(g["theta0"])
        body = inst.options["frame"] == "body"
        J = mr.JacobianBody(B, th0) if body else mr.JacobianSpace(S, th0)
        Vb = mr.se3ToVec(mr.MatrixLog6(mr.TransInv(mr.FKinSpace(M, S, th0)) @ T))
        V = Vb if body else mr.Adjoint(mr.FKinSpace(M, S, th0)) @ Vb
        theta1 = th0 + np.linalg.pinv(J) @ V
        out.append(("theta", "first-iterate", theta1.reshape(-1, 1)))
        out.append(("theta1", "degrees", np.degrees(theta1).reshape(-1, 1)))
    if t == "matrix-log" and inst.options["case"] != "translation":
        th = inst.part("theta").answer
        out += [("theta", "angle-wrapped", th + 2 * np.pi), ("theta", "angle-wrapped", -th), ("theta", "degrees", np.degrees(th))]
    return out


def rounded_too_far(inst):
    """The key rounded to one significant figure, where that is outside the tolerance: insufficient precision."""
    out = []
    for p in inst.parts:
        if p.kind.value in ("choice", "count", "joint-angles", "joint-angle-set"):
            continue
        out.append((p.name, "insufficient-precision", significant(p.answer, 1)))
    return out


def all_mistakes(inst):
    return generic(inst) + specific(inst) + rounded_too_far(inst)


def significant(a, k):
    """``a`` rounded to ``k`` significant figures, as a student writes it."""
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore"):
        mag = np.floor(np.log10(np.where(a == 0, 1.0, np.abs(a))))
    scale = 10.0 ** (k - 1 - mag)
    return np.round(a * scale) / scale
