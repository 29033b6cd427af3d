"""The TikZ back end of the figures: a :class:`~kinegrade.problems.figures.scene.Scene` as LaTeX source.

Exams, handouts and LaTeX keys draw their figures inside the document, in its own fonts: no
figure files to write, no picture library to run per student (matplotlib took most of a
handout's time), the same picture the SVG and PNG back ends paint.
"""

from __future__ import annotations

from ...problems.figures.scene import KEY_LINE, KEY_SIZE, TITLE_SIZE, Arrow, Line, Marker, Scene, scene
from ..latex import text

#: The LaTeX a document needs for :func:`tikz` (its preamble loads it).
PACKAGES = r"\usepackage{tikz}"
#: The largest share of the page a figure takes (width, height).
MAX_WIDTH, MAX_HEIGHT = r"0.62\linewidth", r"0.3\textheight"


def _colour(hex_colour: str) -> str:
    r, g, b = (int(hex_colour[k:k + 2], 16) for k in (1, 3, 5))
    return "{rgb,255:red,%d;green,%d;blue,%d}" % (r, g, b)


def _xy(p) -> str:
    return f"({p[0]:.1f},{p[1]:.1f})"


#: Text is drawn this much larger than the canvas's pixel sizes: the figure is scaled to about half, and LaTeX's
#: fonts read smaller than the screen's at one size.
TEXT_SCALE = 1.3


def _font(size: float, mono: bool = False, bold: bool = False) -> str:
    size *= TEXT_SCALE
    return (r"\ttfamily" if mono else r"\sffamily") + (r"\bfseries" if bold else "") + r"\fontsize{%.1f}{%.1f}\selectfont" % (size, 1.2 * size)


def tikz(sc: Scene) -> str:
    """The scene as a ``tikzpicture`` in canvas pixels (y down), scaled to at most 0.62 of the line and 0.3 of the page.

    Examples
    --------
    >>> from kinegrade.problems.model import Figure
    >>> from kinegrade.problems.robots import lecture_prpr
    >>> src = tikz(scene(Figure(lecture_prpr())))
    >>> src.startswith(r"\\adjustbox{") and r"\\begin{tikzpicture}" in src and "J4" in src
    True
    """
    W, H = sc.width, sc.height
    out = [r"\adjustbox{max width=%s,max height=%s}{%%" % (MAX_WIDTH, MAX_HEIGHT),
           r"\begin{tikzpicture}[x=1pt,y=-1pt,line join=round,>=latex]",
           r"\useasboundingbox (0,0) rectangle (%d,%d);" % (W, H),
           r"\node[anchor=base,font=%s] at (%.1f,22) {%s};" % (_font(TITLE_SIZE), W / 2, text(sc.title))]
    for it in sc.items:
        if isinstance(it, Line):
            style = f"draw={_colour(it.colour)},line width={it.width:g}pt,line cap={it.cap}" + (",dash pattern=on 5pt off 4pt" if it.dashed else "")
            out.append(r"\draw[%s] %s;" % (style, " -- ".join(_xy(p) for p in it.points)))
        elif isinstance(it, Arrow):
            out.append(r"\draw[->,draw=%s,line width=%gpt] %s -- %s;" % (_colour(it.colour), it.width, _xy(it.start), _xy(it.end)))
        elif isinstance(it, Marker):
            style = f"fill={_colour(it.fill)},draw={_colour(it.edge)}"
            if it.shape == "circle":
                out.append(r"\filldraw[%s,line width=2pt] %s circle (%gpt);" % (style, _xy(it.at), it.size))
            else:
                x, y = it.at
                out.append(r"\filldraw[%s] (%.1f,%.1f) rectangle (%.1f,%.1f);" % (style, x - it.size, y - it.size, x + it.size, y + it.size))
    for lab in sc.labels:
        sub = r"\textsubscript{%s}" % text(lab.sub) if lab.sub else ""
        out.append(r"\node[anchor=base west,inner sep=0pt,text=%s,font=%s] at %s {%s%s};"
                   % (_colour(lab.colour), _font(lab.size, bold=lab.bold), _xy(lab.at), text(lab.text), sub))
    for j, line in enumerate(sc.key):
        y = H - 10 - KEY_LINE * (len(sc.key) - 1 - j)
        out.append(r"\node[anchor=base west,inner sep=0pt,font=%s] at (10,%d) {%s};" % (_font(KEY_SIZE, mono=True), y, text(line)))
    out += [r"\end{tikzpicture}}"]
    return "\n".join(out)


def render_tikz(figure) -> str:
    """:func:`tikz` of :func:`scene` (a figure or the scene a student view holds)."""
    return tikz(scene(figure))
