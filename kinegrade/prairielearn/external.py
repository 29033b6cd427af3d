"""PrairieLearn's external grader for workspace questions graded by the workbook's answer variables.

With ``workbook = "variables"`` in the spec's ``[prairielearn]`` table, a workspace question has no
answer boxes: the student fills the answer variables of ``Workbook.ipynb`` in JupyterLab and submits,
and PrairieLearn (``gradingMethod: External``) runs, in its ``prairielearn/grader-python`` image::

    /venv/bin/python3 -m kinegrade_pl.prairielearn.external

This reads ``/grade/data/data.json`` (the variant's seed and params; it also holds the correct
answers, so that folder is made root's alone first), checks the submitted
``/grade/student/Workbook.ipynb`` (a regular file, at most 5 MB, JSON in nbformat 4) and runs its
code cells in a child process as the image's unprivileged user (``ag``, else ``nobody``), under
rlimits and a deadline, in a scratch folder holding only ``ikin_api.py``. The child defines the
answer reader (:func:`kinegrade.grader.records.reader_source`) before any student code and writes
the records to a pipe; they are read back as untrusted (:func:`~kinegrade.grader.records.decode`)
and graded with the same instance, grader, points and policy as the boxes
(:func:`.runtime.instance_of`), so the same answers earn the same score.
``/grade/results/results.json`` gets the score, one test per part (its label, points, the
grader's feedback) and the cells that failed, each on one line; PrairieLearn's
``<pl-external-grader-results>`` escapes what it shows.

numpy only, with the rest of the runtime.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..grader import grade_instance
from ..grader.records import MAX_ANSWER_JSON, decode, read_records, reader_source
from ..problems.points import integer_weights
from ..render.plain import plain_text
from ..render.workbook import variable
from .workspace import MAX_WORKBOOK_BYTES, WORKBOOK, ikin_api_text, notebook_problem

#: What the variables mode's ``info.json`` says (PrairieLearn's maintained Python grader image).
EXTERNAL_OPTIONS = {"enabled": True, "image": "prairielearn/grader-python", "serverFilesCourse": ["kinegrade_pl/"],
                    "entrypoint": ["/venv/bin/python3", "-m", "kinegrade_pl.prairielearn.external"],
                    "environment": {"PYTHONPATH": "/grade/serverFilesCourse"}, "timeout": 120}
#: The student's cells: seconds in all, and the child's limits.
RUN_SECONDS = 60.0
LIMITS = {"RLIMIT_AS": 2 * 1024 ** 3, "RLIMIT_CPU": 60, "RLIMIT_NPROC": 64, "RLIMIT_FSIZE": 64 * 1024 ** 2}
USERS = ("ag", "nobody")

#: The child: the reader first, then each code cell; the records and the failed cells go to the pipe ``argv[1]``.
CHILD = r'''
import json, os, sys
fd = int(sys.argv[1])
job = json.loads(sys.stdin.read())
sys.stdin.close()
g = {"__name__": "__main__", "__builtins__": __builtins__}
exec(job["reader"], g)
read = g.pop(job["name"])
errors = []
for k, source in enumerate(job["cells"], 1):
    try:
        exec(compile(source, f"<cell {k}>", "exec"), g)
    except BaseException as exc:
        errors.append([k, type(exc).__name__, str(exc)[:200]])
        if isinstance(exc, (SystemExit, KeyboardInterrupt)):
            break
os.write(fd, json.dumps({"records": read(job["names"]).text, "errors": errors[:20]}).encode())
'''


def _line(text: str, limit: int = 300) -> str:
    """Student text on one line, without control characters."""
    return re.sub(r"[\x00-\x1f\x7f\u2028\u2029]+", " ", str(text))[:limit].strip()


def read_workbook(student_dir: Path):
    """The submitted workbook: ``(notebook, None)`` or ``(None, what is wrong)``, opened without following a link."""
    import stat

    try:
        fd = os.open(student_dir / WORKBOOK, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except FileNotFoundError:
        return None, f"no {WORKBOOK} was submitted"
    except OSError:
        return None, "it is not a regular file"
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None, "it is not a regular file"
        return notebook_problem(fh.read(MAX_WORKBOOK_BYTES + 1))


def code_cells(nb: dict) -> list:
    """The sources of the notebook's code cells, in order (lines joined, as Jupyter stores them)."""
    out = []
    for cell in nb["cells"]:
        if cell.get("cell_type") == "code":
            src = cell.get("source", "")
            out.append("".join(s for s in src if isinstance(s, str)) if isinstance(src, list) else str(src))
    return out


def _user():
    """``(uid, gid)`` the child runs as: the first of :data:`USERS` when we are root, else None (it runs as us).

    ``KINEGRADE_WORKBOOK_USER`` (set by the course in ``externalGradingOptions.environment``, never by a
    student) names another user, or ``self`` to run as the grader's own user (``kinegrade pl-test`` does, on a
    machine whose Python only root can run).
    """
    import pwd

    chosen = os.environ.get("KINEGRADE_WORKBOOK_USER")
    if os.geteuid() != 0 or chosen == "self":
        return None
    for name in ([chosen] if chosen else USERS):
        try:
            user = pwd.getpwnam(name)
            return user.pw_uid, user.pw_gid
        except KeyError:
            continue
    raise RuntimeError(f"none of the users {USERS} exists to run the workbook as")


