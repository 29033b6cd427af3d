"""Reading and writing files for every product: atomic writes, JSON, rosters and student ids."""

from __future__ import annotations

import csv
import json
import os
import re
import tempfile
from pathlib import Path

#: A student id is a safe file name: letters, digits, '.', '_', '-' and '@' (e-mail ids), at most 64 characters.
STUDENT_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._@+-]{0,63}\Z")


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


def validate_ids(ids, where="--roster") -> list:
    """The ids, checked: each a safe file name, no two equal (ignoring case)."""
    seen = {}
    ids = list(ids)
    for k, sid in enumerate(ids, 2):
        if not isinstance(sid, str) or not STUDENT_ID.match(sid):
            raise ValueError(f"{where}: line {k}: student id {sid!r} is not a safe file name "
                             "(letters, digits, '.', '_', '-', '+' and '@', at most 64, not starting with '.', '-' or '@')")
        low = sid.lower()
        if low in seen:
            raise ValueError(f"{where}: line {k}: student id {sid!r} appears twice (as {seen[low]!r}; ids are compared ignoring case)")
        seen[low] = sid
    if not ids:
        raise ValueError(f"{where}: no students")
    return ids


def read_roster_rows(path) -> tuple:
    """(ids, rows): a roster CSV with a ``student`` column (a UTF-8 BOM, as Excel writes, is fine).

    ``rows`` maps each id to its whole row, so gradebooks can keep the roster's other columns.
    """
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            if reader.fieldnames is None or "student" not in [f.strip() for f in reader.fieldnames]:
                raise ValueError(f"--roster: {str(path)!r} needs a 'student' column; got columns {reader.fieldnames}")
            rows = [{(k or "").strip(): (v or "").strip() for k, v in row.items() if k is not None} for row in reader]
    except FileNotFoundError:
        raise ValueError(f"--roster: no such file {str(path)!r}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--roster: {str(path)!r} is not UTF-8 text (save it as CSV UTF-8)") from None
    ids = validate_ids([r.get("student", "") for r in rows])
    return ids, {r["student"]: r for r in rows}


def read_roster(path) -> list:
    """Student ids from a roster CSV (see :func:`read_roster_rows`)."""
    return read_roster_rows(path)[0]
