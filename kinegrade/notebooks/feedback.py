"""A student's feedback: the grade first, then their notebook as it ran, none of it able to run or restyle anything.

kinegrade renders the feedback itself rather than exporting the notebook: every string
from the notebook or its kernel is escaped; Markdown cells go through the statement
dialect's reader (:mod:`kinegrade.render.html`), which makes no markup of its own from a
student's text, with math as MathML (offline, no CDN); HTML, JavaScript and SVG outputs
are not shown (their plain-text form is); images are PNG only, checked, as data URIs. The
page's Content-Security-Policy allows no script at all and only our own style sheet (by
hash), and the score sits in a header no cell can reach. Sizes are capped and, where a
timer is available, so is the time it may take.
"""

from __future__ import annotations

import base64
import binascii
import hashlib
import html
import re
import signal
import threading
from contextlib import contextmanager

from markupsafe import Markup

from ..render.html import escape, inline_html, markdown_html, mathml
from ..templating import render
from .untrusted import clean_text, one_line

CSS = ("body{font-family:Helvetica,Arial,sans-serif;max-width:62rem;margin:1.5rem auto;padding:0 1rem;line-height:1.45}"
       ".kg-score{background:#eef5ff;border:2px solid #1f5fa8;border-radius:6px;padding:.6rem 1rem;margin-bottom:1.5rem}"
       ".kg-total{font-size:1.25em;font-weight:bold}.kg-parts{border-collapse:collapse;margin:.5rem 0}"
       ".kg-parts td,.kg-parts th{border:1px solid #9ab;padding:2px 8px;vertical-align:top;text-align:left}"
       ".kg-fine{color:#555;font-size:.9em}.kg-notebook{border-top:1px solid #ccc}"
       ".kg-md{margin:.8rem 0}.kg-md table{border-collapse:collapse}.kg-md td,.kg-md th{border:1px solid #bbb;padding:1px 6px}"
       "pre{white-space:pre-wrap;word-break:break-word;margin:.3rem 0;padding:.4rem .6rem;max-height:30rem;overflow:auto}"
       ".kg-source{background:#f6f6f6;border-left:3px solid #999}.kg-output{background:#fff;border-left:3px solid #ddd}"
       ".kg-error{background:#fff3f3;border-left:3px solid #c33}.kg-image{max-width:100%;height:auto}"
       ".kg-part{background:#fffbe6;border:1px solid #d9b300;border-radius:4px;padding:.4rem .8rem;margin:.4rem 0 1rem}"
       "math[display=block]{overflow-x:auto;overflow-y:hidden}")
STYLE_HASH = "sha256-" + base64.b64encode(hashlib.sha256(CSS.encode()).digest()).decode()

MAX_MARKDOWN = 20_000        # characters of one Markdown cell rendered as Markdown (beyond: plain text)
MAX_SOURCE = 20_000          # characters of one code cell shown
MAX_TEXT_OUTPUT = 50_000     # characters of one output shown
MAX_MATH = 500               # characters of one math span converted to MathML
MAX_IMAGE = 2 * 1024 ** 2    # bytes of one PNG
MAX_PIXELS = 4096            # pixels of one PNG's width and of its height (checked in its header)
MAX_CELLS = 400
MAX_PAGE = 3_000_000         # characters of rendered notebook, in all
RENDER_SECONDS = 20.0
_PNG = b"\x89PNG\r\n\x1a\n"
_HEADING = re.compile(r"\s*(#{1,6})\s+([^\n]*)\Z")


def safe_mathml(tex: str, display: bool = False) -> str:
    """A student's math as MathML, or as escaped code if it is too long or not LaTeX we can read."""
    if len(tex) > MAX_MATH:
        return f"<code>{escape(tex)}</code>"
    try:
        return mathml(tex, display)
    except Exception:
        return f"<code>{escape(tex)}</code>"


