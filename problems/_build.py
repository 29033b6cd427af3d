"""Shared pieces for the catalogue: tolerances per kind, standard mistakes, statement text."""

from __future__ import annotations

import numpy as np

from ..reference.steps import latex_matrix, latex_number

from .model import Mistake, Part, Tolerance

CONVENTION_NOTE = (
    "Twists and screws are written $[\\omega; v]$ (angular part first); "
    "vectors are columns, typed `[[a], [b], ...]` or `[a; b; ...]`."
)


def column(v) -> np.ndarray:
    return np.asarray(v, dtype=float).reshape(-1, 1) + 0.0


def tex(A, digits=4) -> str:
    """LaTeX of a number, vector (as a column) or matrix."""
    return latex_matrix(A, digits)


def num(x, digits=4) -> str:
    return latex_number(x, digits)


def row(v, digits=4) -> str:
    """A vector inline, as the seeds write it: (0, 0, −1)."""
    return "(" + ", ".join(latex_number(x, digits) for x in np.asarray(v, dtype=float).ravel()) + ")"


def tolerance(kind: str, answer) -> Tolerance:
    """PrairieLearn relabs with rtol 1e-2 and an absolute floor suited to the part's zeros.

    Rotation entries and unit axes get 5e-3; lengths, velocities and Jacobian
    entries 5e-3 times the answer's scale, so a zero entry is not held to 1e-8.
    """
    scale = max(1.0, float(np.abs(answer).max()))
    if kind in ("choice",):
        return Tolerance("relabs", 0.0, 1e-9)
    if kind == "joint-angles" or kind == "joint-angle-set":
        return Tolerance("relabs", 1e-2, 1e-2)
    return Tolerance("relabs", 1e-2, 5e-3 * scale)


def part(name, prompt, kind, answer, mistakes=(), points=1.0, **kw) -> Part:
    answer = np.asarray(answer, dtype=float)
    if answer.ndim == 1:
        answer = column(answer)
    elif answer.ndim == 0:
        answer = answer.reshape(1, 1)
    tol = kw.pop("tolerance", None) or tolerance(kind, answer)
    return Part(name, prompt, kind, answer, tol, tuple(m for m in mistakes if m is not None), points, **kw)


def swap_halves(A) -> np.ndarray:
    """[v; ω] from [ω; v] (rows 3–5 first), for 6-vectors and 6×n matrices."""
    A = np.asarray(A, dtype=float)
    if A.ndim == 1:
        A = A.reshape(-1, 1)
    return np.vstack([A[3:], A[:3]])


def twist_mistakes(V, other_frame=None) -> list:
    out = [Mistake("twist-order-swapped", swap_halves(V)), Mistake("sign-flipped", -column(V))]
    if other_frame is not None:
        out.append(Mistake("space-body-swapped", column(other_frame)))
    return out


def matrix_mistakes(A, transform=False) -> list:
    A = np.asarray(A, dtype=float)
    out = []
    if A.shape[0] == A.shape[1]:
        out.append(Mistake("transposed", A.T))
    if transform:
        out.append(Mistake("inverse", np.linalg.inv(A)))
    return out


def jacobian_mistakes(J, J_other_frame=None, J_geometric=None) -> list:
    J = np.asarray(J, dtype=float)
    out = [Mistake("twist-order-swapped", swap_halves(J)), Mistake("sign-flipped", -J)]
    if J_other_frame is not None:
        out.append(Mistake("space-body-swapped", J_other_frame))
    if J_geometric is not None:
        out.append(Mistake("geometric-vs-space-jacobian", J_geometric))
    if J.shape[0] == J.shape[1]:
        out.append(Mistake("transposed", J.T))
    return out


def robot_text(robot, frame_names=True) -> str:
    """A robot's joints as the seeds describe them: type, axis ŝ and a point q in {s}."""
    lines = []
    for i, j in enumerate(robot.joints, 1):
        if j.type == "R":
            pitch = f", pitch $h = {num(j.pitch)}$" if j.pitch else ""
            lines.append(f"- Joint {i}: revolute about $\\hat s_{i} = {row(j.axis)}$ through $q_{i} = {row(j.point)}${pitch}")
        else:
            lines.append(f"- Joint {i}: prismatic along $\\hat s_{i} = {row(j.axis)}$")
    return "\n".join(lines)


def home_text(robot) -> str:
    return f"At the home position ($\\theta = 0$) the tool frame is $M = {tex(robot.M)}$."


def dh_text(dh, joints, convention, degrees=True) -> str:
    """A DH table as Markdown, angles in degrees, with the joint variables marked."""
    if convention == "standard":
        head = "| $i$ | $a_i$ | $\\alpha_i$ | $d_i$ | $\\theta_i$ |"
    else:
        head = "| $i$ | $a_{i-1}$ | $\\alpha_{i-1}$ | $d_i$ | $\\theta_i$ |"
    rows = [head, "|---|---|---|---|---|"]
    for i, ((a, al, d, th), kind) in enumerate(zip(np.asarray(dh).tolist(), joints), 1):
        al_s = f"{num(np.degrees(al), 2)}°" if degrees else num(al)
        th_c = f"{num(np.degrees(th), 2)}°" if degrees else num(th)
        theta_s = f"$\\theta_{i}$" if kind == "R" and th == 0 else (f"$\\theta_{i}$ + {th_c}" if kind == "R" else th_c)
        d_s = f"$d_{i}$" if kind == "P" and d == 0 else (f"$d_{i}$ + {num(d)}" if kind == "P" else num(d))
        rows.append(f"| {i} | {num(a)} | {al_s} | {d_s} | {theta_s} |")
    name = "standard (Denavit–Hartenberg, $R_z(\\theta) T_z(d) T_x(a) R_x(\\alpha)$)" if convention == "standard" \
        else "modified (Craig, $R_x(\\alpha_{i-1}) T_x(a_{i-1}) R_z(\\theta_i) T_z(d_i)$)"
    return f"DH table, {name} convention:\n\n" + "\n".join(rows)


def figure_of(robot) -> dict:
    return {"kind": "robot", "robot": robot.to_dict()}
