"""Reading and writing files for every product: atomic writes, JSON, rosters and student ids."""

from __future__ import annotations

import csv
import json
import os
import re
import tempfile
import unicodedata
from pathlib import Path

#: A student id is a safe file name: letters and digits of any script, '.', '_', '-', '+', '@' (e-mail ids) and an
#: apostrophe (o'brien), at most 64 characters, starting with a letter or digit. Ids are read NFC-normalised and
#: compared case-folded.
STUDENT_ID = re.compile(r"[^\W_][\w.@+'-]{0,63}\Z")
#: What a Canvas gradebook export holds besides students: its points row and its test student.
CANVAS_POINTS, CANVAS_TEST_STUDENTS = "points possible", ("student, test", "test student")
#: Columns of a Canvas export that can be the ids when the roster has no ``student`` column, in order of preference.
CANVAS_ID_COLUMNS = ("SIS Login ID", "SIS User ID", "ID")


def atomic_write(path, data, mode: int = 0o644) -> None:
    """Write bytes or text to ``path`` via a temporary file and a rename (a reader never sees half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    binary = isinstance(data, bytes)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8", "newline": ""})) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def csv_text(rows, columns=None) -> str:
    """Rows (dicts) as CSV text with a header: ``columns``, or the first row's keys.

    Examples
    --------
    >>> csv_text([{"part": "J_s", "score": 1.0}]).splitlines()
    ['part,score', 'J_s,1.0']
    """
    import io

    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(columns or (rows[0] if rows else [])))
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def read_json(name: str, path):
    """JSON from ``path``; a missing or broken file is a ValueError naming the argument."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise ValueError(f"{name}: no such file {str(path)!r}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{name}: {str(path)!r} is not valid JSON ({exc.msg} at line {exc.lineno})") from None


def student_key(sid: str) -> str:
    """How ids are compared: NFC, case-folded (``García`` and ``garcı́a`` are one student).

    Examples
    --------
    >>> student_key("Garci\u0301a") == student_key("garcía")
    True
    """
    return unicodedata.normalize("NFC", sid).casefold()


def validate_ids(ids, where="--roster", lines=None) -> list:
    """The ids, NFC-normalised and checked: each a safe file name, no two equal (ignoring case). Every problem is
    reported at once, each with its line (``lines``: the file's line of each id; default from 2, after a header)."""
    seen, out, problems = {}, [], []
    ids = list(ids)
    lines = list(lines) if lines is not None else list(range(2, len(ids) + 2))
    for k, sid in zip(lines, ids):
        if not isinstance(sid, str) or not STUDENT_ID.match(unicodedata.normalize("NFC", sid)):
            problems.append(f"line {k}: student id {sid!r} is not a safe file name (letters and digits of any script, '.', "
                            "'_', '-', '+', '@' and an apostrophe; at most 64; starting with a letter or digit)")
            continue
        sid = unicodedata.normalize("NFC", sid)
        key = student_key(sid)
        if key in seen:
            problems.append(f"line {k}: student id {sid!r} appears twice (as {seen[key][0]!r} on line {seen[key][1]}; "
                            "ids are compared ignoring case)")
            continue
        seen[key] = (sid, k)
        out.append(sid)
    if problems:
        raise ValueError(f"{where}: {len(problems)} problem{'s' if len(problems) > 1 else ''} in the roster:\n  " + "\n  ".join(problems))
    if not out:
        raise ValueError(f"{where}: no students")
    return out


def _canvas_id_column(fields) -> str | None:
    """The id column of a Canvas gradebook export read as exported (it has no ``student`` column), or None."""
    if "Student" not in fields:
        return None
    return next((c for c in CANVAS_ID_COLUMNS if c in fields), None)


def read_roster_rows(path, notes: list | None = None) -> tuple:
    """(ids, rows): a roster CSV with a ``student`` column (a UTF-8 BOM, as Excel writes, is fine), or a Canvas
    gradebook export as exported (ids from its ``SIS Login ID`` column; its ``Points Possible`` row and test student
    skipped, and said in ``notes``).

    ``rows`` maps each id to its whole row, so gradebooks can keep the roster's other columns.
    """
    path = Path(path)
    notes = notes if notes is not None else []
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip() for f in reader.fieldnames or []]
            id_column = "student" if "student" in fields else _canvas_id_column(fields)
            if id_column is None:
                raise ValueError(f"--roster: {str(path)!r} needs a 'student' column (or Canvas's 'SIS Login ID'); got columns {fields}")
            rows, lines = [], []
            for row in reader:
                k = reader.line_num  # the file's own line (csv skips blank lines)
                row = {(a or "").strip(): (b or "").strip() for a, b in row.items() if a is not None}
                name = row.get("Student", "").casefold()
                if "Student" in fields and (name == CANVAS_POINTS or name in CANVAS_TEST_STUDENTS):
                    notes.append(f"--roster: line {k} skipped: Canvas's {'points row' if name == CANVAS_POINTS else 'test student'} "
                                 f"({row.get('Student')!r})")
                    continue
                rows.append(row)
                lines.append(k)
    except FileNotFoundError:
        raise ValueError(f"--roster: no such file {str(path)!r}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--roster: {str(path)!r} is not UTF-8 text (save it as CSV UTF-8)") from None
    if id_column != "student":
        notes.append(f"--roster: a Canvas gradebook export: student ids from its {id_column!r} column")
    ids = validate_ids([r.get(id_column, "") for r in rows], lines=lines)
    return ids, {sid: r | {"student": sid} for sid, r in zip(ids, rows)}


def read_roster(path, notes: list | None = None) -> list:
    """Student ids from a roster CSV (see :func:`read_roster_rows`)."""
    return read_roster_rows(path, notes)[0]
