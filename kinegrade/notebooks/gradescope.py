"""Gradescope's notebook autograder: ``kinegrade notebooks gradescope SPEC --roster R.csv --out DIR``.

The command assigns the notebooks (``DIR/students``, ``solutions``, ``key``, as
``notebooks assign`` does) and writes ``DIR/autograder.zip`` in Gradescope's layout:

    setup.sh            installs Python ≥ 3.11, bubblewrap and the pinned requirements once, into a venv
    run_autograder      runs this module's :func:`main` on the submission
    requirements.txt    kinegrade's dependencies, pinned to the versions that made the key
    vendor/kinegrade/   this kinegrade, as an installed package
    key/                key.json and ikin_api.py (the answer key: it never enters the student's sandbox)
    config.json         how Gradescope's users are matched to roster ids, limits, visibility

Per submission, :func:`main` reads ``/autograder/submission_metadata.json`` (Gradescope's
users; the first one on the roster is graded, ``config.json``'s ``match`` field names which
user field holds the roster id), finds the one ``.ipynb`` in ``/autograder/submission/``,
grades it with the same sandboxed grader as ``notebooks grade`` (:func:`.batch.grade_submission`)
and writes ``/autograder/results/results.json``: ``score``, one test per part (name,
score, max_score, status, the diagnosis and feedback as plain text) and the visibility.

No grade is invented: if the sandbox cannot run (or only a weak one can and the zip was not
made with ``--allow-weak-sandbox``) or the grader itself fails, no results are written and
the run exits non-zero, which Gradescope shows the staff as a failed autograder, to be rerun.
A submission that is not a notebook, or a student not on the roster, gets 0 with the reason.
Every path is under ``--root`` (``$KINEGRADE_GRADESCOPE_ROOT`` in ``run_autograder``), so a
test can lay a folder out as Gradescope does.
"""

from __future__ import annotations

import argparse
import importlib
import io
import json
import os
import re
import sys
import time
import zipfile
from importlib import metadata
from pathlib import Path

from ..files import atomic_write
from .results import Status
from .untrusted import clean_text

#: Gradescope user fields that may hold the roster id.
FIELDS = ("email", "sid", "id", "name")
VISIBILITY = ("visible", "hidden", "after_due_date", "after_published")
#: kinegrade's floors that are folders of their own in a source checkout.
FLOORS = ("reference", "problems", "grader", "templates")
MAX_METADATA_BYTES = 1024 ** 2

SETUP_SH = """#!/usr/bin/env bash
# kinegrade's Gradescope autograder, set up once when Gradescope builds the autograder image.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends python3 python3-venv python3-pip bubblewrap util-linux ca-certificates
PY=python3
if ! python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    apt-get install -y --no-install-recommends python3.11 python3.11-venv   # kinegrade needs Python 3.11 or newer
    PY=python3.11
fi
"$PY" -m venv /autograder/kinegrade-venv
/autograder/kinegrade-venv/bin/pip install --no-cache-dir -r /autograder/source/requirements.txt
"""

RUN_AUTOGRADER = """#!/usr/bin/env bash
# Grades /autograder/submission with kinegrade's sandboxed notebook grader (see vendor/kinegrade/notebooks/gradescope.py).
set -u
ROOT="${KINEGRADE_GRADESCOPE_ROOT:-/autograder}"
PY="${KINEGRADE_PYTHON:-/autograder/kinegrade-venv/bin/python}"
chmod -R go-rwx "$ROOT/source"   # the key stays the grader's (Gradescope's advice: chmod o= the source)
export PYTHONPATH="$ROOT/source/vendor"
exec "$PY" -I -c 'import sys; sys.path.insert(0, sys.argv[1]); from kinegrade.notebooks.gradescope import main; sys.exit(main(sys.argv[2:]))' \\
    "$ROOT/source/vendor" --root "$ROOT"
"""


def vendored_files() -> dict:
    """This kinegrade's package files as an installed tree: ``vendor/kinegrade/...`` → bytes (no caches)."""
    import kinegrade

    out = {}

    def add(src: Path, dest: str, skip=()):
        for dirpath, dirnames, filenames in os.walk(src):
            rel_dir = Path(dirpath).relative_to(src)
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__" and not d.startswith(".")
                                 and not (rel_dir == Path(".") and d in skip))
            for name in sorted(filenames):
                if not name.endswith((".pyc", ".pyo")) and not name.startswith("."):
                    out[f"vendor/{dest}/{(rel_dir / name).as_posix()}"] = (Path(dirpath) / name).read_bytes()

    add(Path(kinegrade.__file__).resolve().parent, "kinegrade", skip=FLOORS)
    for floor in FLOORS:
        module = importlib.import_module(f"kinegrade.{floor}")
        add(Path(list(module.__path__)[0]).resolve(), f"kinegrade/{floor}")
    return out


