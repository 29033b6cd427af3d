"""Reading what students type: matrices in PrairieLearn, MATLAB, numpy and plain forms.

Accepted forms (the result is always a 2-D float array):

- PrairieLearn / Python lists and JSON: ``[[0.1], [0.2]]``, ``[[1, 2], [3, 4]]``; a flat
  ``[0.1, 0.2]`` is one row (1×2), as in PrairieLearn.
- MATLAB: ``[0.1; 0.2]`` (a column), ``[1 2; 3 4]``, commas or spaces between entries; rows may also
  be on separate lines, as MATLAB reads them; a trailing ``'`` (or ``.'``) transposes, so ``[1 2 3]'`` is a column.
- numpy: ``array([[1, 2]])``, ``np.array(...)``, numpy's printed form ``[[1. 2.]\n [3. 4.]]``; or an
  array-like object passed directly.
- plain rows: lines of numbers separated by spaces or commas.
- a single number or expression: a 1×1 matrix.

Entries may be arithmetic on numbers: ``+ - * / ** ^``, parentheses, ``pi``, ``e``,
``sqrt``, ``sin``, ``cos``, ``tan``, ``atan2``, ``deg`` (degrees to radians), read by an
AST whitelist and never ``eval``. Anything else is a :class:`FormatError` that says
where the problem is; a format error is not a wrong answer.
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass

import numpy as np

MAX_LENGTH = 20_000
MAX_ENTRIES = 2_500
MAX_DEPTH = 40
MAX_ABS = 1e12


class FormatError(ValueError):
    """The submission could not be read as a matrix; ``str()`` says why and where."""


@dataclass(frozen=True)
class Parsed:
    """A parsed submission: the matrix and the form it was typed in."""

    value: np.ndarray
    form: str  # "python", "matlab", "numpy", "rows", "scalar", "array"


_FUNCTIONS = {
    "sqrt": (1, math.sqrt),
    "sin": (1, math.sin),
    "cos": (1, math.cos),
    "tan": (1, math.tan),
    "atan2": (2, math.atan2),
    "deg": (1, math.radians),
    "exp": (1, math.exp),
    "asin": (1, math.asin),
    "acos": (1, math.acos),
    "atan": (1, math.atan),
}
_CONSTANTS = {"pi": math.pi, "e": math.e}
_PLAIN_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\Z")  # unambiguous: linear on long digit runs
_PLAIN_TEXT = re.compile(r"[\d\s.,\[\]+\-eE]*\Z")
_TRANSLATE = str.maketrans({"\u2212": "-", "\u2013": "-", "\u00d7": "*", "\u00b7": "*", "\u00f7": "/", "\u03c0": "pi",
                            "\u2009": " ", "\u00a0": " ", "\t": " "})


def _finite(x: float, where: str) -> float:
    if isinstance(x, complex) or not math.isfinite(x):
        raise FormatError(f"{where}: the value is not a finite real number")
    if abs(x) > MAX_ABS:
        raise FormatError(f"{where}: the number {x:.3g} is too large")
    return float(x)


def _eval_node(node, where, depth=0):
    if depth > MAX_DEPTH:
        raise FormatError(f"{where}: the expression is nested too deeply")
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            kind = "a complex number" if isinstance(node.value, complex) else repr(node.value)[:40]
            raise FormatError(f"{where}: {kind} is not a real number")
        try:
            value = float(node.value)
        except OverflowError:
            raise FormatError(f"{where}: the number is too large") from None
        return _finite(value, where)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.UAdd, ast.USub)):
        v = _eval_node(node.operand, where, depth + 1)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
        a = _eval_node(node.left, where, depth + 1)
        b = _eval_node(node.right, where, depth + 1)
        try:
            if isinstance(node.op, ast.Add):
                r = a + b
            elif isinstance(node.op, ast.Sub):
                r = a - b
            elif isinstance(node.op, ast.Mult):
                r = a * b
            elif isinstance(node.op, ast.Div):
                r = a / b
            else:
                if abs(b) > 64 or (abs(a) > 1e6 and abs(b) > 2):
                    raise FormatError(f"{where}: the power is too large")
                r = a ** b
        except ZeroDivisionError:
            raise FormatError(f"{where}: division by zero") from None
        except OverflowError:
            raise FormatError(f"{where}: the number is too large") from None
        return _finite(r, where)
    if isinstance(node, ast.Name):
        if node.id in _CONSTANTS:
            return _CONSTANTS[node.id]
        raise FormatError(f"{where}: unknown name {node.id!r} (allowed: pi, e, {', '.join(_FUNCTIONS)})")
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        name = node.func.id
        if name not in _FUNCTIONS:
            raise FormatError(f"{where}: unknown function {name!r} (allowed: {', '.join(_FUNCTIONS)})")
        arity, fn = _FUNCTIONS[name]
        if len(node.args) != arity:
            raise FormatError(f"{where}: {name} takes {arity} argument{'s' if arity > 1 else ''}")
        args = [_eval_node(a, where, depth + 1) for a in node.args]
        try:
            return _finite(fn(*args), where)
        except (ValueError, OverflowError):
            raise FormatError(f"{where}: {name} of {', '.join(f'{a:g}' for a in args)} is not a real number") from None
    raise FormatError(f"{where}: only numbers and arithmetic (+ - * / ** , pi, sqrt, sin, ...) are allowed")


def evaluate(text: str, where: str = "entry") -> float:
    """One entry: a number or a whitelisted arithmetic expression.

    Examples
    --------
    >>> evaluate("sqrt(3)/2") == 3 ** 0.5 / 2, evaluate("deg(90)") == evaluate("pi/2")
    (True, True)
    """
    text = text.strip()
    if not text:
        raise FormatError(f"{where}: empty entry")
    if _PLAIN_NUMBER.match(text):
        return _finite(float(text), where)  # float() of digits never overflows: a huge one is inf, refused
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise FormatError(f"{where}: {text[:40]!r} is not a number or arithmetic expression") from None
    return _eval_node(tree.body, where)


def _split_top(text: str, sep: str) -> list:
    """Split on ``sep`` outside parentheses."""
    out, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch == "(":
            depth += 1
        elif ch == ")":
            depth -= 1
        elif ch == sep and depth == 0:
            out.append(text[start:i])
            start = i + 1
    out.append(text[start:])
    return out


def _split_spaces(row: str) -> list:
    """MATLAB's rule for entries separated by spaces: ``1 - 2`` is one entry, ``1 -2`` two."""
    tokens = row.split()
    out = []
    for k, tok in enumerate(tokens):
        if out:
            prev_end = out[-1][-1]
            binary_next = tok[0] in "+-" and len(tok) == 1
            if prev_end in "+-*/^(" or tok[0] in "*/^)" or binary_next or _open(out[-1]):
                out[-1] += " " + tok
                continue
        out.append(tok)
    return out


