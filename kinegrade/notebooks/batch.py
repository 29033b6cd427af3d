"""``kinegrade notebooks grade``: grade a folder of submitted notebooks without trusting them.

The pipeline per student (each step inside that student's error boundary): read the
submission, run it in a sandboxed kernel (:mod:`.run`), decode the answers that came back
(:mod:`.answers`), grade each instance with :func:`kinegrade.grader.grade_instance` in this
trusted process, and render the feedback (:mod:`.gradebook`). The key never enters the
student's process, and nothing printed or patched in there can change a grade.

The batch runs in a process pool (or on a Dask cluster) and appends one fsynced line per
finished student to ``results.jsonl``, so a re-run resumes without losing or duplicating
rows. Outputs: ``grades.csv``, ``feedback/<id>.html|.md``, ``report.html``, ``results.jsonl``.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from ..files import atomic_write, read_json
from ..grader import grade_instance
from ..problems.model import Instance
from .answers import decode
from .gradebook import feedback, write_gradebook
from .run import RunResult, run_notebook
from .sandbox import BASE_UID, Limits, detect_sandbox


class Rejected(Exception):
    """The submission cannot be run (empty, not a notebook); the message is the gradebook status."""


_SLOT = None


def _init_slot(counter):
    global _SLOT
    with counter.get_lock():
        _SLOT = counter.value
        counter.value += 1


def load_key(key_dir) -> dict:
    path = Path(key_dir) / "key.json"
    if not path.is_file():
        raise ValueError(f"--key: no key.json in {str(key_dir)!r} (written by `kinegrade notebooks assign`)")
    return read_json("--key", path)


def _read_notebook(path):
    import nbformat

    raw = Path(path).read_bytes()
    if not raw.strip():
        raise Rejected("empty file")
    try:
        nb = nbformat.reads(raw.decode("utf-8", errors="replace"), as_version=4)
        nbformat.validate(nb)
    except Exception as exc:
        raise Rejected(f"not a valid notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})") from None
    return nb


def grade_submission(path, student, entry, limits: Limits, kind: str, ikin: bytes, slot: int | None = None) -> dict:
    """Run and grade one notebook; always returns a result row, whatever the notebook does."""
    slot = _SLOT if slot is None else slot
    uid = BASE_UID + 1 + (slot or 0)
    started = time.monotonic()
    instances = [Instance.from_dict(d) for d in entry["instances"]]
    variables = entry["variables"]
    row = {"student": student, "status": "ok", "notes": [], "parts": {}, "total": 0.0, "sandbox": kind,
           "max": float(sum(i.points for i in instances))}
    nb, run = None, RunResult()
    try:
        nb = _read_notebook(path)
        run = run_notebook(nb, [v for v, _, _ in variables], kind, uid, limits, ikin)
        row["status"], row["notes"] = run.status, run.notes
    except Rejected as exc:
        row["status"] = str(exc)
    except Exception as exc:  # an infrastructure failure must still give a row
        row["status"] = f"grader error: {type(exc).__name__}: {exc}"
    by_problem = {}
    for var, k, part_name in variables:
        by_problem.setdefault(k, {})[part_name] = decode(run.answers.get(var))
    for k, inst in enumerate(instances):
        result = grade_instance(inst, by_problem.get(k, {}))
        for r in result.rows():
            var = next(v for v, kk, name in variables if kk == k and name == r["part"])
            row["parts"][var] = {"points": r["points"], "max": r["max"], "score": r["score"], "diagnosis": r["diagnosis"] or None,
                                 "feedback": r["feedback"], "format_error": r["format_error"] or None}
        row["total"] += result.total
    row["total"] = round(row["total"], 10)
    row["seconds"] = round(time.monotonic() - started, 3)
    row["feedback_html"], row["feedback_md"] = feedback(nb, row)
    return row


def _read_results(path: Path) -> dict:
    """Finished rows by student; a half-written last line (an interrupted run) is dropped."""
    done = {}
    if not path.exists():
        return done
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        done[row["student"]] = row
    return done


def _append(path: Path, row: dict):
    line = json.dumps({k: v for k, v in row.items() if not k.startswith("feedback_")}, sort_keys=True, allow_nan=False)
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(line + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def grade_notebooks(submissions, key_dir, out, jobs=None, scheduler=None, timeout=180.0, cell_timeout=30.0,
                    rerun=False, sandbox=None, progress=True) -> dict:
    """Grade every ``<id>.ipynb`` in ``submissions``; write the outputs under ``out``."""
    key = load_key(key_dir)
    ikin = (Path(key_dir) / "ikin_api.py").read_bytes()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    kind = sandbox or detect_sandbox()
    limits = Limits(cell_timeout=float(cell_timeout), total_timeout=float(timeout))
    submissions = Path(submissions)
    if not submissions.is_dir():
        raise ValueError(f"SUBMISSIONS_DIR: {str(submissions)!r} is not a folder")
    roster = key["roster"]
    files = {p.stem: p for p in sorted(submissions.glob("*.ipynb"))}
    results_path = out / "results.jsonl"
    done = {} if rerun else _read_results(results_path)
    if rerun and results_path.exists():
        results_path.unlink()
    elif done:
        atomic_write(results_path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in done.values()))
    todo = [s for s in roster if s in files and s not in done]
    rows = dict(done)
    for sid in roster:
        if sid not in files and sid not in done:
            rows[sid] = {"student": sid, "status": "missing submission", "notes": [], "parts": {}, "total": 0.0,
                         "max": float(sum(p["points"] for p in key["problems"])), "sandbox": kind}
            _append(results_path, rows[sid])
    strangers = sorted(set(files) - set(roster))
    jobs = jobs or os.cpu_count() or 1
    finished = 0

    def record(row):
        nonlocal finished
        finished += 1
        html, md = row.pop("feedback_html", None), row.pop("feedback_md", None)
        if html is not None:
            atomic_write(out / "feedback" / f"{row['student']}.html", html)
            atomic_write(out / "feedback" / f"{row['student']}.md", md)
        _append(results_path, row)
        rows[row["student"]] = row
        if progress:
            print(f"\rgraded {finished}/{len(todo)}: {row['student']} ({row['status']})".ljust(70), end="", file=sys.stderr, flush=True)

    if todo and scheduler:
        from dask.distributed import Client, as_completed as dask_completed

        client = Client(scheduler)
        futures = [client.submit(grade_submission, str(files[s]), s, key["students"][s], limits, kind, ikin, i % max(jobs, 1), pure=False)
                   for i, s in enumerate(todo)]
        for fut in dask_completed(futures):
            record(fut.result())
        client.close()
    elif todo:
        counter = multiprocessing.get_context("spawn").Value("i", 0)
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_init_slot, initargs=(counter,)) as pool:
            futures = [pool.submit(grade_submission, str(files[s]), s, key["students"][s], limits, kind, ikin) for s in todo]
            for fut in as_completed(futures):
                record(fut.result())
    if progress and todo:
        print(file=sys.stderr)
    write_gradebook(out, key, rows, kind, strangers)
    return {"graded": len(todo), "resumed": len(done), "missing": [s for s in roster if s not in files],
            "not_on_roster": strangers, "sandbox": kind, "rows": [rows[s] for s in roster]}
