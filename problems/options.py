"""Options shared by several problem types, and the robots they pick."""

from __future__ import annotations

from .registry import Option
from .robots import ALIASES, Robot, general_robot, hand_robot, named_robot, random_dh_robot

HAND = Option(True, (True, False), help="hand-solvable numbers (axis-aligned, integers)")

POE_ROBOTS = ("random", "general", "lecture-rrp", "lecture-prpr", "lecture-ik-6r")
ROBOT_OPTIONS = {
    "robot": Option("random", POE_ROBOTS, aliases=ALIASES,
                    help="random hand-solvable, random general, or a named robot"),
    "joints": Option("", kind=str, help="joint pattern such as RRP (random robots only)"),
    "n": Option(3, (1, 2, 3, 4, 5, 6, 7), kind=int, help="number of joints when no pattern is given"),
}


def pick_robot(rng, robot, joints, n) -> tuple:
    """(robot, hand): a random hand-solvable or general robot, or a named one."""
    if robot == "random":
        return hand_robot(rng, joints or None, n), True
    if robot == "general":
        return general_robot(rng, joints or None, n), False
    return named_robot(robot), True


DH_ROBOTS = ("random", "planar-2r", "planar-3r", "puma-560", "ur5", "stanford", "scara")
DH_OPTIONS = {
    "robot": Option("random", DH_ROBOTS),
    "convention": Option("standard", ("standard", "modified")),
    "joints": Option("", kind=str, help="joint pattern such as RRP (random tables only)"),
    "n": Option(3, (1, 2, 3, 4, 5, 6), kind=int),
    "hand": Option(True, (True, False)),
}


def pick_dh_robot(rng, robot, convention, joints, n, hand) -> Robot:
    """A random DH table, or a named DH robot."""
    if robot == "random":
        return random_dh_robot(rng, joints or None, n, convention, hand)
    return named_robot(robot)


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
