"""The SVG back end of the figures: a :class:`~kinegrade.problems.figures.scene.Scene` as standalone SVG text.

numpy only, so exported PrairieLearn questions draw their variants' figures with it.
"""

from __future__ import annotations

from html import escape

from ...problems.figures.scene import KEY_LINE, KEY_SIZE, TITLE_SIZE, Arrow, Line, Marker, Scene, scene
from ...problems.model import Figure


def svg(sc: Scene) -> str:
    """The scene as standalone SVG text (no external resources, the same text for the same scene).

    Examples
    --------
    >>> from kinegrade.problems.model import Figure
    >>> from kinegrade.problems.robots import lecture_prpr
    >>> text = svg(scene(Figure(lecture_prpr())))
    >>> text.startswith("<svg") and "J4" in text and "<script" not in text
    True
    """
    W, H = sc.width, sc.height
    colours = sorted({i.colour for i in sc.items if isinstance(i, Arrow)})
    marker_id = {c: f"a{k}" for k, c in enumerate(colours)}
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
           'font-family="Helvetica, Arial, sans-serif" role="img">',
           f"<title>{escape(sc.title)}</title>",
           "<defs>" + "".join(
               f'<marker id="{marker_id[c]}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4.5" markerHeight="4.5" '
               f'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="{c}"/></marker>' for c in colours) + "</defs>",
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W / 2}" y="22" text-anchor="middle" font-size="{TITLE_SIZE}">{escape(sc.title)}</text>']
    for it in sc.items:
        if isinstance(it, Line):
            pts = " ".join(f"{x:.1f},{y:.1f}" for x, y in it.points)
            dash = ' stroke-dasharray="5,4"' if it.dashed else ""
            out.append(f'<polyline points="{pts}" fill="none" stroke="{it.colour}" stroke-width="{it.width:g}" '
                       f'stroke-linecap="{it.cap}" stroke-linejoin="round"{dash}/>')
        elif isinstance(it, Arrow):
            (x1, y1), (x2, y2) = it.start, it.end
            out.append(f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="{it.colour}" '
                       f'stroke-width="{it.width:g}" marker-end="url(#{marker_id[it.colour]})"/>')
        elif isinstance(it, Marker):
            x, y = it.at
            if it.shape == "circle":
                out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="{it.size:g}" fill="{it.fill}" stroke="{it.edge}" stroke-width="2"/>')
            else:
                out.append(f'<rect x="{x - it.size:.1f}" y="{y - it.size:.1f}" width="{2 * it.size:g}" height="{2 * it.size:g}" '
                           f'fill="{it.fill}" stroke="{it.edge}"/>')
    for lab in sc.labels:
        x, y = lab.at
        weight = ' font-weight="bold"' if lab.bold else ""
        sub = (f'<tspan baseline-shift="sub" font-size="{0.7 * lab.size:.1f}">{escape(lab.sub)}</tspan>' if lab.sub else "")
        out.append(f'<text x="{x:.1f}" y="{y:.1f}" font-size="{lab.size:g}" fill="{lab.colour}"{weight}>{escape(lab.text)}{sub}</text>')
    for j, line in enumerate(sc.key):
        y = H - 10 - KEY_LINE * (len(sc.key) - 1 - j)
        out.append(f'<text x="10" y="{y}" font-size="{KEY_SIZE:g}" font-family="DejaVu Sans Mono, monospace">{escape(line)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def render_svg(figure: Figure) -> str:
    """:func:`svg` of :func:`scene`."""
    return svg(scene(figure))
