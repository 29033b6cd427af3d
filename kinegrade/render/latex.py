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


def fit(tex: str) -> str:
    """Display math that never overflows the line."""
    return r"\[\adjustbox{max width=\linewidth}{$\displaystyle " + tex + r"$}\]"


def _wide(tex: str) -> bool:
    return "begin{bmatrix}" in tex or len(tex) > 60


def inline_latex(s: str) -> str:
    """One line of the dialect as LaTeX."""
    out = []
    for sp in spans(s):
        if sp.kind == SpanKind.TEXT:
            out.append(text(sp.text))
        elif sp.kind == SpanKind.MATH:
            out.append(fit(sp.text) if _wide(sp.text) else f"${sp.text}$")
        elif sp.kind == SpanKind.DISPLAY_MATH:
            out.append(fit(sp.text))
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


def points(x: float) -> str:
    """Points as printed: whole numbers bare, else at most one decimal.

    Examples
    --------
    >>> points(5), points(2.5), points(1.66667)
    ('5', '2.5', '1.7')
    """
    return re.sub(r"\.0$", "", f"{x:.1f}")
