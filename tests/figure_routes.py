"""The one-step routes a student would take from what a figure prints to an answer (issue 27).

:func:`assert_figure_gives_nothing_away` runs inside the stress test, on every type and option set over
its seeds (500 and 100 in CI's stress run); ``test_figure_leaks`` shows the routes reach the key from the
legends the schematic types refuse, so the check can fail.
"""

import re

import numpy as np

from kinegrade.problems.figures.scene import geometry, scene
from kinegrade.problems.model import Kind

#: Types whose figure is schematic (the geometry is asked, or the forward kinematics at the drawn pose is a step).
SCHEMATIC = ("dh-to-poe", "workspace-planar", "joint-rates", "max-tip-speed", "manipulability", "singularities",
             "static-torques", "velocity-propagation", "dh-fk", "dh-jacobian", "ik-spherical-wrist")
NUMBERS = re.compile(r"\((-?[\d.e+-]+(?:, -?[\d.e+-]+)*)\)")
PLACE = re.compile(r"(?:through|at) \(([^)]*)\)")
JOINT = re.compile(r"J(\d+): (revolute, axis \(([^)]*)\) through \(([^)]*)\)|prismatic, along \(([^)]*)\))")


def _tuple(text):
    return tuple(float(x) for x in text.split(", "))


def legend_text(figure) -> str:
    sc = scene(figure)
    return " ".join([sc.title, *sc.key, *(label.text for label in sc.labels)])


def printed(figure) -> list:
    """Every coordinate tuple the figure's title, labels and legend print."""
    return [_tuple(m) for m in NUMBERS.findall(legend_text(figure))]


def _padded(v) -> np.ndarray:
    v = np.asarray(v, dtype=float).ravel()
    return np.r_[v, np.zeros(max(0, 3 - v.size))][:3] if v.size <= 3 else v


def _given_tuples(inst) -> list:
    """The 3-tuples a student reads in the given data: each array, row and column (padded with 0 to 3 entries),
    and a given pose's position."""
    out = []
    for value in inst.given.values():
        if isinstance(value, (str, bool)):
            continue
        g = np.atleast_2d(np.asarray(value, dtype=float))
        out += [_padded(r) for r in g] + [_padded(c) for c in g.T] + [_padded(g.ravel())]
        if g.shape == (4, 4):
            out.append(g[:3, 3])
    return [v for v in out if v.size == 3]


def _is_given(inst, v) -> bool:
    return any(np.allclose(v, g, atol=1e-3) for g in _given_tuples(inst))


def _screw_is_given(inst, S) -> bool:
    return any(np.allclose(S, c, atol=1e-3) for value in inst.given.values() if not isinstance(value, (str, bool))
               for c in np.atleast_2d(np.asarray(value, dtype=float)).T if c.size == 6)


def leaked(inst, figure) -> list:
    """The answers a student reaches from the figure's printed text in one step, beyond what the given data says.

    The routes: (1) a joint's printed axis and point (or sliding direction) → its screw, a column of a
    6-row answer; (2) a printed position → a pose answer's p, a vector answer, or (its distance from the
    base) a radius; (3) at given joint values, a printed position of a joint or of the tip → the forward
    kinematics step itself.
    """
    found = []
    text = legend_text(figure)
    answers = [p for p in inst.parts if p.kind not in (Kind.COUNT, Kind.CHOICE)]
    for m in JOINT.finditer(text):
        if m.group(3) is not None:
            a, q = np.array(_tuple(m.group(3))), np.array(_tuple(m.group(4)))
            if _is_given(inst, a) and _is_given(inst, q):
                continue
            S = np.r_[a, np.cross(-a, q)]
        else:
            a = np.array(_tuple(m.group(5)))
            if _is_given(inst, a):
                continue
            S = np.r_[np.zeros(3), a]
        if _screw_is_given(inst, S):
            continue
        for p in answers:
            if p.answer.shape[0] == 6 and any(np.allclose(S, c, atol=1e-3) for c in p.answer.T):
                found.append(f"J{m.group(1)}'s screw is a column of {p.name}")
    points = [np.array(_tuple(t)) for t in PLACE.findall(text)]
    new = [v for v in points if not _is_given(inst, v)]
    for v in new:
        at = tuple(float(x) for x in v)
        for p in answers:
            A = p.answer
            if A.shape == (4, 4) and np.allclose(v, A[:3, 3], atol=1e-3):
                found.append(f"{at} is {p.name}'s position")
            elif A.shape[1] == 1 and A.shape[0] in (2, 3) and np.allclose(v[:A.shape[0]], A.ravel(), atol=1e-3):
                found.append(f"{at} is {p.name}")
            elif A.shape == (1, 1) and abs(np.linalg.norm(v) - A[0, 0]) < 1e-3 and A[0, 0] > 1e-9:
                found.append(f"{at} is {np.linalg.norm(v):g} from the base: {p.name}")
    if inst.figure.q is not None:
        _, locs, _, tip_points, T = geometry(inst.figure.robot, inst.figure.q)
        places = [np.asarray(x, dtype=float) for x in [*locs, *tip_points, T[:3, 3]]]
        for v in new:
            if np.linalg.norm(v) > 1e-9 and any(np.allclose(v, x, atol=1e-3) for x in places):
                found.append(f"{tuple(float(x) for x in v)} is a place at the given joint values (the FK step)")
    return found




def assert_figure_gives_nothing_away(inst):
    """The student view holds only the drawn scene; no route reaches an answer; a schematic figure prints no number."""
    view = inst.student_view()
    assert not hasattr(view.figure, "robot") and "M" not in view.figure.to_dict()  # only what is drawn
    found = leaked(inst, view.figure)
    assert found == [], (found, scene(view.figure).key)
    if not inst.figure.coordinates:  # what the type declares: a schematic figure
        assert printed(view.figure) == [], printed(view.figure)
        legend = re.sub(r"J\d+|frame \d+|\{\w+\}", "", " ".join(scene(view.figure).key))
        assert not re.search(r"\d", legend), scene(view.figure).key  # joints and frames named, nothing measured
