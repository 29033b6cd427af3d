"""``kinegrade notebooks assign``: a Jupyter workbook per student, its solution, and the key.

    DIR/students/<id>.ipynb     statement (Markdown, math, embedded figure), a parameters cell,
                                one marked answer cell per part; ikin_api.py beside them
    DIR/solutions/<id>.ipynb    answers and worked steps filled in, executed (folder 0700, files 0600)
    DIR/key/key.json            what the grader needs (folder 0700, file 0600, never in students/)

A workbook is built from the student view of each instance only: its parameters cell
holds the given data, which never equals an asked part.
"""

from __future__ import annotations

import base64
import hashlib
import json
import os
from dataclasses import replace
from functools import lru_cache, partial
from importlib.resources import files
from pathlib import Path

import nbformat

from ..files import atomic_write, validate_ids
from ..parallel import Lost, map_unordered
from ..progress import Progress
from ..render.figures.mpl import render as render_figure
from ..problems.instance import StudentView
from ..problems.spec import Spec, instances_for
from ..render.sheet import problem_sheet
from ..render.workbook import variable, workbook as build_workbook
from ..templating import render

@lru_cache(maxsize=32)
def _embedded(figure) -> str:
    """A figure (the student view's scene, hashable) as base64 PNG, drawn once for a student's workbook and solution alike."""
    return base64.b64encode(render_figure(figure, "png")).decode()


def ikin_api() -> bytes:
    """The ``ikin_api.py`` beside every workbook (IKinBody/IKinSpace with Modern Robotics' semantics)."""
    return files("kinegrade.templates").joinpath("notebooks", "ikin_api.py").read_bytes()


def workbook(spec: Spec, student: str, views, keys=None, fingerprint: str | None = None):
    """A student's workbook from their student views; with ``keys`` (key views) the solution notebook.

    ``fingerprint`` (see :func:`fingerprint`) goes into the notebook's metadata, so the
    grader can tell a workbook made for another version. The layout is the one workbook
    builder's (:mod:`kinegrade.render.workbook`); the notebook is validated against nbformat's schema.
    """
    if not all(isinstance(v, StudentView) for v in views):
        raise TypeError("workbook takes StudentViews: a workbook is built from the student view only")
    meta = {"assignment": spec.slug, "student": student, "solution": keys is not None}
    if fingerprint:
        meta["fingerprint"] = fingerprint
    sheets = [problem_sheet(keys[k] if keys is not None else v, k + 1, p.title)
              for k, (v, p) in enumerate(zip(views, spec.problems))]
    intro = render("markdown", "notebooks/intro.md.j2", title=spec.title, student=student)
    nb = nbformat.from_dict(build_workbook(sheets, intro=intro, metadata={"kinegrade": meta}, figure_png=_embedded, self_check=True))
    nbformat.validate(nb)
    return nb


def student_notebook(spec: Spec, student: str, instances, fingerprint=None):
    """The workbook a student receives (from the student views of ``instances``)."""
    return workbook(spec, student, [i.student_view() for i in instances], fingerprint=fingerprint)


def solution_notebook(spec: Spec, student: str, instances, fingerprint=None):
    """The filled-in, worked solution of a student's workbook."""
    return workbook(spec, student, [i.student_view() for i in instances], [i.key_view() for i in instances],
                    fingerprint=fingerprint)


def fingerprint(assignment: str, student: str, instances) -> str:
    """A short digest of one student's variant (assignment id, student, instances): which version a workbook is.

    Examples
    --------
    >>> len(fingerprint("hw3", "ada", []))
    20
    """
    return _fingerprint(assignment, student, [i.to_dict() for i in instances])


def _fingerprint(assignment: str, student: str, instance_dicts) -> str:
    body = json.dumps([assignment, student, instance_dicts], sort_keys=True, allow_nan=False)
    return hashlib.sha256(body.encode()).hexdigest()[:20]


def key_entry(spec: Spec, student: str, instances) -> dict:
    """One student's entry in the key: their instances, the fingerprint of their workbook, each part's variable."""
    dicts = [i.to_dict() for i in instances]
    return {"instances": dicts, "fingerprint": _fingerprint(spec.slug, student, dicts),
            "variables": [[variable(k, p.name), k, p.name] for k, i in enumerate(instances) for p in i.parts]}


