"""A problem's points: shared among its parts in printable amounts, and weighed as whole numbers where an LMS wants them."""

from __future__ import annotations

import math
from fractions import Fraction


def split_points(points: float, n: int) -> list:
    """``points`` shared among ``n`` parts in printable amounts: halves if they go round, else tenths.

    The shares sum to ``points`` exactly; larger shares come first.

    Examples
    --------
    >>> split_points(5, 3), split_points(4, 2), split_points(1, 3)
    ([2.0, 1.5, 1.5], [2.0, 2.0], [0.4, 0.3, 0.3])
    """
    if n < 1:
        raise ValueError(f"n: expected at least one part; got {n}")
    for unit in (0.5, 0.1):
        units = round(points / unit)
        if abs(units * unit - points) < 1e-9 and units >= n:
            base, extra = divmod(units, n)
            return [round((base + (1 if k < extra else 0)) * unit, 10) for k in range(n)]
    return [points / n] * n


def integer_weights(amounts) -> list:
    """The smallest positive whole numbers in proportion to ``amounts`` (points, or points per entry).

    PrairieLearn's element ``weight`` and Moodle's Cloze blank weights are whole numbers; these
    weigh every part exactly as its points do (amounts are read as the decimals they print as).

    Examples
    --------
    >>> integer_weights([2, 1.5, 1.5]), integer_weights([10]), integer_weights([0.4, 0.3, 0.3])
    ([4, 3, 3], [1], [4, 3, 3])
    """
    shares = [x if isinstance(x, Fraction) else Fraction(str(float(x))) for x in amounts]
    if not shares:
        return []
    scale = math.lcm(*[s.denominator for s in shares])
    ints = [int(s * scale) for s in shares]
    g = math.gcd(*ints) if any(ints) else 1
    return [max(1, v // g) for v in ints]
