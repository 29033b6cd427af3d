"""The matplotlib back end of the figures: PNG (notebooks, problem sets) and PDF (exams).

It paints a :class:`~kinegrade.problems.figures.scene.Scene` in its canvas pixels, so the
picture is the one the SVG back end draws. Output bytes are reproducible (no dates,
no producer strings).
"""

from __future__ import annotations

import io
import os
import threading

from ...problems.figures.scene import KEY_LINE, KEY_SIZE, TITLE_SIZE, Arrow, Line, Marker, Scene, scene

PT = 0.72  # points per canvas pixel (the figure is drawn at 100 pixels per inch)


_PDF_METADATA = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}
_TRUETYPE = {"pdf.fonttype": 42}  # TrueType, not Type 3 fonts: clean print and copyable text


def render(figure_or_scene, fmt="png") -> bytes:
    """The picture as ``"png"``, ``"pdf"`` or ``"svg"`` bytes.

    Examples
    --------
    >>> from kinegrade.problems.model import Figure
    >>> from kinegrade.problems.robots import lecture_rrp
    >>> render(Figure(lecture_rrp()), "png")[:4]
    b'\\x89PNG'
    """
    import matplotlib

    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"fmt: expected 'png', 'pdf' or 'svg'; got {fmt!r}")
    fig = _painted(figure_or_scene)
    buf = io.BytesIO()
    if fmt == "png":
        fig.savefig(buf, format="png", dpi=150, metadata={"Software": None})
    elif fmt == "pdf":
        with matplotlib.rc_context(_TRUETYPE):
            fig.savefig(buf, format="pdf", metadata=_PDF_METADATA)
    else:
        fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def render_pages(figures_or_scenes) -> bytes:
    """The pictures as one PDF, a page each, in order (LaTeX: ``\\includegraphics[page=k]{...}``).

    Each font is embedded once for all the pages, subset to what they use: embedding the
    fonts took most of the time of a one-picture PDF, once per picture.

    Examples
    --------
    >>> from kinegrade.problems.model import Figure
    >>> from kinegrade.problems.robots import lecture_rrp, lecture_prpr
    >>> pdf = render_pages([Figure(lecture_rrp()), Figure(lecture_prpr())])
    >>> pdf[:5]
    b'%PDF-'
    """
    import matplotlib
    from matplotlib.backends.backend_pdf import PdfPages

    items = list(figures_or_scenes)
    if not items:
        raise ValueError("figures_or_scenes: expected at least one figure; got none")
    buf = io.BytesIO()
    with matplotlib.rc_context(_TRUETYPE), PdfPages(buf, metadata=_PDF_METADATA) as pages:
        for item in items:
            pages.savefig(_painted(item))
    return buf.getvalue()


def _painted(figure_or_scene):
    """The reused matplotlib figure with ``figure_or_scene`` painted on it (valid until the next picture)."""
    import matplotlib

    matplotlib.rcParams["svg.hashsalt"] = "kinegrade"
    sc = figure_or_scene if isinstance(figure_or_scene, Scene) else scene(figure_or_scene)
    W, H = sc.width, sc.height
    fig, ax = _empty_canvas(W, H)
    for it in sc.items:
        if isinstance(it, Line):
            xs, ys = zip(*it.points)
            ax.plot(xs, ys, color=it.colour, lw=it.width * PT, ls=(0, (5, 4)) if it.dashed else "-",
                    solid_capstyle="round" if it.cap == "round" else "butt", solid_joinstyle="round")
        elif isinstance(it, Arrow):
            ax.annotate("", xy=it.end, xytext=it.start, arrowprops=dict(
                arrowstyle="-|>", color=it.colour, lw=it.width * PT, shrinkA=0, shrinkB=0, mutation_scale=12))
        elif isinstance(it, Marker):
            ax.plot([it.at[0]], [it.at[1]], "o" if it.shape == "circle" else "s", ms=2 * it.size * PT,
                    mfc=it.fill, mec=it.edge, mew=1.5)
    with matplotlib.rc_context({"mathtext.default": "regular"}):
        for lab in sc.labels:
            text = lab.text + (f"$_{{{lab.sub}}}$" if lab.sub else "")
            ax.text(lab.at[0], lab.at[1], text, color=lab.colour, fontsize=lab.size * PT,
                    weight="bold" if lab.bold else "normal", va="baseline", ha="left")
        ax.text(W / 2, 22, sc.title, fontsize=TITLE_SIZE * PT, ha="center", va="baseline")
    for j, line in enumerate(sc.key):
        y = H - 10 - KEY_LINE * (len(sc.key) - 1 - j)
        ax.text(10, y, line, fontsize=KEY_SIZE * PT, family="monospace", va="baseline", ha="left")
    return fig


#: What each thread keeps between pictures: ``canvases`` (by size) and ``mathtext`` (the shared parser).
_PER_THREAD = threading.local()


def _empty_canvas(width: int, height: int):
    """A matplotlib figure of ``width`` x ``height`` canvas pixels and its axes, empty.

    Made once per size and thread, and emptied of the last picture's artists for the next:
    building a figure and its axes, and measuring every text again with a new renderer
    (matplotlib caches text metrics per renderer), took a seventh of the time of a PNG. The
    axes' limits and styles are set once and no picture changes them (every artist has its
    colours; the colour cycle restarts all the same), so a reused canvas draws the bytes of a
    fresh one, which the tests check.
    """
    from matplotlib.figure import Figure as MplFigure

    canvases = vars(_PER_THREAD).setdefault("canvases", {})
    if (width, height) not in canvases:
        if len(canvases) >= 8:
            canvases.clear()
        fig = MplFigure(figsize=(width / 100, height / 100), dpi=100)
        _share_mathtext(fig)
        ax = fig.add_axes((0, 0, 1, 1))
        ax.set_xlim(0, width)
        ax.set_ylim(height, 0)
        ax.axis("off")
        canvases[width, height] = fig, ax
    fig, ax = canvases[width, height]
    for artist in [*ax.lines, *ax.texts, *ax.patches, *ax.collections, *ax.images]:
        artist.remove()
    ax.set_prop_cycle(None)
    return fig, ax


def _forget_fonts_in_child():
    """After a fork, drop the canvases and the mathtext parser the child inherited.

    Both hold FreeType fonts, which read their font file lazily through a descriptor the
    child shares with its parent and siblings, file offset included: two processes drawing
    with them corrupt each other's reads ("FT_Load_Glyph ... invalid outline"). matplotlib
    forgets its own font cache in a forked child for this reason; this forgets ours.
    """
    global _PER_THREAD
    _PER_THREAD = threading.local()


os.register_at_fork(after_in_child=_forget_fonts_in_child)


def _share_mathtext(fig):
    """Give the figure's Agg renderers one mathtext parser for all figures (one per thread and process).

    matplotlib caches parsed mathtext (the subscripts of axis labels) per parser, and makes a
    new parser with every renderer, so each figure parsed its labels again: a third of the
    time of a PNG. The parser keeps no state but that cache, so sharing it draws the same bytes.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.mathtext import MathTextParser

    canvas = FigureCanvasAgg(fig)
    get_renderer = canvas.get_renderer

    def shared():
        renderer = get_renderer()
        if getattr(_PER_THREAD, "mathtext", None) is None:
            _PER_THREAD.mathtext = MathTextParser("path")
        renderer.mathtext_parser = _PER_THREAD.mathtext
        return renderer

    canvas.get_renderer = shared
