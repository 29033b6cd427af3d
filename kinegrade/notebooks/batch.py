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
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from ..files import atomic_write, read_json, student_key
from ..grader import Grade, grade_instance
from ..parallel import Lost, map_unordered
from ..progress import Progress
from ..problems.instance import Instance
from .answers import decode
from .feedback import feedback, feedback_markdown, safe_feedback, with_header
from .gradebook import key_points, write_gradebook
from .lms import LMS, lms_csv
from .late import apply_late, read_submitted_at
from .overrides import apply_overrides, stored_overrides
from .results import PartResult, Status, StudentResult
from .run import RunResult, run_notebook
from .sandbox import WEAK, KernelSpec, Limits, describe_sandbox, detect_sandbox, kernel_python
from .submissions import Rejected, file_digest, match_files, read_mapping, read_notebook
from .untrusted import one_line, terminal_safe


@dataclass(frozen=True)
class GradingConfig:
    """What every submission of a batch is graded with: the kernel to run it in, the key, the assignment's title."""

    kernel: KernelSpec
    key_digest: str
    fingerprints: dict = field(default_factory=dict)
    policy: str = ""  # the digest of the grading policy the key was made under
    title: str = ""
    spare: bool = False  # a process-pool batch: each worker keeps the next kernel started ahead (fresh for each student)


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to grade one submission (picklable, for pools and Dask)."""

    path: str
    student: str
    entry: dict
    config: GradingConfig
    note: str | None = None
    digest: str = ""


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


#: Statuses whose workbook ran (its answers, or their absence, are what is graded).
RAN = (Status.OK, Status.NOT_ATTEMPTED, Status.KERNEL_FAILED)


class NotTheirs(Exception):
    """The workbook was made for someone else or from another key: ``status`` says which, the message how."""

    def __init__(self, status: Status, message: str):
        super().__init__(message)
        self.status = status


def _version_check(nb, job: Job):
    """A note (or None) on how the workbook was matched; :class:`NotTheirs` if it was made for another variant."""
    meta = nb.metadata.get("kinegrade") if isinstance(nb.metadata, dict) else None
    fingerprints = job.config.fingerprints
    expected = fingerprints.get(job.student)
    found = meta.get("fingerprint") if isinstance(meta, dict) else None
    if not isinstance(found, str) or expected is None:
        return "the workbook carries no version fingerprint; graded against this student's variant"
    if found == expected:
        return None
    owner = next((s for s, f in fingerprints.items() if f == found), None)
    if owner is not None:
        raise NotTheirs(Status.OTHER_STUDENT, f"this is the workbook made for {owner}, not for this student: not graded")
    raise NotTheirs(Status.OTHER_KEY, "this notebook was made for another version of the assignment (another key): not graded")


def _attempted(answers: dict, variables) -> bool:
    return any(isinstance(answers.get(v), dict) and answers[v].get("kind") not in ("none", "missing", None)
               for v, _, _ in variables)


#: A grading worker's own data limit (its heap; a kernel and its relay set their own): even a bug in reading a
#: kernel's messages cannot take the host, and the worker it ends costs only that student's row.
WORKER_MEMORY_BYTES = 1024 ** 3


def limit_worker_memory(limit: int = WORKER_MEMORY_BYTES) -> None:
    """Cap this process's data segment at ``limit`` bytes (the soft limit: what it starts may set its own)."""
    import resource

    _, hard = resource.getrlimit(resource.RLIMIT_DATA)
    resource.setrlimit(resource.RLIMIT_DATA, (limit if hard == resource.RLIM_INFINITY else min(limit, hard), hard))


