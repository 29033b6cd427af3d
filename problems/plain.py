"""Plain values: what every model object's ``to_dict`` holds (JSON-safe) and the read-only 2-D arrays answers are."""

from __future__ import annotations

import math
from enum import StrEnum

import numpy as np


def plain(x):
    """JSON-safe plain Python: arrays → nested lists of float, numpy scalars → float/int, enums → str.

    Examples
    --------
    >>> plain({"a": np.array([[1.0], [-0.0]]), "b": np.int64(2)})
    {'a': [[1.0], [0.0]], 'b': 2}
    """
    if isinstance(x, StrEnum):
        return x.value
    if isinstance(x, np.ndarray):
        return plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        v = float(x)
        if not math.isfinite(v):
            raise ValueError(f"refusing to serialize a non-finite number {v!r}")
        return 0.0 if v == 0 else v
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, bool) or x is None or isinstance(x, (int, str)):
        return x
    if isinstance(x, dict):
        return {str(k): plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if hasattr(x, "to_dict"):
        return x.to_dict()
    raise TypeError(f"cannot serialize {type(x).__name__}")


def array2d(x) -> np.ndarray:
    """A read-only 2-D float array; vectors become (n, 1) columns.

    Examples
    --------
    >>> array2d([1, 2]).shape, array2d(3).shape, array2d([1, 2]).flags.writeable
    ((2, 1), (1, 1), False)
    """
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(-1, 1)
    a = a + 0.0
    a.setflags(write=False)
    return a
