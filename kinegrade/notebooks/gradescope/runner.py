"""Gradescope's notebook autograder, run: what ``run_autograder`` does inside Gradescope's container.

Per submission, :func:`main` reads ``/autograder/submission_metadata.json`` (Gradescope's
users; the first one on the roster is graded, ``config.json``'s ``match`` field names which
user field holds the roster id), finds the one ``.ipynb`` in ``/autograder/submission/``,
grades it with the same sandboxed grader as ``notebooks grade`` (:func:`..batch.grade_submission`)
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
import json
import os
import sys
import time
from pathlib import Path

from ...files import atomic_write
from ..results import Status
from ..untrusted import clean_text, one_line
from ..late import apply_late
from .matching import match_student, roster_index

MAX_METADATA_BYTES = 1024 ** 2


def _metadata(path: Path) -> dict:
    """Gradescope's ``submission_metadata.json`` (a dict), or {} if the file is unreadable."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_METADATA_BYTES + 1)
        data = json.loads(raw.decode("utf-8")) if len(raw) <= MAX_METADATA_BYTES else {}
    except (OSError, ValueError, RecursionError):
        return {}
    return data if isinstance(data, dict) else {}


def _metadata_users(data: dict) -> list:
    """Gradescope's users for this submission (a list of dicts)."""
    users = data.get("users")
    return [u for u in users if isinstance(u, dict)] if isinstance(users, list) else []


def submitted_at(data: dict):
    """When Gradescope says the submission was made (``created_at``, ISO 8601 with its offset), or None."""
    import datetime as dt

    when = data.get("created_at")
    try:
        t = dt.datetime.fromisoformat(str(when).replace("Z", "+00:00")) if isinstance(when, str) and len(when) < 64 else None
    except ValueError:
        return None
    return t if t is not None and t.tzinfo is not None else None


def find_notebook(submission: Path):
    """(path or None, message): the one ``.ipynb`` (any case: ``HW.IPYNB``) in the submission folder (links not followed)."""
    found = []
    for dirpath, dirnames, filenames in os.walk(submission, followlinks=False):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and d != "__MACOSX")
        found += [Path(dirpath) / f for f in sorted(filenames) if f.lower().endswith(".ipynb") and not f.startswith(".")]
    if len(found) == 1:
        return found[0], ""
    if not found:
        return None, "no .ipynb file was submitted"
    names = ", ".join(clean_text(str(p.relative_to(submission)), 80) for p in found[:5])
    return None, f"submit exactly one notebook; found {len(found)}: {names}"


def _test(part, visibility: str) -> dict:
    g = part.grade
    lines = [f"{part.points:g} of {part.max:g} points."]  # each line below is one line: no student text starts one
    if g.format_error:
        lines.append(one_line(f"Could not read the answer: {g.format_error}"))
    if g.feedback:
        lines.append(one_line(g.feedback))
    if g.diagnosis:
        lines.append(one_line(f"Diagnosis: {g.diagnosis}"))
    return {"name": f"Problem {part.problem + 1}, {part.part} ({part.variable})", "score": part.points,
            "max_score": part.max, "status": "passed" if part.points >= part.max else "failed",
            "output": "\n".join(lines)[:4000], "output_format": "text", "visibility": visibility, "tags": [part.variable]}


def results_json(result, visibility: str, seconds: float) -> dict:
    """Gradescope's results.json for one :class:`~.results.StudentResult` (one test per part, in the workbook's order)."""
    notes = "\n".join(f"- {one_line(n)}" for n in result.notes)
    status = "" if result.status == Status.OK else f"Status: {one_line(result.text)}\n"
    return {"score": result.total, "execution_time": round(seconds, 3),
            "output": f"{status}Total {result.total:g} of {result.max:g} points.\n{notes}".strip()[:20000],
            "output_format": "text", "stdout_visibility": "hidden", "visibility": visibility,
            "tests": [_test(p, visibility) for p in result.parts.values()]}


def _zero(reason: str, visibility: str, max_points: float) -> dict:
    return {"score": 0.0, "output": one_line(f"{reason} (0 of {max_points:g} points).", 2000), "output_format": "text",
            "stdout_visibility": "hidden", "visibility": visibility, "tests": []}


def run(root) -> int:
    """Grade the submission laid out under ``root`` as Gradescope lays it out; 0 when results.json was written."""
    from ..batch import GradingConfig, Job, grade_submission, key_digest, key_fingerprints, load_key, weak_sandbox_error
    from ..gradebook import key_points
    from ..sandbox import WEAK, KernelSpec, Limits, detect_sandbox, kernel_python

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
    metadata = _metadata(root / "submission_metadata.json")
    users = _metadata_users(metadata)
    field = config.get("match", "email")
    index = roster_index(key["roster"], key.get("roster_columns", {}), key.get("roster_fields", []), field)
    sid, tried = match_student(users, index, field)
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
    limits = Limits(cell_timeout=float(config.get("cell_timeout", 30.0)), total_timeout=float(config.get("timeout", 180.0)))
    grading = GradingConfig(kernel=KernelSpec.of(kind, limits, {"ikin_api.py": (source / "key" / "ikin_api.py").read_bytes()}),
                            key_digest=key_digest(source / "key"), fingerprints=key_fingerprints(key),
                            policy=key.get("policy", ""), title=key.get("title", ""))
    job = Job(path=str(path), student=sid, entry=key["students"][sid], config=grading)
    result, _, _ = grade_submission(job)
    if result.status == Status.GRADER_ERROR:
        print(f"kinegrade: not graded: {result.text}")
        return 3
    when = submitted_at(metadata)
    if key.get("late") and when is not None:  # the spec's [late] policy, from Gradescope's own submission time
        result = apply_late({sid: result}, key["late"], {sid: when})[sid]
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
