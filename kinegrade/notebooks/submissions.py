"""Submitted files: which student each one belongs to, and reading one without trusting it.

Learning platforms rename what they hand back: a second download becomes
``jsmith (1).ipynb``, Canvas writes ``smithj_late_12345_67890_hw3.ipynb``. :func:`match_files`
maps such names to roster ids (ignoring case), with an instructor's mapping file for
anything else. :func:`read_notebook` opens a submission as an untrusted file: no symbolic
links, no FIFOs or devices, a size cap, strict UTF-8, and a status that never quotes the
file's content.
"""

from __future__ import annotations

import csv
import errno
import json
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

from ..files import student_key
from .untrusted import clean_tree

MAX_NOTEBOOK_BYTES = 20 * 1024 ** 2

_COPY = re.compile(r"^(.*?)\s*\(\d{1,3}\)$")
_LMS_TAIL = re.compile(r"^(?:late_)?\d+(?:_\d+)?(?:_.*)?$", re.S)


class Rejected(Exception):
    """The submission cannot be run (not a regular file, empty, not a notebook); the message says why, as the gradebook does."""


@dataclass(frozen=True)
class Match:
    """The file graded for one student, and what the gradebook should say about how it was found."""

    path: Path
    note: str | None = None


def _notebook_entries(folder: Path) -> list:
    """``(name, path)`` of every entry ending in ``.ipynb`` (any case), links included, sorted by name."""
    out = []
    with os.scandir(folder) as it:
        for e in it:
            if e.name.lower().endswith(".ipynb") and not e.name.startswith("."):
                out.append((e.name, Path(folder) / e.name))
    return sorted(out)


def read_mapping(path, roster) -> dict:
    """An instructor's ``file,student`` CSV: file name -> roster id."""
    by_lower = {student_key(s): s for s in roster}
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip() for f in reader.fieldnames or []]
            if "file" not in fields or "student" not in fields:
                raise ValueError(f"--map: {str(path)!r} needs 'file' and 'student' columns; got {fields}")
            out = {}
            for k, row in enumerate(reader, 2):
                row = {(a or "").strip(): (b or "").strip() for a, b in row.items() if a is not None}
                sid = by_lower.get(student_key(row["student"]))
                if sid is None:
                    raise ValueError(f"--map: line {k}: student {row['student']!r} is not on the assignment's roster")
                out[row["file"]] = sid
            return out
    except FileNotFoundError:
        raise ValueError(f"--map: no such file {str(path)!r}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--map: {str(path)!r} is not UTF-8 text") from None


def student_of(stem: str, by_lower: dict):
    """The roster id a file stem names, or None.

    Examples
    --------
    >>> ids = {"jsmith": "jsmith", "ada@uni.edu": "Ada@uni.edu"}  # keyed by student_key
    >>> [student_of(s, ids) for s in ("jsmith (1)", "JSMITH", "jsmith_late_12345", "jsmith_12345_67890_hw3", "ADA@uni.edu", "jsmithx")]
    ['jsmith', 'jsmith', 'jsmith', 'jsmith', 'Ada@uni.edu', None]
    """
    low = student_key(stem)  # NFC (a zip made on a Mac spells garcía in NFD) and case-folded
    m = _COPY.match(low)
    if m:
        low = m.group(1)
    if low in by_lower:
        return by_lower[low]
    best = None
    for sid_low, sid in by_lower.items():
        if low.startswith(sid_low + "_") and _LMS_TAIL.match(low[len(sid_low) + 1:]):
            if best is None or len(sid_low) > len(best[0]):
                best = (sid_low, sid)
    return best[1] if best else None


def match_files(folder, roster, mapping: dict | None = None) -> tuple:
    """``({student: Match}, [names that match nobody])`` for the submissions in ``folder``.

    A name equal to the id (ignoring case) wins over a renamed copy; among several renamed
    copies the newest is graded, and the gradebook says which.
    """
    by_lower = {student_key(s): s for s in roster}
    mapping = mapping or {}
    candidates, strangers = {}, []
    for name, path in _notebook_entries(Path(folder)):
        stem = name[:-len(".ipynb")]
        if name in mapping:
            sid, rank = mapping[name], 1
        else:
            sid = student_of(stem, by_lower)
            rank = 0 if sid is not None and student_key(stem) == student_key(sid) else 2
        if sid is None:
            strangers.append(name)
            continue
        try:
            mtime = path.lstat().st_mtime
        except OSError:
            mtime = 0.0
        candidates.setdefault(sid, []).append((rank, -mtime, name, path))
    out = {}
    for sid, files in candidates.items():
        files.sort()
        rank, _, name, path = files[0]
        note = None
        if len(files) > 1:
            why = {0: "named exactly for the student", 1: "named in --map", 2: "the newest"}[rank]
            note = f"{len(files)} files for this student; graded {name!r} ({why})"
        elif rank:
            note = f"graded {name!r}"
        out[sid] = Match(path, note)
    return out, strangers


def read_bytes(path, max_bytes: int = MAX_NOTEBOOK_BYTES) -> bytes:
    """The bytes of ``path``, opened as an untrusted file: no links, FIFOs or devices, one link, at most ``max_bytes``;
    :class:`Rejected` (saying why, never quoting the file) otherwise."""
    try:
        st = os.lstat(path)
    except OSError as exc:
        raise Rejected(f"the file could not be read ({errno.errorcode.get(exc.errno, 'error')})") from None
    if stat.S_ISLNK(st.st_mode):
        raise Rejected("not a regular file (a symbolic link): not graded")
    if not stat.S_ISREG(st.st_mode):
        raise Rejected("not a regular file (a FIFO, device or folder): not graded")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise Rejected(f"the file could not be opened ({errno.errorcode.get(exc.errno, 'error')})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise Rejected("not a regular file: not graded")
        if st.st_nlink > 1:
            raise Rejected("a hard link to another file: not graded")
        if st.st_size > max_bytes:
            raise Rejected(f"larger than {max_bytes // 1024 ** 2} MiB: not graded")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        if size > max_bytes:
            raise Rejected(f"larger than {max_bytes // 1024 ** 2} MiB: not graded")
    finally:
        os.close(fd)
    return b"".join(chunks)


def file_digest(path) -> str:
    """The first 16 hex digits of the SHA-256 of the file's bytes (read as :func:`read_bytes` does), or "" when it
    cannot be read: what a result records, so a rerun regrades exactly the files that changed."""
    import hashlib

    try:
        return hashlib.sha256(read_bytes(path)).hexdigest()[:16]
    except Rejected:
        return ""


def read_notebook(path, max_bytes: int = MAX_NOTEBOOK_BYTES):
    """The notebook in ``path``, parsed, validated and cleaned; :class:`Rejected` with a status otherwise.

    The file is opened without following links and without blocking (a FIFO), must be a
    regular file of one link, at most ``max_bytes``, UTF-8 JSON in the nbformat schema.
    The status never repeats the file's content.
    """
    import nbformat

    raw = read_bytes(path, max_bytes)
    if not raw.strip():
        raise Rejected("empty file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise Rejected(f"not a notebook (not UTF-8 text: byte {exc.start})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise Rejected(f"not a valid notebook (not JSON: {exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except RecursionError:
        raise Rejected("not a valid notebook (JSON nested too deeply)") from None
    if not isinstance(data, dict):
        raise Rejected("not a valid notebook (the file is not a JSON object)")
    data = clean_tree(data)
    try:
        nb = nbformat.reads(json.dumps(data), as_version=4)
        nbformat.validate(nb)
    except Exception:
        raise Rejected("not a valid notebook (it does not follow the nbformat 4 schema)") from None
    return nb
