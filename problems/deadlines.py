"""A spec's deadline: the ``[late]`` table, checked (applied to grades by ``kinegrade.notebooks.late``)."""

from __future__ import annotations

import datetime as dt

LATE_KEYS = {"due", "penalty_per_day", "max_days"}


def late_policy(table) -> dict:
    """The spec's [late] table: when work is due (an ISO 8601 time with its UTC offset), the share of the score lost per
    day late (or part of one), and after how many days late work earns nothing.

    Examples
    --------
    >>> late_policy({"due": "2026-10-01T23:59:00-04:00"})
    {'due': '2026-10-01T23:59:00-04:00', 'penalty_per_day': 0.1, 'max_days': 5}
    """
    if not isinstance(table, dict):
        raise ValueError("spec: 'late' must be a table")
    bad = sorted(set(table) - LATE_KEYS)
    if bad:
        raise ValueError(f"spec: late: unknown key {bad[0]!r}; expected some of {sorted(LATE_KEYS)}")
    if "due" not in table:
        raise ValueError("spec: late.due is required: when the work is due, e.g. due = 2026-10-01T23:59:00-04:00")
    due = table["due"]
    try:
        due = due if isinstance(due, dt.datetime) else dt.datetime.fromisoformat(str(due))
    except ValueError:
        raise ValueError(f"spec: late.due: expected an ISO 8601 time such as 2026-10-01T23:59:00-04:00; got {table['due']!r}") from None
    if due.tzinfo is None:
        raise ValueError(f"spec: late.due: {str(table['due'])!r} has no UTC offset; write it with one (…T23:59:00-04:00, or Z for UTC)")
    penalty, days = table.get("penalty_per_day", 0.1), table.get("max_days", 5)
    if isinstance(penalty, bool) or not isinstance(penalty, (int, float)) or not 0 <= penalty <= 1:
        raise ValueError(f"spec: late.penalty_per_day: expected a share of the score from 0 to 1; got {penalty!r}")
    if isinstance(days, bool) or not isinstance(days, int) or days < 0:
        raise ValueError(f"spec: late.max_days: expected a whole number of days (0 or more); got {days!r}")
    return {"due": due.isoformat(), "penalty_per_day": float(penalty), "max_days": days}
