"""``kinegrade notebooks grade``: grade a folder of submitted notebooks without trusting them.

The pipeline per student, all of it inside that student's error boundary: find the file
(:mod:`.submissions`), read it as an untrusted file, check its version fingerprint, run it
in a sandboxed kernel (:mod:`.run`), decode the answers that came back (:mod:`.answers`),
grade each instance with :func:`kinegrade.grader.grade_instance` in this trusted process,
and render the feedback (:mod:`.feedback`). The key never enters the student's process,
and nothing printed or patched in there can change a grade. Whatever one submission does,
every roster student gets a row.

The batch runs in a process pool (or on a Dask cluster) and appends one fsynced line per
finished student to ``results.jsonl``, so a re-run resumes without losing or duplicating
rows; rows that ended in a grader error, or were graded against another key, are graded
again. Outputs: ``grades.csv``, ``feedback/<id>.html|.md``, ``report.html``, ``results.jsonl``.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from ..files import atomic_write, read_json
from ..grader import grade_instance
from ..problems.instance import Instance
from .answers import decode
from .feedback import feedback, safe_feedback
from .gradebook import key_points, write_gradebook
from .lms import LMS, lms_csv
from .run import RunResult, run_notebook
from .sandbox import WEAK, Limits, describe_sandbox, detect_sandbox, kernel_python
from .submissions import Rejected, match_files, read_mapping, read_notebook
from .untrusted import clean_text, terminal_safe

NOT_ATTEMPTED = "not attempted"
GRADER_ERROR = "grader error"
MISSING = "missing submission"


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to grade one submission (picklable, for pools and Dask)."""

    path: str
    student: str
    entry: dict
    limits: Limits
    kind: str
    files: dict
    key_digest: str
    fingerprints: dict = field(default_factory=dict)
    kernel_python: str | None = None
    title: str = ""
    note: str | None = None
    spare: bool = False  # a process-pool batch: this worker keeps the next kernel started ahead (fresh for each student)
    forked: bool = False  # kernels forked from the worker's pre-imported zygote into each fresh sandbox


def load_key(key_dir) -> dict:
    path = Path(key_dir) / "key.json"
    if not path.is_file():
        raise ValueError(f"--key: no key.json in {str(key_dir)!r} (written by `kinegrade notebooks assign`)")
    return read_json("--key", path)


def key_fingerprints(key: dict) -> dict:
    """Each student's workbook fingerprint (who a submitted workbook was made for), from the key record."""
    return {s: e.get("fingerprint") for s, e in key["students"].items() if e.get("fingerprint")}


def key_digest(key_dir) -> str:
    """A short digest of the key file: rows graded against another key are graded again."""
    return hashlib.sha256((Path(key_dir) / "key.json").read_bytes()).hexdigest()[:16]


def _version_check(nb, job: Job):
    """(status or None, note or None): whether the workbook was made for this student's variant."""
    meta = nb.metadata.get("kinegrade") if isinstance(nb.metadata, dict) else None
    expected = job.fingerprints.get(job.student)
    found = meta.get("fingerprint") if isinstance(meta, dict) else None
    if not isinstance(found, str) or expected is None:
        return None, "the workbook carries no version fingerprint; graded against this student's variant"
    if found == expected:
        return None, None
    owner = next((s for s, f in job.fingerprints.items() if f == found), None)
    if owner is not None:
        return f"this is the workbook made for {owner}, not for this student: not graded", None
    return "this notebook was made for another version of the assignment (another key): not graded", None


def _attempted(answers: dict, variables) -> bool:
    return any(isinstance(answers.get(v), dict) and answers[v].get("kind") not in ("none", "missing", None)
               for v, _, _ in variables)