def _open(text: str) -> bool:
    return text.count("(") > text.count(")")


def _entries(row: str) -> list:
    """A row's entries: split on commas when there are any (empty entries kept, to be
    reported), else on spaces by MATLAB's rule."""
    return _split_top(row, ",") if "," in row else _split_spaces(row)


def _check_rows(rows, form):
    if not rows or all(len(r) == 0 for r in rows):
        raise FormatError("the matrix is empty")
    widths = [len(r) for r in rows]
    for k, w in enumerate(widths):
        if w != widths[0]:
            raise FormatError(f"rows 1 and {k + 1} have different numbers of entries ({widths[0]} and {w})")
    if widths[0] == 0:
        raise FormatError("the matrix is empty")
    return Parsed(np.array(rows, dtype=float), form)


def _matlab_rows(inner: str) -> list:
    """Rows split on ';' and, as MATLAB does inside brackets, on line breaks ('...' continues a line)."""
    rows = []
    for part in _split_top(inner, ";"):
        lines = part.split("\n")
        merged = []
        for ln in lines:
            if merged and merged[-1].rstrip().endswith("..."):
                merged[-1] = merged[-1].rstrip()[:-3] + " " + ln
            else:
                merged.append(ln)
        rows += merged
    if len(rows) > 1:
        rows = [r for r in rows if r.strip()] or rows[:1]  # blank lines and a trailing ';' are not rows
    return rows


