"""The statement dialect as LaTeX, for exams and keys.

Text is escaped for LaTeX; inline math stays inline; matrices and long formulas that
would overflow a line are set as display math scaled to the line width.
"""

from __future__ import annotations

import re

from ..problems.text import BlockKind, SpanKind, blocks, spans

_TEXT_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "#": r"\#", "_": r"\_", "{": r"\{", "}": r"\}",
                 "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "$": r"\$"}


def text(s: str) -> str:
    """Plain text escaped for LaTeX.

    Examples
    --------
    >>> text("50% of a_1 & {b}")
    '50\\\\% of a\\\\_1 \\\\& \\\\{b\\\\}'
    """
    out = "".join(_TEXT_ESCAPES.get(c, c) for c in s)
    return out.replace("\u03b8\u0307", r"\ensuremath{\dot\theta}").replace("\u0307", "")  # θ̇ is θ + a combining dot


def fit(tex: str, after: str = "") -> str:
    """Display math that never overflows the line; ``after`` (punctuation) is set inside it, so no line starts with it."""
    return r"\[\adjustbox{max width=\linewidth}{$\displaystyle " + tex + (r"\,\text{" + after + "}" if after else "") + r"$}\]"


_BMATRIX = re.compile(r"\\begin\{bmatrix\}(.*?)\\end\{bmatrix\}", re.S)
_PUNCTUATION = re.compile(r"^[.,;:?!)]+")


def inline_columns(tex: str) -> str:
    r"""Column vectors of up to 6 entries written as transposed rows, so a sentence keeps them inline.

    Examples
    --------
    >>> inline_columns(r"q = \begin{bmatrix} 1 \\ 0 \\ -2 \end{bmatrix}")
    'q = [1,\\ 0,\\ -2]^{T}'
    """
    def row(m):
        body = m.group(1)
        entries = [e.strip() for e in body.split(r"\\")]
        if "&" in body or len(entries) > 6:
            return m.group(0)
        return "[" + r",\ ".join(entries) + "]^{T}"
    return _BMATRIX.sub(row, tex)


def _wide(tex: str) -> bool:
    """A matrix of more than one row, or a formula longer than about a third of a line."""
    if any(r"\\" in m.group(1) for m in _BMATRIX.finditer(tex)):
        return True
    return len(re.sub(r"\\[A-Za-z]+|[{}&^_ ]", "", tex)) > 40


def inline_latex(s: str) -> str:
    """One line of the dialect as LaTeX: small vectors inline, matrices displayed with their punctuation."""
    out = []
    items = spans(s)
    skip = 0
    for k, sp in enumerate(items):
        if sp.kind == SpanKind.TEXT:
            out.append(text(sp.text[skip:]))
            skip = 0
            continue
        skip = 0
        if sp.kind in (SpanKind.MATH, SpanKind.DISPLAY_MATH):
            math = inline_columns(sp.text) if sp.kind == SpanKind.MATH else sp.text
            if sp.kind == SpanKind.MATH and not _wide(math):
                out.append(f"${math}$")
                continue
            nxt = items[k + 1] if k + 1 < len(items) and items[k + 1].kind == SpanKind.TEXT else None
            m = _PUNCTUATION.match(nxt.text) if nxt else None
            if m:
                skip = m.end() + (len(nxt.text[m.end():]) - len(nxt.text[m.end():].lstrip()))
            if out and out[-1].endswith(" "):
                out[-1] = out[-1].rstrip()
            out.append(fit(math, text(m.group(0)) if m else ""))
        elif sp.kind == SpanKind.CODE:
            out.append(r"\texttt{" + text(sp.text) + "}")
        elif sp.kind == SpanKind.STRONG:
            out.append(r"\textbf{" + text(sp.text) + "}")
        else:
            out.append(r"\emph{" + text(sp.text) + "}")
    return "".join(out)


def markdown_latex(md: str) -> str:
    """A statement (paragraphs, lists, tables, display math) as LaTeX.

    Examples
    --------
    >>> markdown_latex("Find $T_{sb}$ for `robot_1`:\\n\\n- a\\n- b")
    'Find $T_{sb}$ for \\\\texttt{robot\\\\_1}:\\n\\n\\\\begin{itemize}\\n\\\\item a\\n\\\\item b\\n\\\\end{itemize}'
    """
    out = []
    for b in blocks(md):
        if b.kind in (BlockKind.BULLETS, BlockKind.NUMBERED):
            env = "itemize" if b.kind == BlockKind.BULLETS else "enumerate"
            opt = f"\\setcounter{{enumi}}{{{b.start - 1}}}\n" if b.kind == BlockKind.NUMBERED and b.start != 1 else ""
            out.append(f"\\begin{{{env}}}\n{opt}" + "\n".join(r"\item " + inline_latex(item) for item in b.body) + f"\n\\end{{{env}}}")
        elif b.kind == BlockKind.TABLE:
            rows = " \\\\ \\hline\n".join(" & ".join(inline_latex(c) for c in r) for r in b.body)
            out.append("\\begin{center}\\small\\begin{tabular}{|" + "c|" * len(b.body[0]) + "}\\hline\n" + rows
                       + " \\\\ \\hline\n\\end{tabular}\\end{center}")
        elif b.kind == BlockKind.MATH:
            out.append(fit(b.body))
        else:
            out.append(inline_latex(b.body))
    return "\n\n".join(out)


def steps_latex(steps) -> str:
    """Worked steps as an enumerate list: each title, then its display math."""
    items = [r"\item " + inline_latex(s.title) + ": " + fit(s.latex) for s in steps]
    return "\\begin{enumerate}\n" + "\n".join(items) + "\n\\end{enumerate}" if items else ""
