"""Comparisons with PrairieLearn's semantics (pl-matrix-input, pl-number-input).

- ``relabs``: |x − y| ≤ atol + rtol·|y| for every entry (numpy ``allclose``; y is the key).
- ``sigfig``: x within y ± 0.51·10^−n, n = digits − 1 − floor(log10|y|) (n = digits − 1 when y = 0),
  strictly.
- ``decdig``: x within y ± 0.51·10^−digits, strictly.

Implemented from the documented rules; the element defaults are rtol 1e-2, atol 1e-8, digits 2.
"""

from __future__ import annotations

import numpy as np


def entries_ok(sub, key, mode="relabs", rtol=1e-2, atol=1e-8, digits=2) -> np.ndarray:
    """Boolean array: which entries of ``sub`` match ``key`` (same shapes).

    Examples
    --------
    >>> entries_ok([[1.009, 0.0]], [[1.0, 1e-9]]).tolist()
    [[True, True]]
    >>> entries_ok([[3.14]], [[3.14159]], "sigfig", digits=3).tolist(), entries_ok([[3.15]], [[3.14159]], "sigfig", digits=3).tolist()
    ([[True]], [[False]])
    """
    sub = np.asarray(sub, dtype=float)
    key = np.asarray(key, dtype=float)
    diff = np.abs(sub - key)
    if mode == "relabs":
        return diff <= atol + rtol * np.abs(key)
    if mode == "sigfig":
        with np.errstate(divide="ignore"):
            mag = np.where(key == 0, 0.0, np.floor(np.log10(np.abs(np.where(key == 0, 1.0, key)))))
        n = digits - 1 - mag
        return diff < 0.51 * 10.0 ** (-n)
    if mode == "decdig":
        return diff < 0.51 * 10.0 ** (-digits)
    raise ValueError(f"mode: expected 'relabs', 'sigfig' or 'decdig'; got {mode!r}")


def values_ok(value, answer, tol) -> np.ndarray:
    """:func:`entries_ok` for a prepared tolerance tuple ``(mode, rtol, atol, digits)``."""
    mode, rtol, atol, digits = tol
    return entries_ok(value, answer, mode, rtol, atol, digits)
