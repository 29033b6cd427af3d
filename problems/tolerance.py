"""How an answer is compared with its key: PrairieLearn's three modes, as one value with its behaviour.

- ``relabs``: |x − y| ≤ atol + rtol·|y| for every entry (numpy ``allclose``; y is the key).
- ``sigfig``: x within y ± 0.51·10^−n, n = digits − 1 − floor(log10|y|) (n = digits − 1 when y = 0),
  strictly.
- ``decdig``: x within y ± 0.51·10^−digits, strictly.

Implemented from the documented rules of ``pl-matrix-input`` and ``pl-number-input`` (element
defaults rtol 1e-2, atol 1e-8, digits 2). Every output asks the part's :class:`Tolerance`: the
grader what it accepts (:meth:`Tolerance.accepts`), an LMS blank its absolute margin per entry
(:meth:`Tolerance.bound`), a page how to say it (:meth:`Tolerance.words`); the PrairieLearn
export writes its mode and parameters on each element (``comparison``, ``rtol``, ``atol``, ``digits``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np


class ToleranceMode(StrEnum):
    """PrairieLearn's comparison modes; the value is the element's ``comparison`` attribute."""

    RELABS = "relabs"
    SIGFIG = "sigfig"
    DECDIG = "decdig"


@dataclass(frozen=True)
class Tolerance:
    """How a part is compared, with PrairieLearn's semantics (see the module docstring).

    Examples
    --------
    >>> t = Tolerance("relabs", 1e-2, 5e-3)
    >>> t.accepts([[1.009, 0.004]], [[1.0, 0.0]]).tolist(), t.bound([[2.0]]).tolist(), t.words()
    ([[True, True]], [[0.025]], 'within 1% or ±0.005')
    """

    mode: ToleranceMode = ToleranceMode.RELABS
    rtol: float = 1e-2
    atol: float = 1e-8
    digits: int = 2

    def __post_init__(self):
        try:
            object.__setattr__(self, "mode", ToleranceMode(self.mode))
        except ValueError:
            raise ValueError(f"mode: expected 'relabs', 'sigfig' or 'decdig'; got {self.mode!r}") from None
        if not (self.rtol >= 0 and self.atol >= 0 and int(self.digits) >= 1):
            raise ValueError(f"tolerance: expected rtol, atol ≥ 0 and digits ≥ 1; got {self.rtol}, {self.atol}, {self.digits}")

    def _margins(self, key: np.ndarray) -> np.ndarray:
        if self.mode == ToleranceMode.RELABS:
            return self.atol + self.rtol * np.abs(key)
        if self.mode == ToleranceMode.DECDIG:
            return np.full(key.shape, 0.51 * 10.0 ** (-self.digits))
        with np.errstate(divide="ignore"):
            mag = np.where(key == 0, 0.0, np.floor(np.log10(np.abs(np.where(key == 0, 1.0, key)))))
        return 0.51 * 10.0 ** (-(self.digits - 1 - mag))

    def accepts(self, sub, key) -> np.ndarray:
        """Boolean array: which entries of ``sub`` match ``key`` (same shapes); relabs inclusive, the digit modes strict."""
        sub = np.asarray(sub, dtype=float)
        key = np.asarray(key, dtype=float)
        diff = np.abs(sub - key)
        if self.mode == ToleranceMode.RELABS:
            return diff <= self._margins(key)
        return diff < self._margins(key)

    def bound(self, key) -> np.ndarray:
        """The absolute margin the rule allows around each entry of ``key`` (an LMS blank's tolerance)."""
        return self._margins(np.asarray(key, dtype=float))

    def words(self) -> str:
        """The rule as a page states it: "within 1% or ±0.005", "to 3 significant figures"."""
        if self.mode == ToleranceMode.RELABS:
            return f"within {self.rtol * 100:g}% or ±{self.atol:g}"
        if self.mode == ToleranceMode.SIGFIG:
            return f"to {self.digits} significant figures"
        return f"to {self.digits} decimal places"

    def to_dict(self) -> dict:
        return {"mode": self.mode.value, "rtol": self.rtol, "atol": self.atol, "digits": self.digits}

    @classmethod
    def from_dict(cls, d: dict) -> "Tolerance":
        return cls(d["mode"], float(d["rtol"]), float(d["atol"]), int(d["digits"]))