def _limited(user):
    """The child's first act, before exec: drop to ``user`` (when given) and take the limits."""
    import resource

    if user is not None:
        os.setgroups([])
        os.setresgid(user[1], user[1], user[1])
        os.setresuid(user[0], user[0], user[0])
    for name, value in LIMITS.items():
        resource.setrlimit(getattr(resource, name), (value, value))


def run_workbook(cells: list, names: list, seconds: float = RUN_SECONDS):
    """Run ``cells`` in a child process; ``(records or None, notes)``. The child holds no key and no file of ours."""
    notes, user = [], _user()
    with tempfile.TemporaryDirectory(prefix="kg-workbook-") as scratch:
        Path(scratch, "ikin_api.py").write_text(ikin_api_text(), encoding="utf-8")
        if user is not None:
            os.chown(scratch, *user)
        os.chmod(scratch, 0o700)
        r, w = os.pipe()
        reader = "_kg_read"
        job = json.dumps({"reader": reader_source(reader), "name": reader, "cells": cells, "names": names})
        env = {"PATH": "/venv/bin:/usr/local/bin:/usr/bin:/bin", "HOME": scratch, "MPLBACKEND": "Agg",
               "MPLCONFIGDIR": os.path.join(scratch, ".matplotlib"), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
               "LANG": "C.UTF-8"}
        proc = subprocess.Popen([sys.executable, "-E", "-s", "-c", CHILD, str(w)], stdin=subprocess.PIPE,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=scratch, env=env,
                                pass_fds=(w,), start_new_session=True, preexec_fn=lambda: _limited(user))
        os.close(w)
        try:
            proc.stdin.write(job.encode())
            proc.stdin.close()
        except BrokenPipeError:
            pass
        got, deadline = b"", time.monotonic() + seconds
        try:
            while len(got) <= 2 * MAX_ANSWER_JSON + 65536:
                left = deadline - time.monotonic()
                if left <= 0:
                    notes.append(f"the notebook ran over {seconds:g} s and was stopped")
                    break
                ready, _, _ = select.select([r], [], [], min(left, 0.5))
                if ready:
                    chunk = os.read(r, 65536)
                    if not chunk:
                        break
                    got += chunk
        finally:
            os.close(r)
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
    try:
        out = json.loads(got.decode("utf-8")) if got else None
    except (ValueError, UnicodeDecodeError, RecursionError):
        out = None
    if not isinstance(out, dict):
        notes.append("the notebook stopped before its answers could be read" if not notes else notes.pop())
        return None, notes
    for e in out.get("errors", [])[:20] if isinstance(out.get("errors"), list) else []:
        if isinstance(e, list) and len(e) == 3:
            notes.append(_line(f"cell {e[0]}: {e[1]}: {e[2]}"))
    return read_records(out.get("records")), notes


def grade_workbook(data: dict, nb: dict, seconds: float = RUN_SECONDS) -> dict:
    """PrairieLearn's ``results.json`` for a submitted workbook ``nb`` of the variant in ``data``."""
    from .runtime import instance_of

    setup = data["params"]["external"]
    inst = instance_of(data, setup["type"], setup["options"], setup["grading"])
    view = inst.student_view()
    names = [variable(0, slot.name) for slot in view.slots]
    records, notes = run_workbook(code_cells(nb), names, seconds)
    subs = {}
    for slot, name in zip(view.slots, names):
        subs[slot.name] = decode((records or {}).get(name))  # as the notebook grader reads them
    result = grade_instance(inst, subs)
    weights = dict(zip([p.name for p in inst.parts], integer_weights([p.points for p in inst.parts])))
    tests = [{"name": f"{plain_text(part.prompt)} ({name})", "points": round(weights[part.name] * float(result.grades[part.name].score), 6),
              "max_points": weights[part.name], "message": _line(result.grades[part.name].feedback, 500)}
             for part, name in zip(inst.parts, names)]
    total = sum(weights.values())
    score = sum(t["points"] for t in tests) / total if total else 0.0
    return {"gradable": True, "score": score, "tests": tests,
            "message": "The answer variables of Workbook.ipynb were graded, after running its code cells from the top.",
            "output": "\n".join(notes[:20])}


def main(grade_dir=None) -> int:
    """Grade the job under ``grade_dir`` (PrairieLearn's ``/grade``; ``KINEGRADE_GRADE_DIR`` overrides it)."""
    root = Path(grade_dir or os.environ.get("KINEGRADE_GRADE_DIR", "/grade"))
    (root / "results").mkdir(exist_ok=True)
    try:
        data = json.loads((root / "data" / "data.json").read_text(encoding="utf-8"))
        if os.geteuid() == 0:
            os.chmod(root / "data", 0o700)  # the correct answers: out of the student's reach before their code runs
        nb, problem = read_workbook(root / "student")
        if problem:
            results = {"gradable": False, "format_errors": [f"The {WORKBOOK} submitted cannot be graded: {problem}."]}
        else:
            results = grade_workbook(data, nb)
    except Exception as exc:  # never a traceback for the student: the job is marked ungradable, with the reason
        results = {"gradable": False, "format_errors": [f"kinegrade could not grade this submission ({type(exc).__name__})."]}
    (root / "results" / "results.json").write_text(json.dumps(results), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
