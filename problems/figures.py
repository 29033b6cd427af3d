"""Figures: a drawing of the robot at its home pose, with joint axes and the frames {s} and {b}.

Revolute joints are drawn as short cylinders on their (dashed) axes, prismatic
joints as boxes with a double arrow along the sliding direction; links join
the joints in order from {s} to {b}. Each joint is labelled with its number
and the point q (or direction) the problem gives, so the drawing carries the
dimensions the student needs. Planar arms (all axes along z in the plane
z = 0) are drawn from above. Output is SVG or PNG bytes, the same bytes for
the same robot.
"""

from __future__ import annotations

import io

import numpy as np

from .. import reference as ref

AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue


def _fmt(v):
    return "(" + ", ".join(f"{x:g}" for x in np.round(np.asarray(v, float), 3) + 0.0) + ")"


def robot_geometry(robot: dict):
    """Joint kinds, locations and axes at home, the chain of points, and M, from a robot dict."""
    if robot.get("dh") is not None:
        dh, joints, conv = np.array(robot["dh"], float), "".join(j["type"] for j in robot["joints"]), robot["convention"]
        frames = ref.frames_dh(dh, np.zeros(len(joints)), joints, conv)
        locs, axes = [], []
        for i in range(len(joints)):
            F = frames[i] if conv == "standard" else frames[i + 1]
            locs.append(F[:3, 3])
            axes.append(F[:3, 2])
        chain = [f[:3, 3] for f in frames]
        M = frames[-1]
        if robot.get("tool") is not None:  # a fixed tool frame beyond the last DH frame
            M = M @ np.array(robot["tool"], float)
            chain.append(M[:3, 3])
        kinds = list(joints)
    else:
        M = np.array(robot["M"], float)
        kinds, locs, axes = [], [], []
        for j in robot["joints"]:
            kinds.append(j["type"])
            axes.append(np.array(j["axis"], float) / np.linalg.norm(j["axis"]))
            locs.append(np.array(j["point"], float) if j["type"] == "R" else None)
        filled = []
        prev = np.zeros(3)
        for k, loc in enumerate(locs):
            if loc is None:  # a slider sits between its neighbours
                nxt = next((l for l in locs[k + 1:] if l is not None), M[:3, 3])
                loc = (prev + nxt) / 2
            filled.append(loc)
            prev = loc
        locs = filled
        chain = [np.zeros(3)] + locs + [M[:3, 3]]
    return kinds, [np.asarray(l, float) for l in locs], [np.asarray(a, float) for a in axes], chain, M


def _is_planar(kinds, locs, axes, M):
    return (all(abs(abs(a[2]) - 1) < 1e-9 for a in axes) and all(abs(l[2]) < 1e-9 for l in locs)
            and abs(M[2, 3]) < 1e-9 and all(k == "R" for k in kinds))


