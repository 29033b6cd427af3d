"""Gradebook CSVs that Canvas and Moodle import (``kinegrade notebooks grade --lms canvas|moodle``).

- **Canvas** (Grades > Import): the columns of Canvas's own gradebook export, ``Student``,
  ``ID``, ``SIS User ID``, ``SIS Login ID``, ``Section``, then one column for the
  assignment, and a ``Points Possible`` row under the header. Canvas finds each student by
  ``ID``, ``SIS User ID`` or ``SIS Login ID``; a roster exported from Canvas carries them
  and they are kept. If the roster has none of them, kinegrade's student ids go in
  ``SIS Login ID`` (and :func:`lms_csv` says so). A roster column named like
  ``<assignment title> (12345)``, as Canvas names an existing assignment, is used as the
  grade column, so the import updates that assignment instead of creating another.
- **Moodle** (Grades > Import > CSV file): every roster column kept, then the grade
  column; at import the instructor maps one identifier column (``Email address``,
  ``Username``, ``ID number``) to Moodle's user field and the grade column to the grade item.

A grade cell is the student's total, 0 for a missing submission, and empty where the
grader failed, never ran, or found the workbook made from another key (the instructor's
mix-up, not the student's) (both LMSs leave a grade unchanged for an empty cell, so an
infrastructure failure never overwrites a grade). Only roster columns and numbers are
written: nothing a student typed.
"""

from __future__ import annotations

import csv
import io

from .gradebook import key_points

LMS = ("canvas", "moodle")
CANVAS_COLUMNS = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
CANVAS_IDS = ("ID", "SIS User ID", "SIS Login ID")
MOODLE_IDS = ("email address", "email", "username", "id number", "idnumber")


def grade_cell(result) -> str:
    """The LMS grade of one :class:`~.results.StudentResult`: the total (0 if missing), empty where there is no grade.

    Examples
    --------
    >>> from kinegrade.notebooks.results import Status, StudentResult
    >>> grade_cell(StudentResult("ada", Status.OK, max=10)), grade_cell(StudentResult("bo", Status.MISSING, max=10))
    ('0', '0')
    >>> grade_cell(StudentResult("cy", Status.GRADER_ERROR, "the worker was lost")), grade_cell(None)
    ('', '')
    >>> grade_cell(StudentResult("di", Status.OTHER_KEY, "made from another key"))
    ''
    """
    if result is None or not result.status.has_grade:
        return ""
    return f"{result.total:g}"


def _column(columns, name):
    """The roster column spelled ``name`` ignoring case and spaces, or None."""
    want = name.replace(" ", "").lower()
    return next((c for c in columns if c.replace(" ", "").lower() == want), None)


def canvas_csv(key: dict, rows: dict) -> tuple:
    """(CSV text, notes) for Canvas's gradebook import."""
    fields = [c for c in key.get("roster_fields", []) if c != "student"]
    values = key.get("roster_columns", {})
    title = key.get("title") or key.get("assignment", "kinegrade")
    notes = []
    found = {name: _column(fields, name) for name in CANVAS_COLUMNS}
    use_sid = not any(found[c] for c in CANVAS_IDS)
    if use_sid:
        notes.append("canvas: the roster has no ID, SIS User ID or SIS Login ID column; the student ids are written "
                     "as SIS Login ID (export the Canvas gradebook and add a student column to match by Canvas's ids)")
    grade_col = next((c for c in fields if c.startswith(f"{title} (") and c.endswith(")")), title)
    top = key_points(key)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow([*CANVAS_COLUMNS, grade_col])
    w.writerow(["Points Possible", "", "", "", "", f"{top:g}"])
    for sid in key["roster"]:
        own = values.get(sid, {})
        line = [own.get(found[c], "") if found[c] else "" for c in CANVAS_COLUMNS]
        if not line[0]:
            line[0] = own.get(_column(fields, "name") or "", "") or sid
        if use_sid:
            line[3] = sid
        w.writerow([*line, grade_cell(rows.get(sid))])
    return buf.getvalue(), notes


def moodle_csv(key: dict, rows: dict) -> tuple:
    """(CSV text, notes) for Moodle's CSV grade import."""
    fields = [c for c in key.get("roster_fields", []) if c != "student"]
    values = key.get("roster_columns", {})
    title = key.get("title") or key.get("assignment", "kinegrade")
    notes = []
    if not any(_column(fields, name) for name in MOODLE_IDS):
        notes.append("moodle: the roster has no Email address, Username or ID number column; map the student column "
                     "to the Moodle user field it holds when you import")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\r\n")
    w.writerow(["student", *fields, title])
    for sid in key["roster"]:
        w.writerow([sid, *[values.get(sid, {}).get(c, "") for c in fields], grade_cell(rows.get(sid))])
    return buf.getvalue(), notes


def lms_csv(lms: str, key: dict, rows: dict) -> tuple:
    """(file name, CSV text, notes) for ``lms`` (``"canvas"`` or ``"moodle"``)."""
    if lms == "canvas":
        return ("grades-canvas.csv", *canvas_csv(key, rows))
    if lms == "moodle":
        return ("grades-moodle.csv", *moodle_csv(key, rows))
    raise ValueError(f"--lms: expected one of {', '.join(LMS)}; got {lms!r}")
