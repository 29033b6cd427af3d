"""The statement dialect as HTML.

Math is left as ``$...$`` for MathJax (PrairieLearn renders it) with :func:`mathjax`, or
made into MathML here with :func:`mathml` (keys and feedback that must render offline).
Every text span is escaped: nothing in a statement, a step title or a student's answer
becomes markup.
"""

from __future__ import annotations

import html
from functools import lru_cache

from ..problems.text import BlockKind, SpanKind, blocks, spans


def escape(text) -> str:
    """Text as safe HTML (``&``, ``<``, ``>``, quotes escaped)."""
    return html.escape(str(text), quote=True)


def mathjax(tex: str, display: bool = False) -> str:
    """Math kept for MathJax, escaped for HTML only."""
    body = escape(tex)
    return f"$${body}$$" if display else f"${body}$"


@lru_cache(maxsize=8192)
def mathml(tex: str, display: bool = False) -> str:
    """LaTeX math as MathML (latex2mathml): no network, no MathJax needed (cached: a class's feedback repeats its math)."""
    from latex2mathml.converter import convert

    body = tex.replace(r"\,", " ").replace(r"\quad", r"\;\;")
    return convert(body, display="block" if display else "inline")


def inline_html(text: str, math=mathjax) -> str:
    """One line of the dialect (math, code, bold, emphasis) as HTML.

    Examples
    --------
    >>> inline_html("a **b** `c<d>` $x_1$")
    'a <strong>b</strong> <code>c&lt;d&gt;</code> $x_1$'
    """
    out = []
    for s in spans(text):
        if s.kind == SpanKind.TEXT:
            out.append(escape(s.text))
        elif s.kind == SpanKind.MATH:
            out.append(math(s.text))
        elif s.kind == SpanKind.DISPLAY_MATH:
            out.append(math(s.text, True))
        elif s.kind == SpanKind.CODE:
            out.append(f"<code>{escape(s.text)}</code>")
        elif s.kind == SpanKind.STRONG:  # may hold code or math (no further bold: its text has no '*')
            out.append(f"<strong>{inline_html(s.text, math)}</strong>")
        else:
            out.append(f"<em>{escape(s.text)}</em>")
    return "".join(out)


PL_TABLE = 'class="table table-sm table-bordered" style="width:auto"'


def markdown_html(md: str, math=mathjax, table_attrs: str = PL_TABLE) -> str:
    """A statement (paragraphs, lists, tables, display math) as HTML.

    ``table_attrs`` are the attributes of a ``<table>`` (our own constant markup, never a student's).

    Examples
    --------
    >>> markdown_html("Find $T_{sb}$:\\n\\n- a `x`\\n- b")
    '<p>Find $T_{sb}$:</p>\\n<ul><li>a <code>x</code></li><li>b</li></ul>'
    >>> markdown_html("0. no\\n1. yes")
    '<ol start="0"><li>no</li><li>yes</li></ol>'
    """
    out = []
    for b in blocks(md):
        if b.kind in (BlockKind.BULLETS, BlockKind.NUMBERED):
            tag = "ul" if b.kind == BlockKind.BULLETS else "ol"
            start = f' start="{b.start}"' if b.kind == BlockKind.NUMBERED and b.start != 1 else ""
            out.append(f"<{tag}{start}>" + "".join(f"<li>{inline_html(item, math)}</li>" for item in b.body) + f"</{tag}>")
        elif b.kind == BlockKind.TABLE:
            head, *rows = b.body
            table = (f"<table {table_attrs}><thead><tr>"
                     + "".join(f"<th>{inline_html(c, math)}</th>" for c in head) + "</tr></thead><tbody>")
            table += "".join("<tr>" + "".join(f"<td>{inline_html(c, math)}</td>" for c in r) + "</tr>" for r in rows)
            out.append(table + "</tbody></table>")
        elif b.kind == BlockKind.MATH:
            out.append(f"<p>{math(b.body, True)}</p>")
        else:
            out.append(f"<p>{inline_html(b.body, math)}</p>")
    return "\n".join(out)


def steps_html(steps, math=mathml) -> str:
    """Worked steps as an ordered list: each title, then its display math."""
    items = "".join(f"<li>{inline_html(s.title, math)}: {math(s.latex, True)}</li>" for s in steps)
    return f'<ol class="steps">{items}</ol>' if items else ""