def grade_submission(job: Job) -> dict:
    """Run and grade one notebook; always returns a result row, whatever the notebook does."""
    started = time.monotonic()
    row = {"student": job.student, "status": "ok", "notes": [], "parts": {}, "total": 0.0, "sandbox": job.kind,
           "key": job.key_digest, "max": 0.0}
    nb, html, md = None, None, None
    try:
        instances = [Instance.from_dict(d) for d in job.entry["instances"]]
        variables = job.entry["variables"]
        row["max"] = float(sum(i.points for i in instances))
        if job.note:
            row["notes"].append(job.note)
        run = RunResult()
        try:
            nb = read_notebook(job.path)
            status, note = _version_check(nb, job)
            if note:
                row["notes"].append(note)
            if status:
                raise Rejected(status)
            files = dict(job.files)
            run = run_notebook(nb, [v for v, _, _ in variables], job.kind, job.limits, files,
                               kernel_python(job.kernel_python), spare=job.spare, forked=job.forked)
            row["status"] = run.status
            row["kernel"] = "forked" if run.forked else "started"
            row["notes"] += run.notes
            if run.status == "ok" and not _attempted(run.answers, variables):
                row["status"] = NOT_ATTEMPTED
        except Rejected as exc:
            row["status"] = str(exc)
            nb = None if "not graded" in str(exc) or nb is None else nb
        by_problem = {}
        for var, k, part_name in variables:
            by_problem.setdefault(k, {})[part_name] = decode(run.answers.get(var))
        for k, inst in enumerate(instances):
            result = grade_instance(inst, by_problem.get(k, {}))
            for r in result.rows():
                var = next(v for v, kk, name in variables if kk == k and name == r["part"])
                row["parts"][var] = {"points": r["points"], "max": r["max"], "score": r["score"],
                                     "diagnosis": r["diagnosis"] or None, "feedback": clean_text(r["feedback"], 2000),
                                     "format_error": clean_text(r["format_error"], 300) if r["format_error"] else None}
            row["total"] += result.total
        row["total"] = round(row["total"], 10)
    except Exception as exc:  # an infrastructure failure must still give a row (and is graded again on resume)
        row.update(status=clean_text(f"{GRADER_ERROR}: {type(exc).__name__}: {exc}", 300), parts={}, total=0.0)
    row["notes"] = [clean_text(n, 300) for n in row["notes"]][:50]
    row["seconds"] = round(time.monotonic() - started, 3)
    try:
        html, md = feedback(nb, row, job.title)
    except Exception:
        html, md = safe_feedback(row, job.title)
    row["feedback_html"], row["feedback_md"] = html, md
    return row


def _read_results(path: Path) -> dict:
    """Finished rows by student; a half-written or foreign line (an interrupted run) is dropped."""
    done = {}
    if not path.exists():
        return done
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and isinstance(row.get("student"), str):
                done[row["student"]] = row
    return done


