"""Late work: the spec's ``[late]`` policy applied to each graded score, from when the work was handed in.

    [late]
    due = 2026-10-01T23:59:00-04:00
    penalty_per_day = 0.1     # the share of the score lost per day late, or part of one
    max_days = 5              # later than this, the work earns nothing

When each student handed in comes from ``--submitted-at submitted.csv`` (``student``, ``time`` in ISO 8601 with
its offset) or Gradescope's submission time. Without a time, a file the LMS marked late in its name (Canvas's
``_late_``) is flagged and not penalised: the days are not known. grades.csv carries the score as graded, the
days late and the score in force.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
from dataclasses import replace

from ..files import student_key


def read_submitted_at(path, roster) -> dict:
    """student → aware datetime, from a ``student,time`` CSV; every problem reported at once."""
    by_key = {student_key(s): s for s in roster}
    out, problems = {}, []
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip() for f in reader.fieldnames or []]
            if "student" not in fields or "time" not in fields:
                raise ValueError(f"--submitted-at: {str(path)!r} needs 'student' and 'time' columns; got {fields}")
            for row in reader:
                row = {(a or "").strip(): (b or "").strip() for a, b in row.items() if a is not None}
                sid = by_key.get(student_key(row["student"]))
                try:
                    when = dt.datetime.fromisoformat(row["time"].replace("Z", "+00:00"))
                except ValueError:
                    when = None
                if sid is None:
                    problems.append(f"line {reader.line_num}: student {row['student']!r} is not on this key's roster")
                elif when is None or when.tzinfo is None:
                    problems.append(f"line {reader.line_num}: time {row['time']!r} is not an ISO 8601 time with its UTC offset")
                else:
                    out[sid] = when
    except FileNotFoundError:
        raise ValueError(f"--submitted-at: no such file {str(path)!r}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--submitted-at: {str(path)!r} is not UTF-8 text (save it as CSV UTF-8)") from None
    if problems:
        raise ValueError(f"--submitted-at: {len(problems)} problem{'s' if len(problems) > 1 else ''}:\n  " + "\n  ".join(problems))
    return out


def days_late(late: dict, when: dt.datetime) -> int:
    """Whole days late, a part of a day counting as one (0 when on time).

    Examples
    --------
    >>> late = {"due": "2026-10-01T23:59:00-04:00", "penalty_per_day": 0.1, "max_days": 5}
    >>> [days_late(late, dt.datetime.fromisoformat(t)) for t in ("2026-10-01T23:00:00-04:00", "2026-10-02T04:00:00Z", "2026-10-04T00:00:00-04:00")]
    [0, 1, 3]
    """
    seconds = (when - dt.datetime.fromisoformat(late["due"])).total_seconds()
    return max(0, math.ceil(seconds / 86400))


def apply_late(rows: dict, late: dict | None, times: dict, flagged=()) -> dict:
    """``rows`` with the late policy applied (copies): the score in force, the score as graded, and a note."""
    if not late:
        return dict(rows)
    out = dict(rows)
    for sid, r in rows.items():
        if sid in times:
            days = days_late(late, times[sid])
            if not days:
                continue
            base = r.total  # as graded, with any part an instructor set by hand
            share = 0.0 if days > late["max_days"] else max(0.0, 1.0 - late["penalty_per_day"] * days)
            why = (f"handed in {days} day{'s' if days > 1 else ''} late: "
                   + (f"more than {late['max_days']} days, no credit" if share == 0 and days > late["max_days"]
                      else f"{100 * (1 - share):.0f}% off"))
            graded = r.graded_total if r.graded_total is not None else r.total
            out[sid] = replace(r, total_override=round(base * share, 10), graded_total=graded, days_late=days).with_notes(why)
        elif sid in flagged:
            out[sid] = replace(r, days_late=None).with_notes("marked late in its file name by the LMS; no time known, so no penalty")
    return out
