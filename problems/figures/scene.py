"""What a figure shows: one scene of a robot, in canvas pixels, for every back end to paint.

:func:`scene` turns a :class:`~kinegrade.problems.model.Figure` (a robot at home or at
given joint values, and an optional tip force) into a :class:`Scene`: lines, arrows,
markers and labels already projected onto a canvas of ``WIDTH`` × ``HEIGHT`` pixels, with
every label placed where it collides least with the others. The back ends in
``kinegrade.render.figures`` (SVG, numpy only, so exported PrairieLearn questions can draw
their variants; matplotlib for PNG and PDF) only paint what the scene holds, so every
output shows the same picture. The robot's own kinematics place the joints and frames.

Revolute joints are short cylinders on their dashed axes (circles seen from above for
planar arms), prismatic joints boxes with a double arrow along the sliding direction;
links join the joints in order from {s} to {b}; a key lists each joint's axis and point.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from math import cos, radians, sin

import numpy as np

from ... import reference as ref
from ..model import Figure

WIDTH, HEIGHT = 560, 500
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue
LINK, REVOLUTE, PRISMATIC, FORCE = "#777777", "#ff7f0e", "#9467bd", "#000000"
TITLE_SIZE, LABEL_SIZE, KEY_SIZE = 15, 14, 12.5
KEY_LINE = 16


@dataclass(frozen=True)
class Line:
    points: tuple  # ((x, y), ...) in canvas pixels, y down
    colour: str
    width: float
    dashed: bool = False
    cap: str = "round"


@dataclass(frozen=True)
class Arrow:
    start: tuple
    end: tuple
    colour: str
    width: float


@dataclass(frozen=True)
class Marker:
    at: tuple
    shape: str  # "circle" or "square"
    size: float
    fill: str
    edge: str = "#000000"


@dataclass(frozen=True)
class Label:
    at: tuple  # the left end of the text baseline
    text: str
    colour: str = "#000000"
    size: float = LABEL_SIZE
    sub: str = ""  # a subscript after the text (x_s)
    bold: bool = False


@dataclass(frozen=True)
class Scene:
    """A picture in canvas pixels: drawn in order, then the labels, the title and the key."""

    title: str
    items: tuple
    labels: tuple
    key: tuple = field(default=())
    width: int = WIDTH
    height: int = HEIGHT

    def to_dict(self) -> dict:
        """What is drawn, as JSON-ready lists (each item tagged with its kind): all a student view holds."""
        return {"title": self.title, "items": [{"kind": type(it).__name__.lower()} | asdict(it) for it in self.items],
                "labels": [asdict(label) for label in self.labels], "key": list(self.key),
                "width": self.width, "height": self.height}


def _fmt(v):
    return "(" + ", ".join(f"{x:g}" for x in np.round(np.asarray(v, float), 3) + 0.0) + ")"


def geometry(robot, q=None):
    """Joint kinds, locations and axes, the chain of points and the tool pose, at ``q`` (home when None).

    ``robot`` is a :class:`~kinegrade.problems.robots.Robot`: a DH robot's frames come from its chain,
    any other's from its product of exponentials.
    """
    kinds = list(robot.joint_types)
    n = len(kinds)
    q = np.zeros(n) if q is None else np.asarray(q, dtype=float)
    if robot.chain is not None:
        chain = robot.chain
        frames = ref.frames_dh(chain, q)
        link_frames = frames[:n + 1]
        locs, axes = [], []
        for i in range(n):
            F = link_frames[i] if chain.convention == "standard" else link_frames[i + 1]
            locs.append(F[:3, 3])
            axes.append(F[:3, 2])
        points = [f[:3, 3] for f in frames]
        T = frames[-1]
    else:
        poses, T = robot.joint_poses(q)
        S = robot.screws_space()
        locs, axes = [], []
        for j, P, S_i in zip(robot.joints, poses, S.T):
            axes.append(P[:3, :3] @ S_i[:3] if j.type == "R" else P[:3, :3] @ S_i[3:])
            locs.append(P[:3, :3] @ np.asarray(j.point, float) + P[:3, 3] if j.type == "R" else None)
        filled, prev = [], np.zeros(3)
        for k, loc in enumerate(locs):
            if loc is None:  # a slider sits between its neighbours
                nxt = next((l for l in locs[k + 1:] if l is not None), T[:3, 3])
                loc = (prev + nxt) / 2
            filled.append(loc)
            prev = loc
        locs = filled
        points = [np.zeros(3)] + locs + [T[:3, 3]]
    return kinds, [np.asarray(l, float) for l in locs], [np.asarray(a, float) for a in axes], points, T


def is_planar(kinds, locs, axes, T) -> bool:
    """All joints revolute about z, in the plane z = 0, tool in that plane: drawn from above."""
    return (all(abs(abs(a[2]) - 1) < 1e-9 for a in axes) and all(abs(l[2]) < 1e-9 for l in locs)
            and abs(T[2, 3]) < 1e-9 and all(k == "R" for k in kinds))


def _projector(planar):
    if planar:
        return lambda p: np.array([p[0], p[1]])
    az, el = radians(-58.0), radians(22.0)
    u = np.array([-sin(az), cos(az), 0.0])
    v = np.array([-cos(az) * sin(el), -sin(az) * sin(el), cos(el)])
    return lambda p: np.array([u @ p, v @ p])


def _text_box(label: Label):
    w = 0.58 * label.size * (len(label.text) + 0.75 * len(label.sub))
    x, y = label.at
    return (x, y - 0.8 * label.size, x + w, y + 0.25 * label.size)


#: Where a label may sit around its anchor, in the order they are tried (canvas pixels, y down).
_OFFSETS = ((8, -8), (8, 16), (-8, -8), (-8, 16), (12, 5), (-12, 5), (0, -14), (0, 22),
            (18, -18), (-18, -18), (18, 26), (-18, 26))


def _overlaps(candidates, boxes):
    """Overlap areas, shape (len(candidates), len(boxes)), of boxes given as rows (x0, y0, x1, y1)."""
    c, b = candidates[:, None, :], boxes[None, :, :]
    w = np.minimum(c[..., 2], b[..., 2]) - np.maximum(c[..., 0], b[..., 0])
    h = np.minimum(c[..., 3], b[..., 3]) - np.maximum(c[..., 1], b[..., 1])
    return np.where((w > 0) & (h > 0), w * h, 0.0)


def _place(labels, obstacles, width, height):
    """Each label at the candidate offset around its anchor that overlaps least with what is placed.

    A candidate's cost is its overlap with every box placed so far (added in their order) plus
    50 per pixel outside the canvas; the first candidate cheaper than the best so far by more
    than 1e-9 wins, and the search stops at one that costs nothing.
    """
    placed, boxes = [], np.array(obstacles, dtype=float).reshape(-1, 4)
    for anchor, text, colour, sub, bold, size in labels:
        w = 0.58 * size * (len(text) + 0.75 * len(sub))  # the width of the label's text box (_text_box)
        candidates = []
        for dx, dy in _OFFSETS:
            x = anchor[0] - w / 2 if dx == 0 else (anchor[0] + dx if dx > 0 else anchor[0] + dx - w)
            lab = Label((x, anchor[1] + dy), text, colour, size, sub, bold)
            candidates.append((lab, _text_box(lab)))
        areas = _overlaps(np.array([box for _, box in candidates]), boxes)
        best = None
        for (lab, box), row in zip(candidates, areas):
            outside = max(0.0, -box[0]) + max(0.0, box[2] - width) + max(0.0, -box[1]) + max(0.0, box[3] - height)
            overlap = 0.0
            for area in row[row != 0.0].tolist():  # plain sums in box order (sum() compensates on Python 3.12+)
                overlap += area
            cost = overlap + 50.0 * outside
            if best is None or cost < best[0] - 1e-9:
                best = (cost, lab, box)
            if cost == 0:
                break
        placed.append(best[1])
        boxes = np.vstack([boxes, best[2]])
    return placed


def scene(figure: Figure | Scene) -> Scene:
    """The picture of ``figure``: its robot at ``figure.q`` (home when None), in canvas pixels.

    A :class:`Scene` (what a student view holds) is returned as it is.

    Examples
    --------
    >>> from kinegrade.problems.robots import lecture_prpr
    >>> s = scene(Figure(lecture_prpr()))
    >>> s.title, [l.text for l in s.labels if l.text.startswith("J")]
    ('PRPR robot at home', ['J1', 'J2', 'J3', 'J4'])
    """
    if isinstance(figure, Scene):
        return figure
    robot = figure.robot
    kinds, locs, axes, points, T = geometry(robot, figure.q)
    planar = is_planar(kinds, locs, axes, T)
    proj = _projector(planar)
    pts = np.array(points + locs)
    span = max(1.0, float(np.ptp(pts, axis=0).max()))
    L = 0.22 * span
    key, coords = [], figure.coordinates
    for i, (k, loc, a) in enumerate(zip(kinds, locs, axes)):
        if not coords:  # the type asks for (or steps through) the geometry: joints named, nothing measured
            key.append(f"J{i + 1}: {'revolute' if k == 'R' else 'prismatic'}")
        elif k == "R":
            key.append(f"J{i + 1}: revolute, axis {_fmt(a)} through {_fmt(loc)}")
        else:
            key.append(f"J{i + 1}: prismatic, along {_fmt(a)}")
    where = "home" if figure.q is None else "at the given joint values"

    def at(p):
        return f" at {_fmt(p)}" if coords else ""

    dh = robot.chain is not None
    n = len(kinds)
    if dh:  # the DH frames 0..n, as the table defines them (x and z; the last one is the tool frame)
        dh_frames = ref.frames_dh(robot.chain, np.zeros(n) if figure.q is None else figure.q)
        frames = [(str(i), F[:3, 3], F[:3, :3]) for i, F in enumerate(dh_frames[:n + 1])]
        if len(dh_frames) > n + 1:
            frames.append((figure.tool_name, T[:3, 3], T[:3, :3]))
            key.append(f"tool frame {{{figure.tool_name}}}{at(T[:3, 3])} ({where})")
        else:
            key.append(f"frame {n}{at(T[:3, 3])} ({where})")
    else:
        key.append(f"{{b}}{at(T[:3, 3])} ({where})")
        frames = [("s", np.zeros(3), np.eye(3)), ("b", T[:3, 3], T[:3, :3])]
    force = None
    if figure.force is not None:
        f = np.zeros(3)
        f[:len(figure.force)] = figure.force
        f_base = T[:3, :3] @ f if figure.force_frame == "tip" else f
        force = (T[:3, 3], f_base / max(np.linalg.norm(f_base), 1e-12) * 1.1 * L)
    # fit everything drawn into the canvas
    probe = [proj(p) for p in pts] + [proj(o + 1.3 * R[:, k] * L) for _, o, R in frames for k in range(3)]
    probe += [proj(l + s * 0.7 * L * a) for l, a in zip(locs, axes) for s in (-1, 1)]
    if force is not None:
        probe.append(proj(force[0] + 1.3 * force[1]))
    P = np.array(probe)
    lo, hi = P.min(0), P.max(0)
    top, bottom = 34, KEY_LINE * len(key) + 14
    plot_w, plot_h = WIDTH - 70, HEIGHT - top - bottom - 30
    scale = min(plot_w / max(hi[0] - lo[0], 1e-9), plot_h / max(hi[1] - lo[1], 1e-9))
    off = np.array([(WIDTH - scale * (hi[0] - lo[0])) / 2, top + 15 + (plot_h - scale * (hi[1] - lo[1])) / 2])

    def xy(p):
        q2 = proj(p)
        return (round(float(off[0] + scale * (q2[0] - lo[0])), 1), round(float(off[1] + scale * (hi[1] - q2[1])), 1))

    items, obstacles, labels = [], [], []
    items.append(Line(tuple(xy(p) for p in points), LINK, 6.0))
    for i, (k, loc, a) in enumerate(zip(kinds, locs, axes)):
        c = xy(loc)
        if k == "R":
            items.append(Line((xy(loc - 0.7 * L * a), xy(loc + 0.7 * L * a)), "#000000", 1.0, dashed=True))
            if planar:
                items.append(Marker(c, "circle", 9.0, "#ffffff"))
            else:
                items.append(Line((xy(loc - 0.18 * L * a), xy(loc + 0.18 * L * a)), REVOLUTE, 13.0, cap="butt"))
        else:
            items.append(Marker(c, "square", 8.0, PRISMATIC))
            for s in (-1, 1):
                items.append(Arrow(c, xy(loc + s * 0.6 * L * a), PRISMATIC, 2.0))
        obstacles.append((c[0] - 9, c[1] - 9, c[0] + 9, c[1] + 9))
    # One label per place: joints that sit at one point (a spherical wrist, a PUMA's shoulder) share it.
    groups = []
    for i, loc in enumerate(locs):
        c = xy(loc)
        for g in groups:
            if abs(g[0][0] - c[0]) < 6 and abs(g[0][1] - c[1]) < 6:
                g[1].append(i + 1)
                break
        else:
            groups.append((c, [i + 1]))
    for c, members in groups:
        labels.append((c, "J" + ",".join(str(m) for m in members), "#000000", "", True, LABEL_SIZE))
    for f, (name, origin, R) in enumerate(frames):
        o = xy(origin)
        middle = dh and 0 < f < len(frames) - 1  # intermediate DH frames: smaller, x and z only
        axes_drawn = (0, 1) if planar else ((0, 2) if dh else (0, 1, 2))
        for k in axes_drawn:
            e = xy(origin + R[:, k] * L * (0.6 if middle else 1.0))
            items.append(Arrow(o, e, AXIS_COLOURS[k], 1.8 if middle else 2.5))
            labels.append((e, "xyz"[k], AXIS_COLOURS[k], name, False, LABEL_SIZE - (2 if middle else 0)))
    if force is not None:
        start = xy(force[0])
        end = xy(force[0] + force[1])
        items.append(Arrow(start, end, FORCE, 3.0))
        labels.append((end, "F", FORCE, "", True, LABEL_SIZE))
    title = f"{robot.name} {'at home' if figure.q is None else 'at the given joint values'}"
    for it in items:  # labels keep off the drawing too: sample every line and arrow
        pts = it.points if isinstance(it, Line) else ((it.start, it.end) if isinstance(it, Arrow) else ())
        for a, b in zip(pts, pts[1:]):
            steps = max(1, int(np.hypot(b[0] - a[0], b[1] - a[1]) // 10))
            for t in np.linspace(0, 1, steps + 1):
                x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
                obstacles.append((x - 3, y - 3, x + 3, y + 3))
    return Scene(title, tuple(items), tuple(_place(labels, obstacles, WIDTH, HEIGHT - bottom)), tuple(key))