def key_record(spec: Spec, students, entries, roster_rows=None) -> dict:
    """What the grader needs: each student's :func:`key_entry` (``entries``, by id), the roster, the problems.

    The roster's other columns (name, e-mail, ...) are kept for the gradebook.
    """
    rows = roster_rows or {}
    fields = []
    for r in rows.values():
        fields += [c for c in r if c not in fields and c != "student"]
    return {"assignment": spec.slug, "title": spec.title, "roster": list(students), "roster_fields": fields,
            "roster_columns": {sid: {c: rows.get(sid, {}).get(c, "") for c in fields} for sid in students},
            "students": {sid: entries[sid] for sid in students},
            "problems": [{"id": p.id, "type": p.type, "title": p.title, "points": p.points, "grading": p.grading.to_dict()}
                         for p in spec.problems],
            "policy": policy_digest(spec), "late": spec.late}


def policy_digest(spec: Spec) -> str:
    """A digest of the course's grading policy over the whole assignment: what the key was made under."""
    return hashlib.sha256("|".join(f"{p.id}:{p.points}:{p.grading.digest}" for p in spec.problems).encode()).hexdigest()[:12]


def example_secrets() -> set:
    """The secrets of the example specs shipped with kinegrade (anyone can read them, so no course may use them)."""
    from ..problems.spec import example_spec_path, load_spec

    out = set()
    for path in files("kinegrade.problems").joinpath("specs").iterdir():
        if path.name.endswith(".toml"):
            try:
                out.add(load_spec(example_spec_path(path.name[:-5])).secret)
            except ValueError:
                pass
    return out


def _existing_key(keydir: Path):
    path = keydir / "key.json"
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def assign(spec: Spec, roster, out_dir, execute_solutions=True, force=False, allow_example_secret=False,
           progress=False, jobs: int = 1) -> dict:
    """Write students/, solutions/ and key/ under ``out_dir``; return the paths.

    Parameters
    ----------
    roster : list of str, or dict
        Student ids, or ids mapped to their roster rows (columns kept in the gradebook).
    force : bool
        Replace a key already in ``out_dir`` (students may hold workbooks made from it:
        those are then reported as made for another version).
    allow_example_secret : bool
        Accept the secret of a shipped example spec (only for sample courses: anyone can
        read it and regenerate every variant).
    progress : bool
        Print a progress bar on standard error.
    jobs : int
        Worker processes; each runs its students' solution notebooks in one kernel of its own,
        reset between students. The files are the same, byte for byte, whatever ``jobs`` is.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"--jobs: expected a positive number of worker processes; got {jobs!r}")
    out = Path(out_dir)
    roster_rows = dict(roster) if isinstance(roster, dict) else {}
    students = validate_ids(list(roster))
    if not allow_example_secret and spec.secret in example_secrets():
        raise ValueError("spec: its secret is the one in kinegrade's shipped example specs, which anyone can read "
                         "(and with it regenerate every student's variant and the key); set your own with "
                         "secret_file = \"...\" or secret_env = \"...\"")
    keydir = out / "key"
    old = _existing_key(keydir)
    messages = []
    if old is not None:
        if not force:
            n = len(old.get("roster", [])) if isinstance(old, dict) else 0
            raise ValueError(f"--out: {str(out)!r} already holds a key (assignment {old.get('assignment')!r}, {n} students); "
                             "students may already have its workbooks. Pass --force to replace it: workbooks made "
                             "from the old key will then be graded as made for another version")
        pinned = old.get("assignment") if isinstance(old, dict) else None
        if pinned and not spec.explicit_id and pinned != spec.slug and isinstance(pinned, str):
            spec = replace(spec, slug=pinned)  # the id pinned by the first assign keeps every variant
            messages.append(f"kept the assignment id {pinned!r} of the existing key (the spec has no 'id'; "
                            "its title changed), so every student keeps their variant")
        messages.append(f"replaced the key in {keydir} (--force)")
    ikin = ikin_api()
    for d, mode in (("students", 0o755), ("solutions", 0o700)):
        (out / d).mkdir(parents=True, exist_ok=True)
        os.chmod(out / d, mode)
    keydir.mkdir(parents=True, exist_ok=True)
    os.chmod(keydir, 0o700)
    entries = _write_workbooks(spec, students, out, execute_solutions, ikin, jobs, progress)
    atomic_write(out / "students" / "ikin_api.py", ikin)
    atomic_write(out / "solutions" / "ikin_api.py", ikin, mode=0o600)
    atomic_write(keydir / "key.json", json.dumps(key_record(spec, students, entries, roster_rows), sort_keys=True,
                                                 allow_nan=False) + "\n", mode=0o600)
    atomic_write(keydir / "ikin_api.py", ikin, mode=0o600)
    return {"students": out / "students", "solutions": out / "solutions", "key": keydir, "messages": messages,
            "written": len(entries)}


def _write_one(spec: Spec, sid: str, out: Path, kernel) -> dict:
    """Write a student's workbook and solution; return their key entry."""
    instances = instances_for(spec, sid)
    entry = key_entry(spec, sid, instances)
    fp = entry["fingerprint"]
    atomic_write(out / "students" / f"{sid}.ipynb", nbformat.writes(student_notebook(spec, sid, instances, fp)))
    sol = solution_notebook(spec, sid, instances, fp)
    if kernel is not None:
        sol = _execute_trusted(sol, kernel)
    atomic_write(out / "solutions" / f"{sid}.ipynb", nbformat.writes(sol), mode=0o600)
    return entry


