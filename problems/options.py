"""Options shared by several problem types, and the robots they pick."""

from __future__ import annotations

import numpy as np

from ..reference import jacobian_space
from .registry import IllPosed, Option
from .robots import ALIASES, Robot, general_robot, hand_robot, named_robot, random_dh_robot, robot_from_dh

#: The smallest σ_min/σ_max of the Jacobian at Newton–Raphson's start θ⁰ (and at the solution): below it
#: the first step is dominated by a near-singular direction (its size is bounded separately).
CONDITION_BOUND = 0.01

HAND = Option(True, (True, False), help="hand-solvable numbers (axis-aligned, integers)")

#: Jacobians of one joint are its screw: those problems need two or more.
JACOBIAN_N = Option(3, (2, 3, 4, 5, 6, 7), kind=int, help="number of joints when no pattern is given")

POE_ROBOTS = ("random", "general", "lecture-rrp", "lecture-prpr", "lecture-ik-6r")
ROBOT_OPTIONS = {
    "robot": Option("random", POE_ROBOTS, aliases=ALIASES,
                    help="random hand-solvable, random general, or a named robot"),
    "joints": Option("", kind=str, help="joint pattern such as RRP (random robots only)"),
    "n": Option(3, (1, 2, 3, 4, 5, 6, 7), kind=int, help="number of joints when no pattern is given"),
}


def rank_needed(n: int) -> int:
    """The rank of an independent set of n screws in se(3): min(n, 6)."""
    return min(int(n), 6)


def coaxial_pairs(S) -> list:
    """Pairs ``(i, j)`` (1-based) of joints whose screws (columns of ``S``, 6×n) are parallel: two revolute joints on
    one line, or two prismatic joints along one direction. Their Jacobian columns are equal up to scale at every pose.

    Examples
    --------
    >>> S = np.array([[0, 0, 1, 0, 0, 0], [0, 0, 2, 0, 0, 0], [0, 0, 1, 0, -1, 0]], float).T
    >>> coaxial_pairs(S)
    [(1, 2)]
    """
    S = np.asarray(S, dtype=float)
    n = S.shape[1]
    return [(i + 1, j + 1) for i in range(n) for j in range(i + 1, n)
            if np.linalg.matrix_rank(S[:, [i, j]], tol=1e-9) < 2]


def require_independent_axes(rb: Robot) -> None:
    """Redraw a random robot whose screw axes are dependent (two revolute joints on one line,
    parallel prismatic joints, ...): its Jacobian repeats a column at every pose. With more than six
    joints the set is always dependent, so the rule is that no two joints share an axis."""
    S = rb.screws_space()
    if np.linalg.matrix_rank(S, tol=1e-9) < rank_needed(rb.n):
        raise IllPosed("dependent screw axes (the Jacobian would repeat a column)")
    pairs = coaxial_pairs(S)
    if pairs:
        raise IllPosed("two joints share an axis (the Jacobian repeats a column)")


def require_conditioned(J, what: str, bound: float = CONDITION_BOUND) -> None:
    """Redraw when the Jacobian ``J`` (6×n) is singular or has σ_min/σ_max below ``bound``."""
    s = np.linalg.svd(np.asarray(J, dtype=float), compute_uv=False)
    k = rank_needed(J.shape[1])
    if s[0] == 0 or s[k - 1] / s[0] < bound:
        raise IllPosed(f"singular or ill-conditioned Jacobian at {what} (σ_min/σ_max < {bound:g})")


def pick_robot(rng, robot, joints, n) -> tuple:
    """(robot, hand): a random hand-solvable or general robot (independent axes), or a named one."""
    if robot == "random":
        rb, hand = hand_robot(rng, joints or None, n), True
    elif robot == "general":
        rb, hand = general_robot(rng, joints or None, n), False
    else:  # the lecture's own robots, as the decks draw them (the RRP robot's joints 1 and 2 are coaxial)
        return named_robot(robot), True
    require_independent_axes(rb)
    return rb, hand


