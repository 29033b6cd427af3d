"""The statement dialect as CommonMark with ``$`` math, for Jupyter notebooks and ``.md`` files.

The dialect is close to Markdown already; this writer re-emits what the one reader
found, so Jupyter and GitHub see exactly the blocks the HTML and LaTeX writers see:
text spans are escaped (no stray emphasis or HTML), tables get their rule row,
numbered lists keep their first number.
"""

from __future__ import annotations

import re

from ..problems.text import BlockKind, SpanKind, blocks, spans

_SPECIAL = re.compile(r"([\\`*_\[\]<>|])")


def text(s: str) -> str:
    """Plain text with Markdown's special characters escaped.

    Examples
    --------
    >>> text("x_b and <b>")
    'x\\\\_b and \\\\<b\\\\>'
    """
    return _SPECIAL.sub(r"\\\1", s)


def inline_markdown(s: str) -> str:
    out = []
    for sp in spans(s):
        if sp.kind == SpanKind.TEXT:
            out.append(text(sp.text))
        elif sp.kind == SpanKind.MATH:
            out.append(f"${sp.text}$")
        elif sp.kind == SpanKind.DISPLAY_MATH:
            out.append(f"$${sp.text}$$")
        elif sp.kind == SpanKind.CODE:
            out.append(f"`{sp.text}`")
        elif sp.kind == SpanKind.STRONG:
            out.append(f"**{text(sp.text)}**")
        else:
            out.append(f"*{text(sp.text)}*")
    return "".join(out)


def markdown_text(md: str) -> str:
    """A statement as Markdown.

    Examples
    --------
    >>> markdown_text("| a | b |\\n|---|---|\\n| 1 | $x$ |")
    '| a | b |\\n|---|---|\\n| 1 | $x$ |'
    """
    out = []
    for b in blocks(md):
        if b.kind == BlockKind.BULLETS:
            out.append("\n".join(f"- {inline_markdown(i)}" for i in b.body))
        elif b.kind == BlockKind.NUMBERED:
            out.append("\n".join(f"{b.start + k}. {inline_markdown(i)}" for k, i in enumerate(b.body)))
        elif b.kind == BlockKind.TABLE:
            head, *rows = b.body
            lines = ["| " + " | ".join(inline_markdown(c) for c in head) + " |", "|" + "---|" * len(head)]
            lines += ["| " + " | ".join(inline_markdown(c) for c in r) + " |" for r in rows]
            out.append("\n".join(lines))
        elif b.kind == BlockKind.MATH:
            out.append(f"$${b.body}$$")
        else:
            out.append(inline_markdown(b.body))
    return "\n\n".join(out)


def steps_markdown(steps) -> str:
    """Worked steps as a numbered list: each title, then its display math."""
    return "\n".join(f"{k}. {inline_markdown(s.title)}: $${s.latex}$$" for k, s in enumerate(steps, 1))