def _png(data) -> str | None:
    """The base64 of a checked PNG, or None."""
    if isinstance(data, list):
        data = "".join(x for x in data if isinstance(x, str))
    if not isinstance(data, str) or len(data) > MAX_IMAGE * 4 // 3 + 16:
        return None
    try:
        raw = base64.b64decode("".join(data.split()), validate=True)
    except (binascii.Error, ValueError):
        return None
    if not raw.startswith(_PNG) or len(raw) > MAX_IMAGE or raw[12:16] != b"IHDR" or len(raw) < 24:
        return None
    width, height = int.from_bytes(raw[16:20], "big"), int.from_bytes(raw[20:24], "big")
    if not (0 < width <= MAX_PIXELS and 0 < height <= MAX_PIXELS):  # a few KB can claim 16000×16000: a browser bomb
        return None
    return base64.b64encode(raw).decode("ascii")


def _text(value, limit=MAX_TEXT_OUTPUT) -> str:
    if isinstance(value, list):
        value = "".join(x for x in value if isinstance(x, str))
    return clean_text(value if isinstance(value, str) else "", limit)


def _output(out) -> dict:
    kind = out.get("output_type") if isinstance(out, dict) else None
    if kind == "stream":
        return {"kind": "stream", "text": _text(out.get("text")), "image": None, "note": None}
    if kind == "error":
        tb = out.get("traceback") if isinstance(out.get("traceback"), list) else []
        text = "\n".join(_text(line, 5000) for line in tb[-30:]) or f"{_text(out.get('ename'), 200)}: {_text(out.get('evalue'), 2000)}"
        return {"kind": "error", "text": clean_text(text, MAX_TEXT_OUTPUT), "image": None, "note": None}
    data = out.get("data") if isinstance(out, dict) and isinstance(out.get("data"), dict) else {}
    image = _png(data.get("image/png"))
    if image:
        return {"kind": "image", "text": None, "image": image, "note": None}
    text = _text(data.get("text/plain")) if "text/plain" in data else None
    hidden = sorted(k for k in data if k in ("text/html", "application/javascript", "image/svg+xml", "text/latex",
                                             "text/markdown", "image/jpeg", "image/gif", "image/png"))  # a PNG: refused
    note = f"(output of type {', '.join(hidden)} not shown)" if hidden else None
    return {"kind": "display", "text": text, "image": None, "note": note}


def _markdown(source: str) -> Markup:
    source = clean_text(source)
    if len(source) > MAX_MARKDOWN:
        return Markup(f"<pre>{escape(source[:MAX_MARKDOWN])}</pre><p class=\"kg-fine\">(a long Markdown cell, shown as "
                      f"plain text and cut after {MAX_MARKDOWN} characters)</p>")
    out = []
    for block in re.split(r"\n\s*\n", source.strip()):
        heading = _HEADING.match(block)
        if heading:  # a student's heading (the statement dialect has none)
            level = min(len(heading.group(1)) + 2, 6)
            out.append(f"<h{level}>{inline_html(heading.group(2), safe_mathml)}</h{level}>")
        elif block.strip():
            out.append(markdown_html(block, safe_mathml, table_attrs='class="kg-table"'))
    return Markup("\n".join(out))


#: Markdown's reference to a cell attachment (``![figure](attachment:figure.png)``).
_ATTACHMENT_REF = re.compile(r"!\[[^\]\n]{0,2000}\]\(attachment:[^)\s]{0,200}\)")


def _attachments(cell) -> list:
    att = cell.get("attachments") if isinstance(cell.get("attachments"), dict) else {}
    out = []
    for bundle in list(att.values())[:10]:
        image = _png(bundle.get("image/png")) if isinstance(bundle, dict) else None
        if image:
            out.append({"kind": "image", "text": None, "image": image, "note": None})
    return out


