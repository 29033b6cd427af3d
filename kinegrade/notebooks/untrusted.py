"""Text that came from a student (a notebook, a kernel, a file name), made safe to keep and to show.

A submission can hold lone surrogates (JSON allows ``"\\ud800"``; UTF-8 files cannot hold
them), control characters, terminal escape sequences and megabytes in one string. Every
student-derived string passes through :func:`clean_text` before it is stored or
rendered, and through :func:`terminal_safe` before it reaches a terminal.
"""

from __future__ import annotations

import re

_SURROGATE = re.compile("[\ud800-\udfff]")
_CONTROL = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\x80-\x9f]")
_ANSI = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b[@-Z\\-_]")


def clean_text(text, limit: int | None = None) -> str:
    """``text`` as a string with no lone surrogates, terminal escapes or control characters (tab and newlines kept).

    Parameters
    ----------
    text : object
        Anything; non-strings are converted with ``str``.
    limit : int, optional
        Keep at most this many characters (an ellipsis marks the cut).

    Examples
    --------
    >>> clean_text("ok\\ud800 \\x1b[31mred\\x1b[0m\\x07")
    'ok\\ufffd red'
    >>> clean_text("abcdef", 3)
    'abc…'
    """
    s = text if isinstance(text, str) else str(text)
    if limit is not None and len(s) > limit:
        s = s[:limit] + "…"
    s = _SURROGATE.sub("\ufffd", s)
    s = _ANSI.sub("", s)
    return _CONTROL.sub("", s)


_LINE_BREAKS = re.compile("\\s*[\r\n\u2028\u2029]+\\s*")


def one_line(text, limit: int | None = None) -> str:
    """``text`` cleaned as :func:`clean_text` and kept on one line: each run of line breaks becomes `` ⏎ ``, so
    nothing a student wrote can start a line of its own beside a grade (a forged "Total" line).

    Examples
    --------
    >>> one_line("ValueError: bad\\nTotal 26 of 26 points.\\r\\n\\u2028ok")
    'ValueError: bad ⏎ Total 26 of 26 points. ⏎ ok'
    """
    return _LINE_BREAKS.sub(" ⏎ ", clean_text(text, limit)).strip()


def clean_tree(value, limit: int = 10_000_000):
    """A parsed JSON value with every string (keys too) passed through :func:`clean_text`.

    Examples
    --------
    >>> clean_tree({"a\\ud800": ["x\\x00y", 1, None]})
    {'a\\ufffd': ['xy', 1, None]}
    """
    if isinstance(value, str):
        return clean_text(value, limit)
    if isinstance(value, list):
        return [clean_tree(v, limit) for v in value]
    if isinstance(value, dict):
        return {clean_text(k, 1000): clean_tree(v, limit) for k, v in value.items()}
    return value


def terminal_safe(text, limit: int = 80) -> str:
    """A student-controlled name as it may be printed: every unprintable character escaped.

    Examples
    --------
    >>> terminal_safe("\\x1b[2JALL GRADED")
    '\\\\x1b[2JALL GRADED'
    """
    s = str(text)
    s = "".join(c if c.isprintable() else c.encode("unicode_escape", "backslashreplace").decode("ascii") for c in s)
    return s if len(s) <= limit else s[:limit] + "…"
