"""How comparable the variants of a problem type are: the fairness report behind ``kinegrade fairness``.

Two hundred students get two hundred variants; an instructor should be able to see that
they are alike. Per type and option set, over many seeds, :func:`fairness` counts how
often each reject-and-redraw rule fired, the part layouts served (one is fair), and the
spread of what students must compute: the largest |entry| of each answer, its number of
nonzero entries, how often each count answer occurs (a count that is the same for every
variant is free points for a class), and the number of worked steps.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from .model import Kind
from .registry import generate_with_reasons, resolve_options


@dataclass(frozen=True)
class Spread:
    """min / median / max of one quantity over the variants."""

    low: float
    median: float
    high: float

    @classmethod
    def of(cls, values) -> "Spread":
        v = np.asarray(list(values), dtype=float)
        return cls(float(v.min()), float(np.median(v)), float(v.max())) if v.size else cls(0.0, 0.0, 0.0)

    def __str__(self) -> str:
        return f"{self.low:g} / {self.median:g} / {self.high:g}"


@dataclass(frozen=True)
class FairnessReport:
    """One type and option set over ``seeds`` variants."""

    type: str
    options: dict
    seeds: int
    draws: int
    rejections: dict = field(default_factory=dict)  # reason -> how often it fired
    layouts: int = 1
    magnitude: dict = field(default_factory=dict)  # part -> Spread of max |entry|
    nonzero: dict = field(default_factory=dict)  # part -> Spread of nonzero entries
    steps: Spread = Spread(0.0, 0.0, 0.0)
    counts: dict = field(default_factory=dict)  # count part -> {value: variants}

    def lines(self) -> list:
        opts = ", ".join(f"{k}={v}" for k, v in self.options.items())
        out = [f"{self.type} ({opts})", f"  variants {self.seeds}, draws {self.draws} "
               f"({self.draws - self.seeds} redrawn), part layouts: {self.layouts}"
               + ("" if self.layouts == 1 else "  <-- NOT all alike")]
        for reason, count in sorted(self.rejections.items(), key=lambda x: (-x[1], x[0])):
            out.append(f"  redrawn {count:5d}x: {reason}")
        for part in self.magnitude:
            out.append(f"  {part}: max |entry| {self.magnitude[part]}; nonzero entries {self.nonzero[part]}  (min / median / max)")
        for part, values in self.counts.items():
            spread = ", ".join(f"{v:g}: {k}x" for v, k in sorted(values.items()))
            out.append(f"  {part} answers: {spread}" + ("  <-- the same in every variant" if len(values) == 1 and self.seeds > 1 else ""))
        out.append(f"  worked steps {self.steps}")
        return out


def _rule(reason: str) -> str:
    """A rejection reason without its per-draw details (numbers, part names stay)."""
    return reason.split(" (σ")[0]


def fairness(type_id: str, seeds: int = 200, **options) -> FairnessReport:
    """The fairness report of ``type_id`` with ``options`` over seeds 0..seeds−1.

    Examples
    --------
    >>> r = fairness("ik-planar-2r", 20)
    >>> r.layouts, r.seeds, sorted(r.counts["count"])
    (1, 20, [0.0, 1.0, 2.0])
    """
    opts = resolve_options(type_id, options)
    rejections, layouts = Counter(), set()
    magnitude, nonzero, steps, counts = {}, {}, [], {}
    draws = 0
    for seed in range(seeds):
        inst, reasons = generate_with_reasons(type_id, seed, **opts)
        draws += len(reasons) + 1
        rejections.update(_rule(r) for r in reasons)
        layouts.add(tuple((p.name, round(p.points, 9), p.answer.shape[0] if p.kind == Kind.JOINT_ANGLE_SET else p.answer.shape)
                          for p in inst.parts))  # a set's size is its answer, not its layout
        for p in inst.parts:
            if p.kind == Kind.COUNT:
                counts.setdefault(p.name, Counter())[float(p.answer[0, 0])] += 1
            magnitude.setdefault(p.name, []).append(float(np.abs(p.answer).max(initial=0.0)))
            nonzero.setdefault(p.name, []).append(int(np.count_nonzero(np.abs(p.answer) > 1e-9)))
        steps.append(len(inst.steps))
    return FairnessReport(type_id, opts, seeds, draws, dict(rejections), len(layouts),
                          {k: Spread.of(v) for k, v in magnitude.items()}, {k: Spread.of(v) for k, v in nonzero.items()},
                          Spread.of(steps), {k: dict(v) for k, v in counts.items()})
