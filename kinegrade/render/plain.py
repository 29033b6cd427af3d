"""The statement dialect as plain text: math spans written with Unicode letters, sub- and superscripts.

For the places that cannot typeset math: a screen reader's ``aria-label``, a line a notebook prints,
a feedback list entry. ``(a) $\\theta^1$`` reads "(a) θ¹", ``${}^0T_{3}$`` "⁰T₃", ``$\\mathcal V_b'$`` "𝒱_b′".

numpy-free (the PrairieLearn runtime ships this module).
"""

from __future__ import annotations

import re

from ..problems.text import SpanKind, spans

_SYMBOLS = {
    r"\theta": "θ", r"\omega": "ω", r"\tau": "τ", r"\alpha": "α", r"\phi": "φ", r"\sigma": "σ", r"\pi": "π",
    r"\epsilon": "ε", r"\dagger": "†", r"\det": "det", r"\max": "max", r"\min": "min", r"\times": "×", r"\cdot": "·",
    r"\infty": "∞", r"\Delta": "Δ", r"\|": "‖", r"\;": " ", r"\,": " ", r"\ ": " ", r"\quad": " ",
}
#: Script capitals Unicode keeps outside the Mathematical Alphanumeric block (its holes there).
_SCRIPT_HOLES = {"B": "ℬ", "E": "ℰ", "F": "ℱ", "H": "ℋ", "I": "ℐ", "L": "ℒ", "M": "ℳ", "R": "ℛ"}
MATHCAL = re.compile(r"\\mathcal\s*\{?([A-Z])\}?")


def script_letter(c: str) -> str:
    """The Unicode script capital of ``c`` (what ``\\mathcal`` draws): ``script_letter("V") == "𝒱"``."""
    return _SCRIPT_HOLES.get(c) or chr(0x1D49C + ord(c) - ord("A"))
_SUPER = dict(zip("0123456789+-=()ni", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁼⁽⁾ⁿⁱ"))
_SUB = dict(zip("0123456789+-=()aehijklmnoprstuvx", "₀₁₂₃₄₅₆₇₈₉₊₋₌₍₎ₐₑₕᵢⱼₖₗₘₙₒₚᵣₛₜᵤᵥₓ"))
_GROUP = r"(?:\{([^{}]*)\}|(\\[A-Za-z]+|.))"


def _script(body: str, table: dict, mark: str) -> str:
    """``body`` in Unicode sub/superscripts when every character has one, else ``_body`` / ``^body``."""
    if body and all(c in table for c in body):
        return "".join(table[c] for c in body)
    return f"{mark}{body}" if len(body) == 1 else f"{mark}({body})"


def plain_math(tex: str) -> str:
    """A math span as plain text.

    Examples
    --------
    >>> plain_math(r"\\theta^1"), plain_math(r"{}^0T_{3}"), plain_math(r"\\dot\\theta"), plain_math(r"\\mathcal V_b'")
    ('θ¹', '⁰T₃', 'θ̇', '𝒱_b′')
    >>> plain_math(r"J_s(\\theta)"), plain_math(r"v_{max}"), plain_math(r"[\\omega; v]")
    ('Jₛ(θ)', 'vₘₐₓ', '[ω; v]')
    """
    s = tex
    s = MATHCAL.sub(lambda m: script_letter(m.group(1)), s)
    s = re.sub(r"\\(?:mathrm|text|mathbf|operatorname)\s*\{([^{}]*)\}", r"\1", s)
    s = re.sub(r"\\dot\s*\{?(\\[A-Za-z]+|[A-Za-z])\}?", lambda m: _SYMBOLS.get(m.group(1), m.group(1)) + "\u0307", s)
    for k in sorted(_SYMBOLS, key=len, reverse=True):
        s = s.replace(k, _SYMBOLS[k])
    s = s.replace("{}", "")
    s = re.sub(r"\^" + _GROUP, lambda m: _script(m.group(1) if m.group(1) is not None else m.group(2), _SUPER, "^"), s)
    s = re.sub(r"_" + _GROUP, lambda m: _script(m.group(1) if m.group(1) is not None else m.group(2), _SUB, "_"), s)
    s = s.replace("'", "′").replace("\\", "")
    return re.sub(r"[{}]", "", s)


def plain_text(text: str) -> str:
    """One line of the dialect as plain text (math as :func:`plain_math`, code and emphasis as their text).

    Examples
    --------
    >>> plain_text("(a) $\\\\theta^1$ of **the** `arm`")
    '(a) θ¹ of the arm'
    """
    out = []
    for sp in spans(text):
        out.append(plain_math(sp.text) if sp.kind in (SpanKind.MATH, SpanKind.DISPLAY_MATH) else
                   plain_text(sp.text) if sp.kind == SpanKind.STRONG else sp.text)
    return " ".join("".join(out).split())
