"""Which roster row a Gradescope user is: by the roster's own e-mail or SIS id column, or by its id.

A roster exported from an LMS has a ``student`` id column (what the workbooks are named by) and,
beside it, the students' e-mail addresses and SIS ids. Gradescope's ``submission_metadata.json``
gives each user's ``email``, ``sid`` and ``name``; ``--match email`` compares the e-mail with the
roster's e-mail column (case and spaces ignored), ``--match sid`` with its SIS id column, ``--match id``
with the ids. :func:`roster_problems` is checked when the zip is built, so a roster that cannot be
matched is refused with its rows named instead of giving every student 0.
"""

from __future__ import annotations

import re
import unicodedata

from ..untrusted import clean_text

#: Roster columns (compared ignoring case) that hold what each Gradescope user field holds, in order of preference.
COLUMNS = {"email": ("email", "e-mail", "email address", "sis login id", "login id"),
           "sid": ("sid", "sis user id", "sis id", "student id", "student number")}
EMAIL = re.compile(r"[^@\s]+@[^@\s]+\.[^@\s]+\Z")


def normal(value) -> str:
    """A value as matched: NFC, surrounding spaces dropped, case folded.

    Examples
    --------
    >>> normal("  JDoe@Uni.EDU "), normal("Garcı\u0301a")
    ('jdoe@uni.edu', 'garcía')
    """
    return unicodedata.normalize("NFC", str(value)).strip().casefold()


def match_column(columns, field: str) -> str | None:
    """The roster column ``field`` is matched against (None: the ids themselves)."""
    by_low = {c.strip().lower(): c for c in columns}
    return next((by_low[c] for c in COLUMNS.get(field, ()) if c in by_low), None)


def roster_index(ids, rows: dict, columns, field: str) -> dict:
    """Normalised value of ``field`` → roster id, for every row that has one."""
    column = match_column(columns, field)
    if column is None:
        return {normal(sid): sid for sid in ids}
    return {normal(rows.get(sid, {}).get(column, "")): sid for sid in ids if normal(rows.get(sid, {}).get(column, ""))}


def roster_problems(ids, rows: dict, columns, field: str) -> list:
    """Why rows of the roster cannot be matched on ``field``: one line each, naming the roster line (header = 1).

    Examples
    --------
    >>> roster_problems(["jdoe", "ann"], {"jdoe": {"email": "jdoe@uni.edu"}, "ann": {"email": ""}}, ["email"], "email")
    ["line 3 (ann): no e-mail in the 'email' column"]
    >>> roster_problems(["jdoe"], {}, [], "email")[0][:60]
    "the roster has no e-mail column ('email', 'e-mail', 'email a"
    """
    if field in ("id", "name"):
        return []
    column = match_column(columns, field)
    what = "e-mail" if field == "email" else "SIS id"
    if column is None:
        names = ", ".join(repr(c) for c in COLUMNS[field])
        if field == "sid":
            return [f"the roster has no SIS id column ({names}); add one, or match on the ids with --match id"]
        bad = [f"line {k} ({sid})" for k, sid in enumerate(ids, 2) if not EMAIL.match(sid)]
        if not bad:
            return []  # the ids are the e-mail addresses
        return [f"the roster has no e-mail column ({names}) and {len(bad)} of {len(ids)} ids are not e-mail addresses: "
                + ", ".join(bad[:10]) + (" ..." if len(bad) > 10 else "")]
    out, seen = [], {}
    for k, sid in enumerate(ids, 2):
        value = normal(rows.get(sid, {}).get(column, ""))
        if not value:
            out.append(f"line {k} ({sid}): no {what} in the {column!r} column")
        elif field == "email" and not EMAIL.match(value):
            out.append(f"line {k} ({sid}): {rows[sid][column]!r} in the {column!r} column is not an e-mail address")
        elif value in seen:
            out.append(f"line {k} ({sid}): {what} {rows[sid][column]!r} is also line {seen[value][0]}'s ({seen[value][1]})")
        else:
            seen[value] = (k, sid)
    return out


def match_student(users: list, index: dict, field: str):
    """(roster id or None, what was looked up): the first user whose ``field`` is in ``index`` (:func:`roster_index`)."""
    tried = []
    for u in users:
        value = u.get(field)
        if value is None:
            continue
        tried.append(clean_text(str(value), 100))
        sid = index.get(normal(value))
        if sid is not None:
            return sid, tried
    return None, tried