def requirements() -> str:
    """kinegrade's own dependencies, pinned to the versions installed here (the ones that made the key)."""
    lines = []
    for req in metadata.requires("kinegrade") or []:
        if "extra ==" in req:
            continue
        name = re.split(r"[<>=!~;\[ ]", req, maxsplit=1)[0]
        lines.append(f"{name}=={metadata.version(name)}")
    return "\n".join(sorted(lines, key=str.lower)) + "\n"


def autograder_zip(key_dir, config: dict) -> bytes:
    """The bytes of ``autograder.zip`` for the key in ``key_dir`` (fixed dates: the same inputs give the same bytes)."""
    key_dir = Path(key_dir)
    entries = {"setup.sh": SETUP_SH.encode(), "run_autograder": RUN_AUTOGRADER.encode(),
               "requirements.txt": requirements().encode(),
               "config.json": (json.dumps(config, indent=2, sort_keys=True) + "\n").encode(),
               "key/key.json": (key_dir / "key.json").read_bytes(), "key/ikin_api.py": (key_dir / "ikin_api.py").read_bytes(),
               **vendored_files()}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if name in ("setup.sh", "run_autograder") else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, entries[name])
    return buf.getvalue()


def gradescope_config(match: str = "email", allow_weak_sandbox: bool = False, timeout: float = 180.0,
                      cell_timeout: float = 30.0, visibility: str = "visible") -> dict:
    """The runner's settings, checked: which Gradescope user field is the roster id, limits, visibility."""
    if match not in FIELDS:
        raise ValueError(f"--match: expected one of {', '.join(FIELDS)} (a Gradescope user field); got {match!r}")
    if visibility not in VISIBILITY:
        raise ValueError(f"--visibility: expected one of {', '.join(VISIBILITY)}; got {visibility!r}")
    for name, value in (("timeout", timeout), ("cell-timeout", cell_timeout)):
        if not value > 0:
            raise ValueError(f"--{name}: expected a positive number of seconds; got {value}")
    return {"match": match, "allow_weak_sandbox": bool(allow_weak_sandbox), "timeout": float(timeout),
            "cell_timeout": float(cell_timeout), "visibility": visibility}


def write_autograder(key_dir, path, config: dict) -> Path:
    """``autograder.zip`` for the key in ``key_dir``, written to ``path`` (mode 0600: it holds the key)."""
    path = Path(path)
    atomic_write(path, autograder_zip(key_dir, config), mode=0o600)
    return path


def write_gradescope(spec, roster, out_dir, config: dict, execute_solutions=True, force=False, progress=False,
                     jobs: int = 1) -> dict:
    """Assign the notebooks under ``out_dir`` and write ``out_dir/autograder.zip``; returns the paths."""
    from .assign import assign

    paths = assign(spec, roster, out_dir, execute_solutions=execute_solutions, force=force, progress=progress, jobs=jobs)
    paths["autograder"] = write_autograder(paths["key"], Path(out_dir) / "autograder.zip", config)
    return paths


# --- the runner, inside Gradescope's container ---------------------------------------------

