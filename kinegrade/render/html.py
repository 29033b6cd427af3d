"""The statement dialect as HTML.

Math is left as ``$...$`` for MathJax (PrairieLearn renders it) with :func:`mathjax`, or
made into MathML here with :func:`mathml` (keys and feedback that must render offline).
Every text span is escaped: nothing in a statement, a step title or a student's answer
becomes markup.
"""

from __future__ import annotations

import html
import re
from functools import lru_cache

from ..problems.text import BlockKind, SpanKind, blocks, spans
from .plain import MATHCAL, script_letter

_PRIMED = re.compile(r"<msup><mi>([^<]{1,2})</mi><mi>&#x02032;</mi></msup>")


def escape(text) -> str:
    """Text as safe HTML (``&``, ``<``, ``>``, quotes escaped)."""
    return html.escape(str(text), quote=True)


def mathjax(tex: str, display: bool = False) -> str:
    """Math kept for MathJax, escaped for HTML only."""
    body = escape(tex)
    return f"$${body}$$" if display else f"${body}$"


@lru_cache(maxsize=8192)
def mathml(tex: str, display: bool = False) -> str:
    """LaTeX math as MathML (latex2mathml): no network, no MathJax needed (cached: a class's feedback repeats its math).

    The converter copies the text of ``\\text{...}`` into ``<mtext>`` unescaped, so its output is re-read and kept
    only when it is MathML from an allow-list (:func:`allowed_mathml`); otherwise the math is shown as escaped code.

    Examples
    --------
    >>> mathml("x_1")
    '<math xmlns="http://www.w3.org/1998/Math/MathML" display="inline"><mrow><msub><mi>x</mi><mn>1</mn></msub></mrow></math>'
    >>> mathml(r"\\text{<meta http-equiv=refresh>}")
    '<code>\\\\text{&lt;meta http-equiv=refresh&gt;}</code>'
    """
    from latex2mathml.converter import convert

    # Script letters as their Unicode characters (Chromium draws mathvariant="script" upright), and a prime on a
    # letter as one <mi> (a prime in a superscript is raised twice, and read as an accent: 𝒱′ looked like V́).
    body = MATHCAL.sub(lambda m: script_letter(m.group(1)), tex.replace(r"\,", " ").replace(r"\quad", r"\;\;"))
    try:
        return allowed_mathml(_PRIMED.sub(r"<mi>\1&#x02032;</mi>", convert(body, display="block" if display else "inline")))
    except ValueError:
        return f"<code>{escape(tex)}</code>"


#: MathML elements a page may hold (presentation MathML only: no links, no foreign content).
MATHML_ELEMENTS = frozenset(
    "math mrow mi mn mo ms mtext mspace mfrac msqrt mroot msub msup msubsup munder mover munderover mtable mtr mtd "
    "mlabeledtr mstyle mpadded mphantom menclose merror mmultiscripts mprescripts none semantics".split())
#: Their attributes that may be kept (layout and font only: no href, no event handlers, no style, no colour).
MATHML_ATTRIBUTES = frozenset(
    "xmlns display mathvariant stretchy fence separator lspace rspace accent accentunder columnalign rowalign "
    "columnspacing rowspacing columnlines rowlines frame framespacing linethickness width height depth minsize "
    "maxsize movablelimits symmetric largeop form notation displaystyle scriptlevel bevelled align".split())


