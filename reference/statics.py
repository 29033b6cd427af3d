"""Statics: joint torques for a tip wrench, and force propagation link to link (Craig).

τ = Jᵀ F holds for any Jacobian paired with the wrench in the matching row
order and frame: a PoE J_s/J_b with F = [m; f] in {s}/{b} (Modern Robotics),
or the geometric DH Jacobian [v; ω] with F = [f; n] at the tip origin in base
axes (Craig, §5.9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import as_angles, as_float_array, as_vector
from .dh import as_chain, link_transforms

__all__ = ["joint_torques", "LinkForces", "propagate_forces"]


def joint_torques(J, F) -> np.ndarray:
    """τ = Jᵀ F, the joint torques (forces for prismatic joints) that balance F.

    Parameters
    ----------
    J : array-like, shape (m, n)
    F : array-like, shape (m,), in J's row order and frame

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    Craig's two-link arm with l1 = l2 = 1 at θ2 = 90°, force (fx, fy) = (1, 0) in {3}:

    >>> J3 = [[1, 0], [1, 1]]   # ³J rows (x, y), columns (θ̇1, θ̇2)
    >>> joint_torques(J3, [1, 0])
    array([1., 0.])
    """
    J = as_float_array("J", J)
    if J.ndim != 2:
        raise ValueError(f"J: expected a 2-D Jacobian (m×n); got shape {J.shape}")
    F = as_vector("F", F, J.shape[0])
    return J.T @ F + 0.0


@dataclass(frozen=True)
class LinkForces:
    """Static forces propagated from the tip to the base.

    Attributes
    ----------
    f, n : ndarray, shape (k, 3)
        ^if_i and ^in_i: force and moment exerted on link i by link i−1, in
        frame i, for i = 1..n (and the tool frame last when one was given).
    tau : ndarray, shape (n,)
        Joint torques τ_i = ^in_iᵀ ẑ_i (revolute) or forces ^if_iᵀ ẑ_i (prismatic).
    """

    f: np.ndarray
    n: np.ndarray
    tau: np.ndarray


def propagate_forces(chain, q, F_tip, *legacy, convention="modified", tool=None) -> LinkForces:
    """Force and moment balance from the tip back to the base (Craig's iteration).

    ^if_i = ^i_{i+1}R ^{i+1}f_{i+1} and ^in_i = ^i_{i+1}R ^{i+1}n_{i+1} + ^iP_{i+1} × ^if_i;
    τ_i = ^in_iᵀ ẑ_i. For standard DH the joint axis of link i is z_{i−1}, so τ_i
    is read in frame i−1.

    Parameters
    ----------
    chain : DHChain
        With its ``tool`` (^nT_tool) when the force acts at a tool frame.
    q : array-like, shape (n,)
    F_tip : array-like, shape (6,), [f; n] exerted *by* the tip on the
        environment, in the tip frame (frame n, or the tool frame when the chain has one)

    Returns
    -------
    LinkForces

    Examples
    --------
    Craig's two-link example: τ1 = l1 s2 fx + (l2 + l1 c2) fy, τ2 = l2 fy.

    >>> from kinegrade.reference import DHChain
    >>> arm = DHChain([[0, 0, 0, 0], [1, 0, 0, 0]], "RR", "modified",
    ...               tool=[[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    >>> propagate_forces(arm, [0, np.pi / 2], [2, 3, 0, 0, 0, 0]).tau   # l1 = l2 = 1: τ1 = 2 + 3, τ2 = 3
    array([5., 3.])
    """
    chain = as_chain("propagate_forces", chain, (legacy + (convention,))[:2] if legacy else (), tool)
    joints, convention, n_joints = chain.joints, chain.convention, chain.n
    q = as_angles("q", q, n_joints)
    F = as_vector("F_tip", F_tip, 6)
    links = link_transforms(chain, q)
    if chain.tool is not None:
        links.append(chain.tool)
    f, m = F[:3].copy(), F[3:].copy()
    fs, ns = [f], [m]
    # frames 0..k: walk from the last frame back; (f, m) act on the link ending at frame i+1
    for T in reversed(links):
        R, P = T[:3, :3], T[:3, 3]
        f = R @ f
        m = R @ m + np.cross(P, f)
        fs.append(f)
        ns.append(m)
    fs.reverse()
    ns.reverse()
    # fs[i], ns[i]: force/moment at the origin of frame i, in frame i (i = 0..k)
    z = np.array([0.0, 0.0, 1.0])
    tau = np.zeros(n_joints)
    for i, kind in enumerate(joints):
        k = i if convention == "standard" else i + 1
        tau[i] = (ns[k] if kind == "R" else fs[k]) @ z
    return LinkForces(np.array(fs[1:]) + 0.0, np.array(ns[1:]) + 0.0, tau + 0.0)