#: numpy's printed form of a 2-D array: rows in brackets, entries separated by spaces, no commas.
_NUMPY_PRINTED = re.compile(r"\[\s*(?:\[[^\[\],]*\]\s*)+\]")


def _parse_numpy_printed(text: str) -> Parsed:
    """``[[1. 2.]\n [3. 4.]]`` as print(np.array(...)) shows it."""
    rows = []
    for i, row in enumerate(re.findall(r"\[([^\[\]]*)\]", text[1:-1])):
        rows.append([evaluate(e, f"row {i + 1}, entry {j + 1}") for j, e in enumerate(_split_spaces(row))])
    return _check_rows(rows, "numpy")


def _parse_matlab(inner: str) -> Parsed:
    raw = _matlab_rows(inner)
    rows = []
    for i, row in enumerate(raw):
        entries = _entries(row)
        vals = []
        for j, e in enumerate(entries):
            if not e.strip():
                raise FormatError(f"row {i + 1}, entry {j + 1}: empty entry")
            vals.append(evaluate(e, f"row {i + 1}, entry {j + 1}"))
        rows.append(vals)
    return _check_rows(rows, "matlab")


def _parse_nested(text: str, form: str) -> Parsed:
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval").body
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise FormatError("the brackets or commas do not form a list of rows (e.g. [[1, 2], [3, 4]])") from None
    if not isinstance(tree, (ast.List, ast.Tuple)):
        raise FormatError("expected a list of rows such as [[1, 2], [3, 4]]")
    if not tree.elts:
        raise FormatError("the matrix is empty")
    if all(not isinstance(e, (ast.List, ast.Tuple)) for e in tree.elts):
        return _check_rows([[_eval_node(e, f"entry {j + 1}") for j, e in enumerate(tree.elts)]], form)
    rows = []
    for i, row in enumerate(tree.elts):
        if not isinstance(row, (ast.List, ast.Tuple)):
            raise FormatError(f"row {i + 1} is not a list; mix of rows and numbers")
        vals = []
        for j, e in enumerate(row.elts):
            if isinstance(e, (ast.List, ast.Tuple)):
                raise FormatError(f"row {i + 1}, entry {j + 1}: a list inside a row (only 2-D matrices are answers)")
            vals.append(_eval_node(e, f"row {i + 1}, entry {j + 1}"))
        rows.append(vals)
    return _check_rows(rows, form)


def _fast_plain(text: str):
    """Plain numbers in brackets, commas and semicolons: float() without the AST."""
    if not _PLAIN_TEXT.match(text):
        return None
    s = text.strip()
    if s.startswith("[[") and s.endswith("]]"):
        body = s[2:-2]
        rows = re.split(r"\]\s*,\s*\[", body)
        try:
            vals = [[float(x) for x in r.split(",")] for r in rows]
        except ValueError:
            return None
        if any(len(v) != len(vals[0]) for v in vals):
            return None
        arr = np.array(vals, dtype=float)
        if not np.isfinite(arr).all() or np.abs(arr).max() > MAX_ABS:
            return None  # the checked path words the error
        return Parsed(arr, "python")
    return None