def _write_chunk(spec: Spec, sids, out: Path, execute: bool, ikin: bytes) -> dict:
    """Workbooks and executed solutions of ``sids``: one kernel for all of them, its namespace reset between students.

    Returns each student's key entry, by id (so the key is not computed again in the parent); each student
    done counts in the progress count this process inherited (:func:`_inherit_count`).
    """
    from contextlib import nullcontext

    from .sandbox import Kernel, KernelSpec, Limits

    context = Kernel(KernelSpec.of("local", Limits(cell_timeout=120, total_timeout=600 + 60 * len(sids)),
                                   {"ikin_api.py": ikin})) if execute else nullcontext()
    entries = {}
    with context as kernel:
        for sid in sids:
            entries[sid] = _write_one(spec, sid, out, kernel)
            if _COUNT.get("done") is not None:
                _COUNT["done"].add()
    return entries


_COUNT = {}


def _inherit_count(done):
    _COUNT["done"] = done  # a synchronized count reaches a worker only by inheritance, at its start


def _write_workbooks(spec, students, out, execute, ikin, jobs, progress) -> dict:
    """Every student's workbook and solution, in ``jobs`` processes (forked: they share the imports and the spec).

    Returns every student's key entry, by id; a worker's error is raised here.
    """
    jobs = max(1, min(jobs, len(students)))
    chunks = [tuple(students[k::jobs]) for k in range(jobs)]
    entries = {}
    with Progress("assign", len(students), progress) as bar:
        work = partial(_write_chunk, spec, out=out, execute=execute, ikin=ikin)
        for _, outcome in map_unordered(work, chunks, jobs, here=jobs == 1, context="fork", initializer=_inherit_count,
                                        initargs=(bar.shared(),), poll=bar.refresh):
            if isinstance(outcome, Lost):
                raise outcome.error
            entries.update(outcome)
        _COUNT.clear()
    return entries


#: One request runs a whole solution: the namespace emptied of what the last student's solution defined,
#: then each cell as the kernel runs a cell (IPython's run_cell: magics, display hook, history), the
#: request failing at the first cell that fails. The runner deletes its own name with the rest, before the first cell.
_RUN_SOLUTION = """def _kg_run_solution(cells):
    shell = get_ipython()
    for name in [n for n in shell.user_ns if n not in shell.user_ns_hidden]:
        del shell.user_ns[name]
    for source in cells:
        if not shell.run_cell(source, store_history=True).success:
            raise RuntimeError("a solution cell failed")
_kg_run_solution({cells!r})"""


def _execute_trusted(nb, kernel):
    """Run a solution notebook (our own code) in a warm local kernel, the last student's names gone first.

    The cells go in one request (a round trip per cell cost four times the cells themselves). A
    solution runs silently, so that request's outputs are every cell's: none. If it printed,
    displayed or failed, the notebook is run again the slow way, one request per cell after a
    full ``%reset``, so each cell gets its own outputs and a failure is reported as before.
    """
    from .sandbox import RunStatus

    cells = [cell for cell in nb.cells if cell.cell_type == "code" and "self-check" not in cell.metadata.get("tags", [])]
    run = kernel.execute(_RUN_SOLUTION.format(cells=[cell.source for cell in cells]))  # the check is the student's to run
    if run.status == RunStatus.OK and not run.outputs:
        for cell in cells:
            cell.outputs = []
        return nb
    kernel.execute("get_ipython().run_line_magic('reset', '-f')", collect=False)
    for cell in cells:
        run = kernel.execute(cell.source)
        cell.outputs = run.outputs
        if run.status != RunStatus.OK:
            raise RuntimeError(f"a solution notebook failed to run ({run.status}: {run.error}); this is a bug in kinegrade")
    return nb