def render_robot(robot: dict, fmt="svg", labels=True) -> bytes:
    """The home-pose drawing of ``robot`` (a ``Robot.to_dict()``) as SVG, PNG or PDF bytes.

    Examples
    --------
    >>> from kinegrade.problems.robots import seed_rrp
    >>> render_robot(seed_rrp().to_dict())[:5]
    b'<?xml'
    """
    import matplotlib

    matplotlib.rcParams["svg.hashsalt"] = "kinegrade"
    from matplotlib.figure import Figure
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    kinds, locs, axes, chain, M = robot_geometry(robot)
    pts = np.array(chain + locs)
    span = max(1.0, float(np.ptp(pts, axis=0).max()))
    L = 0.22 * span
    fig = Figure(figsize=(5.0, 4.6), dpi=150)
    planar = _is_planar(kinds, locs, axes, M)
    if planar:
        ax = fig.add_subplot()
        ax.set_aspect("equal")
        P = np.array(chain)
        ax.plot(P[:, 0], P[:, 1], "-", color="0.45", lw=4, solid_capstyle="round", zorder=1)
        for i, loc in enumerate(locs):
            ax.plot(loc[0], loc[1], "o", ms=11, mfc="white", mec="k", mew=1.5, zorder=3)
            if labels:
                ax.annotate(f"J{i + 1} {_fmt(loc[:2])}", loc[:2], textcoords="offset points", xytext=(6, 8), fontsize=8)
        for name, origin, R in (("s", np.zeros(3), np.eye(3)), ("b", M[:3, 3], M[:3, :3])):
            for k in range(2):
                d = R[:2, k] * L
                ax.annotate("", origin[:2] + d, origin[:2], arrowprops=dict(arrowstyle="-|>", color=AXIS_COLOURS[k], lw=1.5))
                ax.text(*(origin[:2] + 1.12 * d), f"${'xy'[k]}_{name}$", color=AXIS_COLOURS[k], fontsize=9)
        ax.set_xlabel("$x_s$")
        ax.set_ylabel("$y_s$")
        pad = 0.35 * span
        lo, hi = P[:, :2].min(0) - pad, P[:, :2].max(0) + pad
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.grid(True, lw=0.3)
    else:
        key = []
        ax = fig.add_axes((0.0, 0.2, 0.95, 0.75), projection="3d", proj_type="ortho")
        ax.view_init(elev=22, azim=-58)
        P = np.array(chain)
        ax.plot(P[:, 0], P[:, 1], P[:, 2], "-", color="0.45", lw=3.5, solid_capstyle="round")
        for i, (kind, loc, a) in enumerate(zip(kinds, locs, axes)):
            if kind == "R":
                ends = np.array([loc - 0.7 * L * a, loc + 0.7 * L * a])
                ax.plot(ends[:, 0], ends[:, 1], ends[:, 2], "--", color="k", lw=0.8)
                cyl = np.array([loc - 0.18 * L * a, loc + 0.18 * L * a])
                ax.plot(cyl[:, 0], cyl[:, 1], cyl[:, 2], "-", color="#ff7f0e", lw=9, solid_capstyle="butt")
                key.append(f"J{i + 1}: revolute, axis {_fmt(a)} through {_fmt(loc)}")
            else:
                ax.plot([loc[0]], [loc[1]], [loc[2]], "s", ms=10, mfc="#9467bd", mec="k")
                ax.quiver(*loc, *(0.6 * L * a), color="#9467bd", lw=1.5, arrow_length_ratio=0.3)
                ax.quiver(*loc, *(-0.6 * L * a), color="#9467bd", lw=1.5, arrow_length_ratio=0.3)
                key.append(f"J{i + 1}: prismatic, along {_fmt(a)}")
            same = [k for k, other in enumerate(locs) if np.abs(other - loc).max() < 1e-9]
            if labels and same[0] == i:  # one tag per location, naming every joint there
                ax.text(*(loc + 0.06 * span), ",".join(f"J{k + 1}" for k in same), fontsize=8, weight="bold")
        for name, origin, R in (("s", np.zeros(3), np.eye(3)), ("b", M[:3, 3], M[:3, :3])):
            for k in range(3):
                d = R[:, k] * L
                ax.quiver(*origin, *d, color=AXIS_COLOURS[k], lw=1.8, arrow_length_ratio=0.25)
                ax.text(*(origin + 1.18 * d), f"${'xyz'[k]}_{name}$", color=AXIS_COLOURS[k], fontsize=9)
        key.append(f"{{b}} at {_fmt(M[:3, 3])} (home)")
        c = (pts.max(0) + pts.min(0)) / 2
        half = 0.5 * span + L
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
        ax.set_zlim(c[2] - half, c[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("$x_s$")
        ax.set_ylabel("$y_s$")
        ax.set_zlabel("$z_s$")
        ax.tick_params(labelsize=7)
        if labels:
            fig.text(0.01, 0.01, "\n".join(key), fontsize=6.5, family="monospace", va="bottom")
    ax.set_title(robot.get("name", "robot") + " at home", fontsize=9)
    if planar:
        fig.tight_layout()
    buf = io.BytesIO()
    if fmt == "svg":
        fig.savefig(buf, format="svg", metadata={"Date": None})
    elif fmt == "png":
        fig.savefig(buf, format="png", metadata={"Software": None})
    elif fmt == "pdf":
        fig.savefig(buf, format="pdf", metadata={"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None})
    else:
        raise ValueError(f"fmt: expected 'svg', 'png' or 'pdf'; got {fmt!r}")
    return buf.getvalue()


def render_instance(instance, fmt="svg"):
    """The figure of an instance, or None when its problem needs none."""
    if not instance.figure:
        return None
    return render_robot(instance.figure["robot"], fmt)