def parse_matrix(submission) -> Parsed:
    """A submission (a string as typed, or an array-like) as a 2-D float array.

    Raises
    ------
    FormatError
        Empty, ragged, non-numeric, NaN/inf, complex, too long or too deeply nested input.

    Examples
    --------
    >>> parse_matrix("[0.1; 0.2]").value.shape, parse_matrix("[[0.1], [0.2]]").value.shape
    ((2, 1), (2, 1))
    >>> parse_matrix("[1 -2; 3 - 1 4]").value.tolist()
    [[1.0, -2.0], [2.0, 4.0]]
    >>> parse_matrix("[0.1, 0.2]").value.shape   # one bracket pair: a row, as PrairieLearn reads it
    (1, 2)
    >>> parse_matrix("[-4 -3 0]'").value.shape   # MATLAB's transpose
    (3, 1)
    """
    if not isinstance(submission, str):
        return _parse_array(submission)
    text = submission.translate(_TRANSLATE).strip()
    if not text:
        raise FormatError("the answer is empty")
    if len(text) > MAX_LENGTH:
        raise FormatError(f"the answer is too long ({len(text)} characters; at most {MAX_LENGTH})")
    if text.count("[") > MAX_ENTRIES or text.count("(") > MAX_ENTRIES:
        raise FormatError("the answer has too many brackets")
    depth = 0
    for ch in text:
        if ch in "[(":
            depth += 1
        elif ch in "])":
            depth -= 1
        if depth > MAX_DEPTH:
            raise FormatError("the brackets are nested too deeply")
        if depth < 0:
            raise FormatError("a closing bracket has no opening bracket")
    if depth != 0:
        raise FormatError("a bracket is not closed")
    body = text[:-2] if text.endswith(".'") else text[:-1] if text.endswith("'") else None
    if body is not None and re.fullmatch(r"\[[^\[\]]*\]", body.rstrip()):
        return Parsed(parse_matrix(body).value.T, "matlab")  # MATLAB's transpose: [1 2 3]' is a column
    fast = _fast_plain(text)
    if fast is not None:
        return fast
    m = re.fullmatch(r"(?:np\.|numpy\.)?(?:array|matrix)\((.*)\)", text, flags=re.S)
    if m:
        inner = re.sub(r",\s*dtype\s*=\s*[\w.]+\s*$", "", m.group(1).strip())
        return Parsed(_parse_nested(inner, "numpy").value, "numpy")
    if text.startswith("[") and text.endswith("]"):
        inner = text[1:-1]
        if "[" in inner:
            if ";" in inner:
                raise FormatError("semicolons cannot separate rows inside [[...]]; use [[1, 2], [3, 4]] or [1 2; 3 4]")
            if "," not in inner and _NUMPY_PRINTED.fullmatch(text):
                return _parse_numpy_printed(text)
            return _parse_nested(text, "python")
        if "]" in inner:
            raise FormatError("text outside the brackets")
        return _parse_matlab(inner)
    if "[" in text or "]" in text:
        raise FormatError("text outside the brackets (write the whole answer inside [ ])")
    lines = [ln for ln in text.replace(";", "\n").splitlines() if ln.strip()]
    if len(lines) == 1 and "," not in lines[0] and len(_split_spaces(lines[0])) == 1:
        return Parsed(np.array([[evaluate(lines[0], "the answer")]]), "scalar")
    rows = []
    for i, ln in enumerate(lines):
        rows.append([evaluate(e, f"row {i + 1}, entry {j + 1}") for j, e in enumerate(_entries(ln))])
    return _check_rows(rows, "rows")


def _parse_array(obj) -> Parsed:
    try:
        arr = np.asarray(obj)
    except Exception:
        raise FormatError(f"could not read a {type(obj).__name__} as a matrix (ragged rows or non-numeric entries)") from None
    if arr.dtype == object:
        raise FormatError("the array has ragged rows or non-numeric entries")
    if arr.dtype.kind == "c":
        raise FormatError("complex numbers are not allowed")
    if arr.dtype.kind not in "biuf":
        raise FormatError(f"expected numbers; got an array of {arr.dtype}")
    if arr.size == 0:
        raise FormatError("the matrix is empty")
    if arr.size > MAX_ENTRIES:
        raise FormatError(f"too many entries ({arr.size})")
    if arr.ndim > 2:
        raise FormatError(f"expected a 2-D matrix; got {arr.ndim} dimensions {arr.shape}")
    arr = arr.astype(float)
    if not np.isfinite(arr).all():
        raise FormatError("NaN or infinite entries")
    if np.abs(arr).max() > MAX_ABS:
        raise FormatError("an entry is too large")
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        arr = arr.reshape(1, -1)
    return Parsed(arr, "array")
