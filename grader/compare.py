"""Comparisons with PrairieLearn's semantics (pl-matrix-input, pl-number-input).

The rules themselves belong to the part's :class:`~kinegrade.problems.tolerance.Tolerance`
(``relabs``, ``sigfig``, ``decdig``; element defaults rtol 1e-2, atol 1e-8, digits 2); this is the
grader's spelling of them for loose arguments.
"""

from __future__ import annotations

import numpy as np

from ..problems.tolerance import Tolerance


def entries_ok(sub, key, mode="relabs", rtol=1e-2, atol=1e-8, digits=2) -> np.ndarray:
    """Boolean array: which entries of ``sub`` match ``key`` (same shapes).

    Examples
    --------
    >>> entries_ok([[1.009, 0.0]], [[1.0, 1e-9]]).tolist()
    [[True, True]]
    >>> entries_ok([[3.14]], [[3.14159]], "sigfig", digits=3).tolist(), entries_ok([[3.15]], [[3.14159]], "sigfig", digits=3).tolist()
    ([[True]], [[False]])
    """
    return Tolerance(mode, rtol, atol, digits).accepts(sub, key)