def notebook_cells(nb, result) -> list:
    """The cells of ``nb`` as plain dicts for the template, with each answer's feedback after its cell."""
    cells, size = [], 0
    for cell in list(nb.cells)[:MAX_CELLS]:
        meta = cell.get("metadata", {}).get("kinegrade") if isinstance(cell.get("metadata"), dict) else None
        variable = meta.get("variable") if isinstance(meta, dict) else None
        part = result.parts.get(variable) if isinstance(variable, str) else None
        source = _text(cell.get("source"), None)
        if cell.get("cell_type") == "markdown":  # an attachment is shown as its image, below, never as Markdown source
            c = {"kind": "markdown", "html": _markdown(_ATTACHMENT_REF.sub("", source)), "outputs": _attachments(cell)}
        elif cell.get("cell_type") == "code":
            c = {"kind": "code", "source": clean_text(source, MAX_SOURCE),
                 "outputs": [_output(o) for o in (cell.get("outputs") or [])[:100]]}
        else:
            c = {"kind": "code", "source": clean_text(source, MAX_SOURCE), "outputs": []}
        c["part"] = _part(part) if part else None
        size += len(str(c.get("html", ""))) + len(c.get("source", "")) + sum(len(o["text"] or "") + len(o["image"] or "")
                                                                           for o in c["outputs"])
        if size > MAX_PAGE:
            break
        cells.append(c)
    return cells


@contextmanager
def deadline(seconds: float):
    """Raise TimeoutError in this block after ``seconds`` (main thread only; elsewhere the caps alone bound it)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _fire(signum, frame):
        raise TimeoutError("feedback rendering took too long")

    old = signal.signal(signal.SIGALRM, _fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _part(p) -> dict:
    return {"variable": p.variable, "points": f"{p.points:g}", "max": f"{p.max:g}", "feedback": one_line(p.grade.feedback)}


def _summary(result) -> dict:
    """The header's data: a :class:`~.results.StudentResult`, whose text is clean already."""
    return {"student": one_line(result.student), "total": f"{result.total:g}", "max": f"{result.max:g}",
            "status": one_line(result.text), "notes": [one_line(n) for n in result.notes],
            "parts": [_part(p) for p in result.parts.values()]}  # beside the grade: each on one line


def _md_escape(text: str) -> str:
    return html.escape(one_line(text), quote=False)


def feedback_markdown(result, title: str = "") -> str:
    """The Markdown summary (student text escaped, so no viewer renders it as markup)."""
    s = _summary(result)
    return render("markdown", "gradebook/feedback.md.j2", title=_md_escape(title), student=_md_escape(s["student"]),
                  total=s["total"], max=s["max"], status=_md_escape(s["status"]),
                  notes=[_md_escape(n) for n in s["notes"]],
                  parts=[dict(p, feedback=_md_escape(p["feedback"])) for p in s["parts"]])


def feedback(nb, result, title: str = "") -> tuple:
    """(HTML, Markdown) feedback for one :class:`~.results.StudentResult`; ``nb`` is the executed notebook, or None."""
    cells, omitted = [], None
    if nb is not None:
        try:
            with deadline(RENDER_SECONDS):
                cells = notebook_cells(nb, result)
                page = render("html", "gradebook/feedback.html.j2", css=Markup(CSS), style_hash=STYLE_HASH,
                              title=clean_text(title, 200), cells=cells, omitted=None, **_summary(result))
            return page, feedback_markdown(result, title)
        except TimeoutError:
            omitted = "Your notebook is not shown: it took too long to render."
    return safe_feedback(result, title, omitted)


def safe_feedback(result, title: str = "", omitted: str | None = None) -> tuple:
    """The grade alone, no notebook (for a file that could not be read, or when rendering failed)."""
    page = render("html", "gradebook/feedback.html.j2", css=Markup(CSS), style_hash=STYLE_HASH, title=clean_text(title, 200),
                  cells=[], omitted=omitted, **_summary(result))
    return page, feedback_markdown(result, title)


HEADER_START, HEADER_END = '<header class="kg-score">', "</header>"


def with_header(page: str, result, title: str = "") -> str:
    """``page`` (a feedback page this module wrote) with its grade header rendered again from ``result`` (an
    instructor's adjusted row, say); everything after the header, the notebook, is kept as it was. Student text
    in the page is escaped, so the first ``</header>`` after the header's start is the header's own."""
    fresh = safe_feedback(result, title)[0]
    a, b = page.find(HEADER_START), page.find(HEADER_END, page.find(HEADER_START))
    fa, fb = fresh.find(HEADER_START), fresh.find(HEADER_END, fresh.find(HEADER_START))
    if min(a, b, fa, fb) < 0:
        return fresh
    return page[:a] + fresh[fa:fb] + page[b:]