def grade_submission(job: Job) -> tuple:
    """Run and grade one notebook: ``(StudentResult, feedback HTML, feedback Markdown)``, whatever the notebook does."""
    started = time.monotonic()
    config = job.config
    base = {"student": job.student, "sandbox": config.kernel.sandbox, "key": config.key_digest, "policy": config.policy,
            "digest": job.digest}
    notes = [job.note] if job.note else []
    nb, top = None, 0.0
    try:
        instances = [Instance.from_dict(d) for d in job.entry["instances"]]
        variables = job.entry["variables"]
        top = float(sum(i.points for i in instances))
        status, detail, kernel, run = Status.OK, "", "", RunResult()
        try:
            nb = read_notebook(job.path)
            note = _version_check(nb, job)
            if note:
                notes.append(note)
            run = run_notebook(nb, [v for v, _, _ in variables], config.kernel, spare=config.spare)
            kernel = "forked" if run.forked else "started"
            notes += run.notes
            if run.failure:
                status, detail = Status.KERNEL_FAILED, run.failure
            elif not _attempted(run.answers, variables):
                status = Status.NOT_ATTEMPTED
            if run.errors and not run.failure:  # graded as far as it ran; the row says cells crashed
                detail = f"{status.value}; {run.errors} cell{'s' if run.errors > 1 else ''} raised an error (see the notes)"
        except Rejected as exc:
            status, detail = Status.REJECTED_FILE, str(exc)
        except NotTheirs as exc:
            status, detail = exc.status, str(exc)
        by_problem = {}
        for var, k, part_name in variables:
            # A workbook that was not run (another student's, a rejected file) says why on every part, not "never set".
            by_problem.setdefault(k, {})[part_name] = (decode(run.answers.get(var)) if status in RAN else
                                                       Grade(0.0, f"Not graded: {detail}.", None, None, {"missing": True}))
        parts = {}
        for k, inst in enumerate(instances):
            graded = grade_instance(inst, by_problem.get(k, {}))
            for var, kk, name in variables:
                if kk == k:
                    parts[var] = PartResult.of(var, k, name, graded.points[name], graded.max_points[name], graded.grades[name])
        result = StudentResult(status=status, detail=detail, notes=tuple(notes), parts=parts, max=top, kernel=kernel,
                               seconds=round(time.monotonic() - started, 3), **base)
    except Exception as exc:  # an infrastructure failure must still give a row (and is graded again on resume)
        result = StudentResult(status=Status.GRADER_ERROR, detail=f"{type(exc).__name__}: {exc}", notes=tuple(notes),
                               max=top, seconds=round(time.monotonic() - started, 3), **base)
    shown = nb if result.status.shows_notebook else None
    try:
        html, md = feedback(shown, result, config.title)
    except Exception:
        html, md = safe_feedback(result, config.title)
    return result, html, md


def _read_results(path: Path) -> dict:
    """Finished results by student; a half-written, foreign or older line (an interrupted run, another version) is dropped."""
    done = {}
    if not path.exists():
        return done
    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            result = StudentResult.from_json(line)
            if result is not None:
                done[result.student] = result
    return done


