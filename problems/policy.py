"""A course's grading policy for a problem: credit for named mistakes, tolerances, points per part.

A spec's ``[grading]`` table (for every problem) and each ``[problems.grading]`` (over it) say:

- ``credit``: the share of a part's points a diagnosis earns (``transposed = 0.5``; the names are
  :data:`~kinegrade.problems.diagnoses.MISTAKE_CODES`);
- ``tolerance``: how numbers are compared, for the whole problem (``{ rtol = 0.02, atol = 0.01 }``,
  ``{ sigfig = 3 }`` or ``{ decdig = 2 }``) or per part (``{ T_sb = { sigfig = 3 } }``); counts and
  choices stay exact;
- ``parts``: points per part (``{ T_sb = 6, T_bs = 4 }``, summing to the problem's points).

:meth:`GradingPolicy.apply` gives an instance its points, tolerances and credit; every output takes its
instances through it (:meth:`kinegrade.problems.spec.ProblemSpec.instance`, and the PrairieLearn runtime
from the policy exported into ``server.py``), so the same answers earn the same score everywhere.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace

from .diagnoses import check_credit
from .model import Kind
from .tolerance import Tolerance, ToleranceMode

TABLE_KEYS = ("credit", "tolerance", "parts")
TOLERANCE_KEYS = ("rtol", "atol", "sigfig", "decdig")
EVERY_PART = "*"


def tolerance_overlay(where: str, table) -> dict:
    """A tolerance table checked: ``{rtol, atol}`` (either or both), ``{sigfig = n}`` or ``{decdig = n}``.

    Examples
    --------
    >>> tolerance_overlay("tolerance", {"sigfig": 3}), tolerance_overlay("tolerance", {"rtol": 0.02})
    ({'mode': 'sigfig', 'digits': 3}, {'mode': 'relabs', 'rtol': 0.02})
    """
    if not isinstance(table, dict) or not table:
        raise ValueError(f"{where}: expected a table such as {{ rtol = 0.02, atol = 0.01 }}, {{ sigfig = 3 }} or "
                         f"{{ decdig = 2 }}; got {table!r}")
    bad = sorted(set(table) - set(TOLERANCE_KEYS))
    if bad:
        raise ValueError(f"{where}.{bad[0]}: not a tolerance (expected rtol and atol, sigfig, or decdig)")
    digits = [k for k in ("sigfig", "decdig") if k in table]
    if len(digits) > 1 or (digits and set(table) & {"rtol", "atol"}):
        raise ValueError(f"{where}: give rtol and atol, or sigfig, or decdig (one comparison); got {sorted(table)}")
    if digits:
        n = table[digits[0]]
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 10:
            raise ValueError(f"{where}.{digits[0]}: expected a whole number of digits from 1 to 10; got {n!r}")
        return {"mode": digits[0], "digits": n}
    out = {"mode": "relabs"}
    for k in ("rtol", "atol"):
        if k in table:
            v = table[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1:
                raise ValueError(f"{where}.{k}: expected a number from 0 to 1 (exclusive); got {v!r}")
            out[k] = float(v)
    return out


def _apply_overlay(tol: Tolerance, overlay: dict) -> Tolerance:
    mode = ToleranceMode(overlay["mode"])
    if mode == ToleranceMode.RELABS:
        base = tol if tol.mode == ToleranceMode.RELABS else Tolerance()
        return Tolerance(mode, overlay.get("rtol", base.rtol), overlay.get("atol", base.atol), tol.digits)
    return Tolerance(mode, tol.rtol, tol.atol, overlay["digits"])


@dataclass(frozen=True)
class GradingPolicy:
    """One problem's policy (empty: the problem type's own tolerances, even shares, no credit for mistakes).

    ``tolerance`` maps a part name, or ``"*"`` for every part, to a checked overlay (:func:`tolerance_overlay`).

    Examples
    --------
    >>> from kinegrade.problems import generate
    >>> p = GradingPolicy({"transposed": 0.5}, {"*": {"mode": "sigfig", "digits": 3}}, {"V_s": 3, "V_b": 1})
    >>> inst = p.apply(generate("twist-from-rates", 1), 4)
    >>> [(q.name, q.points, q.tolerance.words(), q.credit) for q in inst.parts]
    [('V_s', 3.0, 'to 3 significant figures', {'transposed': 0.5}), ('V_b', 1.0, 'to 3 significant figures', {'transposed': 0.5})]
    """

    credit: dict = field(default_factory=dict)
    tolerance: dict = field(default_factory=dict)
    parts: dict = field(default_factory=dict)

    @property
    def empty(self) -> bool:
        return not (self.credit or self.tolerance or self.parts)

    def over(self, inner: "GradingPolicy") -> "GradingPolicy":
        """This policy (a spec's top table) with a problem's own over it: its credit per code, its tolerances, its parts."""
        tolerance = dict(self.tolerance) if EVERY_PART not in inner.tolerance else {}
        return GradingPolicy(self.credit | inner.credit, tolerance | inner.tolerance, inner.parts or self.parts)

    def check_parts(self, where: str, names, points: float) -> None:
        """The part names this policy names are the problem's, and its points add up to the problem's."""
        named = sorted((set(self.parts) | set(self.tolerance)) - {EVERY_PART} - set(names))
        if named:
            raise ValueError(f"{where}: {named[0]!r} is not a part of this problem (its parts: {', '.join(names)})")
        if self.parts:
            missing = [n for n in names if n not in self.parts]
            if missing:
                raise ValueError(f"{where}.parts: give every part its points (missing: {', '.join(missing)})")
            total = sum(self.parts.values())
            if abs(total - points) > 1e-9:
                raise ValueError(f"{where}.parts: the parts' points add up to {total:g}; the problem's points are {points:g}")

    def apply(self, instance, points: float):
        """``instance`` worth ``points``, with this policy's shares, tolerances and credit on its parts."""
        inst = instance.with_points(points) if not self.parts else replace(
            instance, parts=tuple(replace(p, points=float(self.parts[p.name])) for p in instance.parts))
        parts = []
        for p in inst.parts:
            overlay = self.tolerance.get(p.name, self.tolerance.get(EVERY_PART))
            tol = p.tolerance if overlay is None or p.kind in (Kind.COUNT, Kind.CHOICE) else _apply_overlay(p.tolerance, overlay)
            parts.append(replace(p, tolerance=tol, credit=dict(self.credit)) if (overlay or self.credit) else p)
        return replace(inst, parts=tuple(parts))

    def to_dict(self) -> dict:
        return {"credit": dict(sorted(self.credit.items())), "tolerance": {k: self.tolerance[k] for k in sorted(self.tolerance)},
                "parts": {k: float(v) for k, v in sorted(self.parts.items())}}

    @classmethod
    def from_dict(cls, d: dict) -> "GradingPolicy":
        return cls(check_credit("credit", d.get("credit", {})),
                   {k: tolerance_overlay(f"tolerance.{k}", _table(v)) for k, v in d.get("tolerance", {}).items()},
                   {str(k): float(v) for k, v in d.get("parts", {}).items()})

    @property
    def digest(self) -> str:
        """A short digest of the policy: what a key was made under."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:12]


def _table(overlay: dict) -> dict:
    """An overlay back as the table it was read from."""
    if overlay["mode"] == "relabs":
        return {k: overlay[k] for k in ("rtol", "atol") if k in overlay}
    return {overlay["mode"]: overlay["digits"]}


def policy_from_table(where: str, table) -> GradingPolicy:
    """A ``[grading]`` table, checked: every error names the key, the value and what was expected.

    Examples
    --------
    >>> policy_from_table("grading", {"credit": {"degrees": 0.5}, "tolerance": {"decdig": 2}}).tolerance
    {'*': {'mode': 'decdig', 'digits': 2}}
    """
    if not isinstance(table, dict):
        raise ValueError(f"{where}: expected a table with some of {', '.join(TABLE_KEYS)}; got {table!r}")
    bad = sorted(set(table) - set(TABLE_KEYS))
    if bad:
        raise ValueError(f"{where}.{bad[0]}: unknown key; expected some of {', '.join(TABLE_KEYS)}")
    credit = check_credit(f"{where}.credit", table.get("credit", {}))
    tolerance = {}
    t = table.get("tolerance", {})
    if not isinstance(t, dict):
        raise ValueError(f"{where}.tolerance: expected a table; got {t!r}")
    if t and all(isinstance(v, dict) for v in t.values()):  # per part
        tolerance = {name: tolerance_overlay(f"{where}.tolerance.{name}", v) for name, v in t.items()}
    elif t:
        tolerance = {EVERY_PART: tolerance_overlay(f"{where}.tolerance", t)}
    parts = table.get("parts", {})
    if not isinstance(parts, dict):
        raise ValueError(f"{where}.parts: expected a table of part name = points; got {parts!r}")
    for name, value in parts.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
            raise ValueError(f"{where}.parts.{name}: expected a positive number of points; got {value!r}")
    return GradingPolicy(credit, tolerance, {k: float(v) for k, v in parts.items()})