def _metadata_users(path: Path) -> list:
    """Gradescope's users for this submission (a list of dicts), or [] if the file is unreadable."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_METADATA_BYTES + 1)
        data = json.loads(raw.decode("utf-8")) if len(raw) <= MAX_METADATA_BYTES else {}
    except (OSError, ValueError, RecursionError):
        return []
    users = data.get("users") if isinstance(data, dict) else None
    return [u for u in users if isinstance(u, dict)] if isinstance(users, list) else []


def match_student(users: list, roster, field: str):
    """(roster id or None, what was looked up): the first user whose ``field`` is a roster id (case ignored)."""
    by_low = {str(s).lower(): s for s in roster}
    tried = []
    for u in users:
        value = u.get(field)
        if value is None:
            continue
        tried.append(clean_text(str(value), 100))
        sid = by_low.get(str(value).strip().lower())
        if sid is not None:
            return sid, tried
    return None, tried


def find_notebook(submission: Path):
    """(path or None, message): the one ``.ipynb`` in the submission folder (links not followed)."""
    found = []
    for dirpath, dirnames, filenames in os.walk(submission, followlinks=False):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "__MACOSX")
        found += [Path(dirpath) / f for f in sorted(filenames) if f.endswith(".ipynb") and not f.startswith(".")]
    if len(found) == 1:
        return found[0], ""
    if not found:
        return None, "no .ipynb file was submitted"
    names = ", ".join(clean_text(str(p.relative_to(submission)), 80) for p in found[:5])
    return None, f"submit exactly one notebook; found {len(found)}: {names}"


def _test(part, visibility: str) -> dict:
    g = part.grade
    lines = [f"{part.points:g} of {part.max:g} points."]
    if g.format_error:
        lines.append(f"Could not read the answer: {g.format_error}")
    if g.feedback:
        lines.append(g.feedback)
    if g.diagnosis:
        lines.append(f"Diagnosis: {g.diagnosis}")
    return {"name": f"Problem {part.problem + 1}, {part.part} ({part.variable})", "score": part.points,
            "max_score": part.max, "status": "passed" if part.points >= part.max else "failed",
            "output": "\n".join(lines)[:4000], "output_format": "text", "visibility": visibility, "tags": [part.variable]}


def results_json(result, visibility: str, seconds: float) -> dict:
    """Gradescope's results.json for one :class:`~.results.StudentResult` (one test per part, in the workbook's order)."""
    notes = "\n".join(f"- {n}" for n in result.notes)
    status = "" if result.status == Status.OK else f"Status: {result.text}\n"
    return {"score": result.total, "execution_time": round(seconds, 3),
            "output": f"{status}Total {result.total:g} of {result.max:g} points.\n{notes}".strip()[:20000],
            "output_format": "text", "stdout_visibility": "hidden", "visibility": visibility,
            "tests": [_test(p, visibility) for p in result.parts.values()]}


def _zero(reason: str, visibility: str, max_points: float) -> dict:
    return {"score": 0.0, "output": clean_text(f"{reason} (0 of {max_points:g} points).", 2000), "output_format": "text",
            "stdout_visibility": "hidden", "visibility": visibility, "tests": []}


def run(root) -> int:
    """Grade the submission laid out under ``root`` as Gradescope lays it out; 0 when results.json was written."""
    from .batch import Job, grade_submission, key_digest, key_fingerprints, load_key, weak_sandbox_error
    from .gradebook import key_points
    from .sandbox import WEAK, Limits, detect_sandbox, kernel_python

    started = time.monotonic()
    root = Path(root)
    source, results = root / "source", root / "results" / "results.json"
    config = json.loads((source / "config.json").read_text(encoding="utf-8"))
    visibility = config.get("visibility", "visible")
    key = load_key(source / "key")
    max_points = key_points(key)
    kind = detect_sandbox(kernel_python())
    if kind in WEAK and not config.get("allow_weak_sandbox"):
        print(f"kinegrade: not graded: {weak_sandbox_error(kind)} (rebuild the zip with --allow-weak-sandbox to accept it)")
        return 2
    users = _metadata_users(root / "submission_metadata.json")
    sid, tried = match_student(users, key["roster"], config.get("match", "email"))
    if sid is None:
        looked = ", ".join(tried) or "none given"
        out = _zero(f"Your Gradescope {config.get('match', 'email')} ({looked}) is not on this assignment's roster, so "
                    "there is no variant to grade against; ask your instructor", visibility, max_points)
        atomic_write(results, json.dumps(out, indent=2) + "\n")
        return 0
    path, message = find_notebook(root / "submission")
    if path is None:
        atomic_write(results, json.dumps(_zero(message.capitalize(), visibility, max_points), indent=2) + "\n")
        return 0
    entry = key["students"][sid]
    job = Job(str(path), sid, entry, Limits(cell_timeout=float(config.get("cell_timeout", 30.0)),
                                            total_timeout=float(config.get("timeout", 180.0))),
              kind, {"ikin_api.py": (source / "key" / "ikin_api.py").read_bytes()}, key_digest(source / "key"),
              key_fingerprints(key), None, key.get("title", ""), None)
    result, _, _ = grade_submission(job)
    if result.status == Status.GRADER_ERROR:
        print(f"kinegrade: not graded: {result.text}")
        return 3
    out = results_json(result, visibility, time.monotonic() - started)
    atomic_write(results, json.dumps(out, indent=2) + "\n")
    return 0


def main(argv=None) -> int:
    """``run_autograder``'s entry point: ``--root`` is Gradescope's ``/autograder``."""
    parser = argparse.ArgumentParser(prog="kinegrade-gradescope", description="Grade one Gradescope submission.")
    parser.add_argument("--root", default="/autograder")
    args = parser.parse_args(argv)
    try:
        return run(args.root)
    except Exception as exc:  # no invented grade: Gradescope shows the staff a failed run, to be rerun
        print(f"kinegrade: not graded: {type(exc).__name__}: {clean_text(exc, 500)}")
        return 1


if __name__ == "__main__":
    sys.exit(main())