def is_random(robot: str) -> bool:
    """Whether ``robot`` is drawn at random (the fairness rules apply) rather than a named robot."""
    return robot in ("random", "general")


DH_ROBOTS = ("random", "planar-2r", "planar-3r", "puma-560", "ur5", "stanford", "scara")
DH_OPTIONS = {
    "robot": Option("random", DH_ROBOTS),
    "convention": Option("auto", ("auto", "standard", "modified"),
                         help="the convention of the table shown: auto is standard for random tables and a named robot's "
                              "published one (the PUMA's is modified); a named robot's table is converted when asked"),
    "joints": Option("", kind=str, help="joint pattern such as RRP (random tables only)"),
    "n": Option(3, (1, 2, 3, 4, 5, 6), kind=int),
    "hand": Option(True, (True, False)),
}


def with_convention(rb: Robot, convention: str) -> Robot:
    """The named robot ``rb`` described in ``convention`` (``"auto"``: as published): the table is
    converted, with the same tool pose at every joint vector (a fixed tool transform where needed)."""
    if convention in ("auto", rb.convention):
        return rb
    limits = np.array([j.limits for j in rb.joints]) if all(j.limits is not None for j in rb.joints) else None
    return robot_from_dh(rb.name, rb.chain.with_convention(convention), limits, rb.link_lengths)


def require_generic_rank(rb: Robot, rng, tries: int = 3, coaxial: bool = False) -> None:
    """Redraw an arm whose Jacobian is rank-deficient at generic joint values (coaxial or degenerate links); with
    ``coaxial``, also one with two joints on one line there (which the rank misses beyond six joints)."""
    S = rb.screws_space()
    for _ in range(tries):
        J = jacobian_space(S, rng.uniform(-np.pi, np.pi, rb.n))
        if np.linalg.matrix_rank(J, tol=1e-8) == rank_needed(rb.n) and not (coaxial and coaxial_pairs(J)):
            return
    if coaxial:
        raise IllPosed("joints dependent at every pose (a rank-deficient Jacobian, or two joints on one line)")
    raise IllPosed("a degenerate arm (coaxial or dependent joints at every pose)")


#: The generic joint values a random DH table is checked at come from this seed, not from the problem's generator
#: (the home pose of a DH table is often singular by itself, so its screws at home are not the test).
DH_PROBE_SEED = 20261220


def pick_dh_robot(rng, robot, convention, joints, n, hand) -> Robot:
    """A random DH table (``"auto"``: standard), or a named DH robot in the convention asked."""
    if robot == "random":  # a row with a = α = 0 puts two joints on one line: redrawn
        rb = random_dh_robot(rng, joints or None, n, "standard" if convention == "auto" else convention, hand)
        require_generic_rank(rb, np.random.default_rng(DH_PROBE_SEED), coaxial=True)
        return rb
    return with_convention(named_robot(robot), convention)


def robot_given(rb: Robot, screws=("S",), home=True) -> dict:
    """The given data of a PoE robot: its joint types, the screws named (``"S"``, ``"B"``) and M.

    With ``screws=()`` the joints are given by geometry instead (``s_hat``, ``q``: one row per
    joint, the point of a prismatic joint being 0), for problems that ask for the screws.
    """
    out = {"joints": rb.joint_types}
    if "S" in screws:
        out["S"] = rb.screws_space()
    if "B" in screws:
        out["B"] = rb.screws_body()
    if not screws:
        out["s_hat"] = [list(j.axis) for j in rb.joints]
        out["q"] = [list(j.point) if j.type == "R" else [0.0, 0.0, 0.0] for j in rb.joints]
    if home:
        out["M"] = rb.M
    return out


def dh_given(rb: Robot) -> dict:
    """The given data of a DH robot: its table (radians), joint types and convention."""
    out = {"dh": rb.chain.dh, "joints": rb.joint_types, "convention": rb.convention}
    if rb.chain.tool is not None:
        out["tool"] = rb.chain.tool
    return out