def _append(path: Path, row: dict):
    line = json.dumps({k: v for k, v in row.items() if not k.startswith("feedback_")}, sort_keys=True, allow_nan=False)
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(line + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _keep(row, digest) -> bool:
    """Whether a finished row stands on resume (not a grader error, graded against this key)."""
    status = row.get("status", "")
    return not str(status).startswith(GRADER_ERROR) and row.get("key", digest) == digest


def weak_sandbox_error(kind: str) -> str:
    return (f"--allow-weak-sandbox: bubblewrap is not usable here, so the kernels would run in the {kind!r} fallback "
            f"({describe_sandbox(kind)}). Install bubblewrap and run as root, or pass --allow-weak-sandbox to grade "
            "anyway (the report will say so)")


def grade_notebooks(submissions, key_dir, out, jobs=None, scheduler=None, timeout=180.0, cell_timeout=30.0,
                    rerun=False, sandbox=None, progress=True, allow_weak_sandbox=False, mapping=None,
                    kernel_python_path=None, lms=()) -> dict:
    """Grade every notebook in ``submissions`` against the key in ``key_dir``; write the outputs under ``out``.

    Parameters
    ----------
    mapping : path, optional
        A ``file,student`` CSV for submissions whose names match no roster id.
    kernel_python_path : path, optional
        The interpreter kernels run with (a dedicated environment); default: this one.
    allow_weak_sandbox : bool
        Grade even where bubblewrap cannot be used (see :mod:`.sandbox`); the report names it.
    lms : sequence of str
        Also write the gradebook CSV each of these LMSs imports (``"canvas"``, ``"moodle"``; :mod:`.lms`).
    """
    bad = [x for x in lms if x not in LMS]
    if bad:
        raise ValueError(f"--lms: expected one of {', '.join(LMS)}; got {bad[0]!r}")
    key = load_key(key_dir)
    digest = key_digest(key_dir)
    ikin = (Path(key_dir) / "ikin_api.py").read_bytes()
    submissions = Path(submissions)
    if not submissions.is_dir():
        raise ValueError(f"SUBMISSIONS_DIR: {str(submissions)!r} is not a folder")
    python = kernel_python(kernel_python_path)
    kind = sandbox or detect_sandbox(python)
    if kind in WEAK and not allow_weak_sandbox:
        raise ValueError(weak_sandbox_error(kind))
    limits = Limits(cell_timeout=float(cell_timeout), total_timeout=float(timeout))
    roster = key["roster"]
    matches, strangers = match_files(submissions, roster, read_mapping(mapping, roster) if mapping else None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results_path = out / "results.jsonl"
    done = {} if rerun else {s: r for s, r in _read_results(results_path).items() if s in roster}
    if rerun and results_path.exists():
        results_path.unlink()
    redo = {s for s, r in done.items() if not _keep(r, digest) or (r.get("status") == MISSING and s in matches)}
    done = {s: r for s, r in done.items() if s not in redo}
    atomic_write(results_path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in done.values()))
    todo = [s for s in roster if s in matches and s not in done]
    rows = dict(done)
    max_points = key_points(key)
    for sid in roster:
        if sid not in matches and sid not in done:
            rows[sid] = {"student": sid, "status": MISSING, "notes": [], "parts": {}, "total": 0.0,
                         "max": max_points, "sandbox": kind, "key": digest}
            _append(results_path, rows[sid])
    fingerprints = key_fingerprints(key)
    jobs = jobs or os.cpu_count() or 1
    # A zygote and kernels started ahead pay for themselves from about three notebooks per worker.
    warm = len(todo) >= 3 * jobs
    job_list = [Job(str(matches[s].path), s, key["students"][s], limits, kind, {"ikin_api.py": ikin}, digest,
                    fingerprints, kernel_python_path, key.get("title", ""), matches[s].note, spare=warm and not scheduler,
                    forked=warm) for s in todo]
    finished = 0

    def record(row):
        nonlocal finished
        finished += 1
        html, md = row.pop("feedback_html", None), row.pop("feedback_md", None)
        sid = row["student"]
        try:
            if html is not None:
                atomic_write(out / "feedback" / f"{sid}.html", html)
                atomic_write(out / "feedback" / f"{sid}.md", md)
        except Exception as exc:  # a full disk or the like: the row still counts, and says so
            row["notes"] = row.get("notes", []) + [f"feedback not written ({type(exc).__name__})"]
        _append(results_path, row)
        rows[sid] = row
        if progress:
            print(f"\rgraded {finished}/{len(todo)}: {terminal_safe(sid, 40)} ({terminal_safe(row['status'], 40)})".ljust(90),
                  end="", file=sys.stderr, flush=True)

    def lost(job, exc):  # the worker itself died (a pool or cluster failure): a row anyway
        return {"student": job.student, "status": clean_text(f"{GRADER_ERROR}: the worker was lost ({type(exc).__name__})", 200),
                "notes": [], "parts": {}, "total": 0.0, "max": max_points, "sandbox": kind, "key": digest}

    if job_list and scheduler:
        from dask.distributed import Client, as_completed as dask_completed

        client = Client(scheduler)
        try:
            futures = {client.submit(grade_submission, j, pure=False): j for j in job_list}
            for fut in dask_completed(futures):
                try:
                    record(fut.result())
                except Exception as exc:
                    record(lost(futures[fut], exc))
        finally:
            client.close()
    elif job_list:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {pool.submit(grade_submission, j): j for j in job_list}
            for fut in as_completed(futures):
                try:
                    record(fut.result())
                except Exception as exc:
                    record(lost(futures[fut], exc))
    if progress and job_list:
        print(file=sys.stderr)
    weak = kind in WEAK
    write_gradebook(out, key, rows, kind, strangers, weak_allowed=weak)
    notes = []
    for name in lms:
        filename, text, more = lms_csv(name, key, rows)
        atomic_write(out / filename, text)
        notes += more
    return {"notes": notes, "graded": len(todo), "resumed": len(done), "missing": [s for s in roster if s not in matches],
            "not_on_roster": strangers, "sandbox": kind, "rows": [rows[s] for s in roster]}