def _append(path: Path, result: StudentResult):
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(result.to_json() + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _keep(result: StudentResult, digest) -> bool:
    """Whether a finished result stands on resume (not a grader error, graded against this key)."""
    return result.status != Status.GRADER_ERROR and result.key == digest


def weak_sandbox_error(kind: str) -> str:
    return (f"--allow-weak-sandbox: bubblewrap is not usable here, so the kernels would run in the {kind!r} fallback "
            f"({describe_sandbox(kind)}). Install bubblewrap and run as root, or pass --allow-weak-sandbox to grade "
            "anyway (the report will say so)")


def grade_notebooks(submissions, key_dir, out, jobs=None, scheduler=None, timeout=180.0, cell_timeout=30.0,
                    rerun=False, sandbox=None, progress=True, allow_weak_sandbox=False, mapping=None,
                    kernel_python_path=None, lms=(), students=None, overrides=None, submitted_at=None) -> dict:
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
    students : sequence of str, optional
        Regrade these students (``--student``), whatever their files; no other graded row is touched.
    overrides : path, optional
        An instructor's ``student,part,score,reason`` CSV (:mod:`.overrides`), kept in ``out`` and applied after
        this and every later grading.
    submitted_at : path, optional
        A ``student,time`` CSV of when each student handed in, for the spec's ``[late]`` policy (:mod:`.late`).

    A rerun keeps each finished row unless its file's content changed since it was graded (each row records its
    file's hash): those, and only those, are graded again, each named (with why) in the result's ``regraded``.
    """
    bad = [x for x in lms if x not in LMS]
    if bad:
        raise ValueError(f"--lms: expected one of {', '.join(LMS)}; got {bad[0]!r}")
    for name, value in (("timeout", timeout), ("cell-timeout", cell_timeout)):
        if not value > 0:
            raise ValueError(f"--{name}: expected a positive number of seconds; got {value}")
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"--jobs: expected a positive integer; got {jobs}")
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
    roster = key["roster"]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    adjustments = stored_overrides(out, overrides, key)  # both checked before any grading
    times = read_submitted_at(submitted_at, roster) if submitted_at else {}
    matches, strangers = match_files(submissions, roster, read_mapping(mapping, roster) if mapping else None)
    results_path = out / "results.jsonl"
    done = {} if rerun else {s: r for s, r in _read_results(results_path).items() if s in roster}
    if rerun and results_path.exists():
        results_path.unlink()
    chosen = _chosen(students, roster)
    current = {s: file_digest(m.path) for s, m in matches.items()}
    changed = sorted((s for s, r in done.items() if s in matches and r.digest and current[s] != r.digest), key=roster.index)
    redo = {s for s, r in done.items() if not _keep(r, digest) or (r.status == Status.MISSING and s in matches)}
    if chosen is None:
        redo |= set(changed)
    else:
        redo = (redo & chosen) | (chosen & set(done))  # --student: those, and nobody else's graded row
    said = {s: "graded again: the file changed since it was graded" for s in changed if s in redo}
    said |= {s: "graded again (--student)" for s in (chosen or ()) if s in done and s not in said}
    policy = key.get("policy", "")
    repoliced = {s for s in redo if done[s].key != digest and done[s].policy != policy and done[s].status != Status.MISSING}
    done = {s: r for s, r in done.items() if s not in redo}
    atomic_write(results_path, "".join(r.to_json() + "\n" for r in done.values()))
    todo = [s for s in roster if s in matches and s not in done]
    rows = dict(done)
    max_points = key_points(key)
    for sid in roster:
        if sid not in matches and sid not in done:
            rows[sid] = StudentResult(sid, Status.MISSING, max=max_points, sandbox=kind, key=digest, policy=policy)
            _append(results_path, rows[sid])
    jobs = jobs or os.cpu_count() or 1
    # A zygote and kernels started ahead pay for themselves from about three notebooks per worker.
    warm = len(todo) >= 3 * jobs
    limits = Limits(cell_timeout=float(cell_timeout), total_timeout=float(timeout))
    config = GradingConfig(kernel=KernelSpec.of(kind, limits, {"ikin_api.py": ikin}, python, forked=warm), key_digest=digest,
                           fingerprints=key_fingerprints(key), policy=policy, title=key.get("title", ""),
                           spare=warm and not scheduler)
    regraded = "graded again: the key's grading policy (credit, tolerances, part points) changed since the last grading"
    job_list = [Job(path=str(matches[s].path), student=s, entry=key["students"][s], config=config,
                    note="; ".join(n for n in (matches[s].note, regraded if s in repoliced else None, said.get(s)) if n) or None,
                    digest=current[s])
                for s in todo]
    with Progress("graded", len(job_list), progress and bool(job_list)) as bar:
        for job, outcome in map_unordered(grade_submission, job_list, jobs, scheduler=scheduler,
                                          initializer=limit_worker_memory):
            if isinstance(outcome, Lost):  # the worker itself died (a pool or cluster failure): a row anyway
                result = StudentResult(job.student, Status.GRADER_ERROR,
                                       one_line(f"the worker was lost: {type(outcome.error).__name__}: {outcome.error}", 240), max=max_points,
                                       sandbox=kind, key=digest)
                html, md = None, None
            else:
                result, html, md = outcome
            try:
                if html is not None:
                    atomic_write(out / "feedback" / f"{job.student}.html", html)
                    atomic_write(out / "feedback" / f"{job.student}.md", md)
            except Exception as exc:  # a full disk or the like: the row still counts, and says so
                result = result.with_notes(f"feedback not written ({type(exc).__name__})")
            _append(results_path, result)
            rows[job.student] = result
            bar.step(note=f"{terminal_safe(job.student, 40)} ({terminal_safe(result.text, 40)})")
    weak = kind in WEAK
    flagged = {s for s, m in matches.items() if "_late_" in m.path.name.lower() and s not in times}
    shown = in_force(rows, key, adjustments, times, flagged)
    write_gradebook(out, key, shown, kind, strangers, weak_allowed=weak)
    _refresh_feedback(out, key, shown)
    notes = []
    for name in lms:
        filename, text, more = lms_csv(name, key, shown)
        atomic_write(out / filename, text)
        notes += more
    return {"notes": notes, "graded": len(todo), "resumed": len(done), "missing": [s for s in roster if s not in matches],
            "not_on_roster": strangers, "sandbox": kind, "rows": [shown[s] for s in roster], "regraded": said,
            "changed_kept": [s for s in changed if s not in redo]}


def in_force(rows: dict, key: dict, overrides, times: dict, flagged=()) -> dict:
    """The scores in force (copies of ``rows``, which stay as graded in results.jsonl): parts set by hand, then the
    spec's late policy, then totals set by hand (:mod:`.overrides`, :mod:`.late`)."""
    shown = apply_overrides(rows, [o for o in overrides if o.target != "total"])
    shown = apply_late(shown, key.get("late"), times, flagged)
    return apply_overrides(shown, [o for o in overrides if o.target == "total"])


def _refresh_feedback(out: Path, key: dict, rows: dict) -> None:
    """Each feedback page's header, and its Markdown, say the score in force (and any adjustment, and why)."""
    title = key.get("title", "")
    for sid, row in rows.items():
        page = out / "feedback" / f"{sid}.html"
        if page.is_file():
            atomic_write(page, with_header(page.read_text(encoding="utf-8"), row, title))
            atomic_write(out / "feedback" / f"{sid}.md", feedback_markdown(row, title))


def _chosen(students, roster):
    """The roster ids ``--student`` names (case and NFC ignored), or None when it names none; an id off the roster is an error."""
    if not students:
        return None
    by_key = {student_key(s): s for s in roster}
    unknown = [s for s in students if student_key(s) not in by_key]
    if unknown:
        raise ValueError(f"--student: not on this key's roster: {', '.join(repr(s) for s in unknown[:5])}")
    return {by_key[student_key(s)] for s in students}
