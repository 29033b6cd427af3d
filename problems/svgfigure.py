"""A dependency-free SVG drawing of a robot at home (numpy only), for exported questions.

The same picture as :mod:`kinegrade.problems.figures` in spirit (links, revolute
cylinders on dashed axes, prismatic boxes with arrows, the frames {s} and {b},
a key of the joints' data), written directly as SVG so that PrairieLearn
questions can draw each variant with numpy alone.
"""

from __future__ import annotations

from html import escape
from math import cos, radians, sin

import numpy as np

from .figures import AXIS_COLOURS, _fmt, _is_planar, robot_geometry

WIDTH, HEIGHT, KEY_LINE = 520, 470, 13


def _projector(planar):
    if planar:
        return lambda p: np.array([p[0], p[1]])
    az, el = radians(-58.0), radians(22.0)
    u = np.array([-sin(az), cos(az), 0.0])
    v = np.array([-cos(az) * sin(el), -sin(az) * sin(el), cos(el)])
    return lambda p: np.array([u @ p, v @ p])


def render_robot_svg(robot: dict) -> str:
    """SVG text of the robot's home pose.

    Examples
    --------
    >>> from kinegrade.problems.robots import seed_prpr
    >>> svg = render_robot_svg(seed_prpr().to_dict())
    >>> svg.startswith("<svg") and "J4" in svg and "x_b" not in svg and "x" in svg
    True
    """
    kinds, locs, axes, chain, M = robot_geometry(robot)
    planar = _is_planar(kinds, locs, axes, M)
    proj = _projector(planar)
    pts = np.array(chain + locs)
    span = max(1.0, float(np.ptp(pts, axis=0).max()))
    L = 0.22 * span
    key = []
    for i, (k, loc, a) in enumerate(zip(kinds, locs, axes)):
        key.append(f"J{i + 1}: revolute, axis {_fmt(a)} through {_fmt(loc)}" if k == "R" else f"J{i + 1}: prismatic, along {_fmt(a)}")
    key.append(f"{{b}} at {_fmt(M[:3, 3])} (home)")
    frames = [("s", np.zeros(3), np.eye(3)), ("b", M[:3, 3], M[:3, :3])]
    # everything drawn, projected, to fit the canvas
    probe = [proj(p) for p in pts] + [proj(o + 1.25 * R[:, k] * L) for _, o, R in frames for k in range(3)]
    probe += [proj(l + s * 0.7 * L * a) for l, a in zip(locs, axes) for s in (-1, 1)]
    P = np.array(probe)
    lo, hi = P.min(0), P.max(0)
    plot_h = HEIGHT - 40 - KEY_LINE * len(key)
    scale = min((WIDTH - 60) / max(hi[0] - lo[0], 1e-9), (plot_h - 40) / max(hi[1] - lo[1], 1e-9))
    off = np.array([(WIDTH - scale * (hi[0] - lo[0])) / 2, 30 + (plot_h - 40 - scale * (hi[1] - lo[1])) / 2])

    def xy(p):
        q = proj(p)
        return off[0] + scale * (q[0] - lo[0]), off[1] + scale * (hi[1] - q[1])

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}" '
           'font-family="Helvetica, Arial, sans-serif">',
           '<defs>' + "".join(
               f'<marker id="a{k}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4.5" markerHeight="4.5" orient="auto-start-reverse">'
               f'<path d="M0,0 L10,5 L0,10 z" fill="{c}"/></marker>' for k, c in enumerate(AXIS_COLOURS + ("#9467bd",))) + '</defs>',
           f'<rect width="{WIDTH}" height="{HEIGHT}" fill="white"/>',
           f'<text x="{WIDTH / 2}" y="18" text-anchor="middle" font-size="13">{escape(robot.get("name", "robot"))} at home</text>']
    path = " ".join(f"{x:.1f},{y:.1f}" for x, y in map(xy, chain))
    out.append(f'<polyline points="{path}" fill="none" stroke="#777" stroke-width="6" stroke-linecap="round" stroke-linejoin="round"/>')
    for i, (k, loc, a) in enumerate(zip(kinds, locs, axes)):
        if k == "R":
            (x1, y1), (x2, y2) = xy(loc - 0.7 * L * a), xy(loc + 0.7 * L * a)
            out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="black" stroke-dasharray="4,3"/>')
            if planar:
                cx, cy = xy(loc)
                out.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="8" fill="white" stroke="black" stroke-width="2"/>')
            else:
                (x1, y1), (x2, y2) = xy(loc - 0.18 * L * a), xy(loc + 0.18 * L * a)
                out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="#ff7f0e" stroke-width="13"/>')
        else:
            cx, cy = xy(loc)
            out.append(f'<rect x="{cx - 7:.1f}" y="{cy - 7:.1f}" width="14" height="14" fill="#9467bd" stroke="black"/>')
            for s in (-1, 1):
                ex, ey = xy(loc + s * 0.6 * L * a)
                out.append(f'<line x1="{cx:.1f}" y1="{cy:.1f}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="#9467bd" stroke-width="2" marker-end="url(#a3)"/>')
        same = [j for j, other in enumerate(locs) if np.abs(other - loc).max() < 1e-9]
        if same[0] == i:
            tx, ty = xy(loc)
            out.append(f'<text x="{tx + 10:.1f}" y="{ty - 10:.1f}" font-size="12" font-weight="bold">{",".join(f"J{j + 1}" for j in same)}</text>')
    for name, origin, R in frames:
        ox, oy = xy(origin)
        for k in range(2 if planar else 3):
            ex, ey = xy(origin + R[:, k] * L)
            lx, ly = xy(origin + 1.22 * R[:, k] * L)
            out.append(f'<line x1="{ox:.1f}" y1="{oy:.1f}" x2="{ex:.1f}" y2="{ey:.1f}" stroke="{AXIS_COLOURS[k]}" stroke-width="2.5" marker-end="url(#a{k})"/>')
            out.append(f'<text x="{lx:.1f}" y="{ly:.1f}" font-size="12" fill="{AXIS_COLOURS[k]}">{"xyz"[k]}<tspan baseline-shift="sub" font-size="9">{name}</tspan></text>')
    for j, line in enumerate(key):
        y = HEIGHT - 8 - KEY_LINE * (len(key) - 1 - j)
        out.append(f'<text x="8" y="{y}" font-size="10.5" font-family="monospace">{escape(line)}</text>')
    out.append("</svg>")
    return "\n".join(out)