def allowed_mathml(markup: str) -> str:
    """``markup`` re-serialised when it is well-formed MathML from the allow-list; ValueError otherwise.

    Text and attribute values are escaped again; numeric character references are kept as written.

    Examples
    --------
    >>> allowed_mathml('<math display="inline"><mi>x</mi><mspace width="1em" /></math>')
    '<math display="inline"><mi>x</mi><mspace width="1em" /></math>'
    >>> allowed_mathml('<math><mtext><b>Total: 26 / 26</b></mtext></math>')
    Traceback (most recent call last):
    ...
    ValueError: MathML: element <b> is not allowed
    """
    from html.parser import HTMLParser

    out, stack = [], []

    def start(tag, attrs, empty):
        if tag not in MATHML_ELEMENTS or (tag == "math") != (not stack):
            raise ValueError(f"MathML: element <{tag}> is not allowed" + (" here" if tag in MATHML_ELEMENTS else ""))
        kept = []
        for name, value in attrs:
            if name not in MATHML_ATTRIBUTES or value is None:
                raise ValueError(f"MathML: attribute {name!r} on <{tag}> is not allowed")
            kept.append(f' {name}="{escape(value)}"')
        out.append(f"<{tag}{''.join(kept)}{' /' if empty else ''}>")
        if not empty:
            stack.append(tag)

    class Reader(HTMLParser):
        def handle_starttag(self, tag, attrs):
            start(tag, attrs, False)

        def handle_startendtag(self, tag, attrs):
            start(tag, attrs, True)

        def handle_endtag(self, tag):
            if not stack or stack[-1] != tag:
                raise ValueError(f"MathML: </{tag}> closes nothing open")
            stack.pop()
            out.append(f"</{tag}>")

        def handle_data(self, data):
            if not stack:
                raise ValueError("MathML: text outside <math>")
            out.append(html.escape(data, quote=False))

        def handle_charref(self, name):
            if not stack or not (name[:1] in "xX" and all(c in "0123456789abcdefABCDEF" for c in name[1:])
                                 or name.isdigit()):
                raise ValueError(f"MathML: character reference {name!r} is not allowed")
            out.append(f"&#{name};")

        def handle_entityref(self, name):
            raise ValueError(f"MathML: entity &{name}; is not allowed")

        def unknown_decl(self, data):
            raise ValueError("MathML: declarations are not allowed")

        handle_decl = handle_pi = handle_comment = unknown_decl

    reader = Reader(convert_charrefs=False)
    reader.feed(markup)
    reader.close()
    if stack or not out:
        raise ValueError("MathML: an element is left open")
    return "".join(out)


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


_SEPARATOR = re.compile(r",?\\(?:quad|qquad|;|\ )\s*")


def display_pieces(tex: str) -> list:
    r"""A display's top-level pieces, split where it separates them (``,\ ``, ``\quad``) outside braces and
    environments: "T = [4×4], [Ad_T] = [6×6]" is two pieces, each of which fits a printed page.

    Examples
    --------
    >>> display_pieces(r"a = 1,\ b = \begin{bmatrix} 1 & 2 \end{bmatrix}")
    ['a = 1', 'b = \\begin{bmatrix} 1 & 2 \\end{bmatrix}']
    >>> display_pieces(r"x_{a,\ b} = 1")
    ['x_{a,\\ b} = 1']
    """
    pieces, depth, start, k = [], 0, 0, 0
    while k < len(tex):
        if tex.startswith("\\begin{", k):
            depth += 1
        elif tex.startswith("\\end{", k):
            depth -= 1
        elif tex[k] == "{" and not tex.startswith("\\{", k - 1):
            depth += 1
        elif tex[k] == "}" and tex[k - 1:k] != "\\":
            depth -= 1
        m = _SEPARATOR.match(tex, k) if depth == 0 and tex[k] in ",\\" else None
        if m and m.end() > k and (tex[k] == "," or not tex.startswith("\\\\", k)):
            if tex[start:k].strip():
                pieces.append(tex[start:k].strip())
            start = k = m.end()
            continue
        k += 1
    rest = tex[start:].strip()
    return pieces + [rest] if rest else pieces


def steps_html(steps, math=mathml) -> str:
    """Worked steps as an ordered list: each title, then its display math, a block per top-level piece (they wrap
    side by side on a wide screen and stack on a printed page, so a 6×6 matrix beside a 4×4 one is never cut)."""
    items = "".join(f"<li>{inline_html(s.title, math)}: <div class=\"eqs\">{''.join(math(x, True) for x in display_pieces(s.latex))}</div></li>"
                    for s in steps)
    return f'<ol class="steps">{items}</ol>' if items else ""
