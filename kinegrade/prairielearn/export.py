"""Export an assignment spec as a PrairieLearn course: questions, and the runtime they import.

    kinegrade export prairielearn SPEC --out COURSE_DIR

writes ``infoCourse.json`` (only when the course is new; an existing course keeps its own),
``questions/<assignment>/<problem>/{info.json, question.html, server.py}`` and
``serverFilesCourse/kinegrade_pl/``: the modules listed in :data:`RUNTIME`, copied under
the same relative paths, so their relative imports resolve as in kinegrade itself
(numpy and scipy only). The export is deterministic: the same spec gives byte-identical
files, and each question's ``uuid`` is derived from its question id.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import uuid
from dataclasses import dataclass
from pathlib import Path

from .. import __version__
from ..files import atomic_write
from ..problems import problem_type
from ..problems.spec import Spec, slugify
from ..templating import render
from .external import EXTERNAL_OPTIONS
from .workspace import WORKBOOK_REQUIRED, WORKSPACE_OPTIONS

NAMESPACE = uuid.UUID("6f1c3c1e-8a51-4c43-9a7e-6b0d6c1f2a10")
#: info.json keys PrairieLearn's strict question schema allows.
INFO_KEYS = {"uuid", "type", "title", "topic", "tags", "clientFiles", "clientTemplates", "template", "gradingMethod",
             "singleVariant", "showCorrectAnswer", "partialCredit", "options", "externalGradingOptions",
             "workspaceOptions", "dependencies", "sharingSets", "sharePublicly", "shareSourcePublicly", "preferences"}
COLOURS = ("blue3", "green3", "orange3", "purple3", "red3", "turquoise3", "yellow3", "pink3", "brown3", "gray3")

#: What ships to PrairieLearn, as paths inside the kinegrade package: pure math, the problem
#: model and catalogue, the figures' scenes and their SVG back end, the grader, the HTML and answer renderers, the runtime.
#: Nothing here may import matplotlib, jinja2, nbformat or tomllib.
RUNTIME = (
    "reference/__init__.py", "reference/_checks.py", "reference/_kernels.py", "reference/analytic_ik.py",
    "reference/dh.py", "reference/ik.py", "reference/poe.py", "reference/se3.py", "reference/statics.py",
    "reference/velocity.py",
    "problems/__init__.py", "problems/model.py", "problems/plain.py", "problems/tolerance.py", "problems/points.py", "problems/instance.py",
    "problems/diagnoses.py", "problems/policy.py", "problems/registry.py", "problems/options.py", "problems/text.py",
    "problems/steps.py",
    "problems/closed_form_steps.py", "problems/mistakes.py", "problems/solution_sets.py",
    "problems/robots/__init__.py", "problems/robots/model.py", "problems/robots/exact.py", "problems/robots/random.py",
    "problems/robots/named.py",
    "problems/figures/__init__.py", "problems/figures/scene.py",
    "problems/catalogue/__init__.py", "problems/catalogue/screws.py", "problems/catalogue/poe.py",
    "problems/catalogue/jacobians.py", "problems/catalogue/dh.py", "problems/catalogue/velocity.py",
    "problems/catalogue/statics.py", "problems/catalogue/ik.py",
    "grader/__init__.py", "grader/analytics.py", "grader/answers.py", "grader/compare.py", "grader/grading.py",
    "grader/ik.py", "grader/parse.py", "grader/records.py", "grader/results.py",
    "render/__init__.py", "render/html.py", "render/answers.py", "render/markdown.py", "render/plain.py", "render/sheet.py",
    "render/workbook.py", "render/figures/__init__.py", "render/figures/svg.py",
    "prairielearn/__init__.py", "prairielearn/runtime.py", "prairielearn/workspace.py", "prairielearn/external.py",
    "templates/notebooks/ikin_api.py",
)


@dataclass(frozen=True)
class ExportReport:
    course: Path
    questions: tuple
    created_course: bool
    topics: tuple
    tags: tuple
    removed: tuple = ()
    assessment: Path | None = None
    notes: tuple = ()  # what the instructor should know: when it is open, who can enroll, attempts


MANIFEST = ".kinegrade-export.json"
#: Our tags; PrairieLearn defines "numeric" itself, so ours are prefixed.
BASE_TAGS = ("kinegrade", "kinegrade-by-hand", "kinegrade-numeric")


def question_uuid(qid: str) -> str:
    return str(uuid.uuid5(NAMESPACE, qid))


def _difficulty(options: dict) -> str:
    if options.get("robot") == "general" or options.get("hand") is False:
        return "kinegrade-numeric"
    return "kinegrade-by-hand"


def _source(rel: str) -> Path:
    """Where a manifest path lives: installed, everything is under kinegrade/; in a checkout the
    subpackages are the top-level folders."""
    import importlib

    top, rest = rel.split("/", 1)
    package = importlib.import_module(f"kinegrade.{top}")
    return Path(package.__file__).resolve().parent / rest


def runtime_files() -> dict:
    """Relative path → bytes of the runtime copied to ``serverFilesCourse/``."""
    files = {f"kinegrade_pl/{rel}": _source(rel).read_bytes() for rel in RUNTIME}
    files["kinegrade_pl/__init__.py"] = (
        f'"""kinegrade {__version__}: the runtime of exported PrairieLearn questions (numpy and scipy only). '
        'Generated by `kinegrade export prairielearn`; do not edit."""\n\n'
        f'__version__ = "{__version__}"\n'
        f'#: This runtime\'s version and a digest of its files: two different runtimes never share an id.\n'
        f'RUNTIME_ID = "{runtime_id()}"\n').encode()
    return files


def runtime_id() -> str:
    """The version and a digest of the runtime's files, e.g. ``0.2.0+3f9a1c2d7e``."""
    digest = hashlib.sha256()
    for rel in RUNTIME:
        digest.update(rel.encode() + b"\0" + _source(rel).read_bytes() + b"\0")
    return f"{__version__}+{digest.hexdigest()[:10]}"


def _read_json_file(path: Path, what: str):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"--out: {what} {str(path)!r} is not valid JSON ({exc.msg}); fix it or remove it") from None


def _merge_info_course(out: Path, spec: Spec, topics, tags) -> bool:
    """Create infoCourse.json, or add the topics and tags this export uses to an existing one."""
    path = out / "infoCourse.json"
    created = not path.exists()
    info = {} if created else _read_json_file(path, "infoCourse.json")
    if created:
        info = {"uuid": question_uuid(f"course:{spec.course or spec.slug}"),
                "name": slugify(spec.course or spec.title)[:20].upper() or "KINEGRADE",
                "title": spec.course or spec.title, "topics": [], "tags": []}
    before = json.dumps(info, indent=2)
    have_topics = {t.get("name") for t in info.setdefault("topics", []) if isinstance(t, dict)}
    for t in topics:
        if t not in have_topics:
            info["topics"].append({"name": t, "color": COLOURS[len(info["topics"]) % len(COLOURS)], "description": f"Kinematics: {t}"})
    have_tags = {t.get("name") for t in info.setdefault("tags", []) if isinstance(t, dict)}
    for t in tags:
        if t not in have_tags:
            info["tags"].append({"name": t, "color": COLOURS[len(info["tags"]) % len(COLOURS)], "description": f"kinegrade: {t}"})
    if created or json.dumps(info, indent=2) != before:
        atomic_write(path, json.dumps(info, indent=2) + "\n")
    return created


def _check_owner(qroot: Path, spec: Spec) -> dict:
    """The manifest of an earlier export into ``qroot``; refuse one that belongs to another spec."""
    path = qroot / MANIFEST
    if not path.exists():
        if qroot.exists() and any(qroot.iterdir()):
            raise ValueError(f"--out: {str(qroot)!r} already holds questions kinegrade did not export; give the spec another id")
        return {}
    old = _read_json_file(path, "the export record")
    if old.get("title") != spec.title and not spec.explicit_id:
        raise ValueError(f"--out: questions/{spec.slug}/ holds the questions of the spec titled {old.get('title')!r}, "
                         f"and this spec's title {spec.title!r} gives the same folder; give this spec an explicit 'id' "
                         f"(a new one for another assignment, or {spec.slug!r} to replace that export)")
    return old


def export_date() -> str:
    """Today (UTC) at 00:00:01, or the day of ``SOURCE_DATE_EPOCH`` when it is set (a reproducible build)."""
    import datetime
    import os

    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    day = datetime.datetime.fromtimestamp(int(epoch), datetime.timezone.utc) if epoch and epoch.isdigit() \
        else datetime.datetime.now(datetime.timezone.utc)
    return day.strftime("%Y-%m-%dT00:00:01")


def _a_year_on(start: str) -> str:
    """The last second of the same day a year after ``start`` (28 February for a 29 February start).

    >>> _a_year_on("2026-09-01T00:00:01"), _a_year_on("2028-02-29T08:00:00")
    ('2027-09-01T23:59:59', '2029-02-28T23:59:59')
    """
    import datetime

    day = datetime.date.fromisoformat(start[:10])
    try:
        day = day.replace(year=day.year + 1)
    except ValueError:  # 29 February
        day = day.replace(year=day.year + 1, day=28)
    return f"{day.isoformat()}T23:59:59"


def _assessment(out: Path, spec: Spec, qids) -> tuple:
    """The course instance (created if missing) and this spec's assessment, with its points and access; (path, notes)."""
    pl = spec.prairielearn
    notes = []
    ci = out / "courseInstances" / pl["course_instance"]
    info_ci = ci / "infoCourseInstance.json"
    start = pl["release"] or export_date()
    if not info_ci.exists():
        end = _a_year_on(start)  # the staff extends it for another term
        atomic_write(info_ci, json.dumps({"uuid": question_uuid(f"courseInstance:{pl['course_instance']}"),
                                          "longName": spec.course or pl["course_instance"], "timezone": pl["timezone"],
                                          "selfEnrollment": {"enabled": pl["self_enrollment"]},
                                          "publishing": {"startDate": start, "endDate": end}}, indent=2) + "\n")
        notes.append(f"the course instance {pl['course_instance']} is published from {start} to {end} ({pl['timezone']}), "
                     + ("students may enroll themselves" if pl["self_enrollment"] else
                        "and students cannot enroll themselves: add them, or set prairielearn.self_enrollment = true"))
    date_control = {"release": {"date": start}}
    if pl["due"]:
        date_control["due"] = {"date": pl["due"]}
    else:
        notes.append("the assessment has no due date (prairielearn.due): it stays open until the course instance closes")
    attempts = pl["attempts"] if pl["type"] == "Exam" else 1
    points = [(p.points if attempts == 1 else [p.points] * attempts) for p in spec.problems]
    if pl["type"] == "Exam" and attempts == 1:
        notes.append("an Exam question has one attempt (set prairielearn.attempts for more)")
    assessment = {
        "uuid": question_uuid(f"assessment:{pl['course_instance']}/{spec.slug}"),
        "type": pl["type"], "title": spec.title, "set": pl["set"], "number": pl["number"],
        "accessControl": [{"dateControl": date_control}],
        "zones": [{"title": spec.title, "questions": [{"id": qid, "autoPoints": pts} for qid, pts in zip(qids, points)]}],
    }
    path = ci / "assessments" / spec.slug / "infoAssessment.json"
    atomic_write(path, json.dumps(assessment, indent=2) + "\n")
    return path, tuple(notes)


def export_course(spec: Spec, out_dir, workspace: bool = False) -> ExportReport:
    """Write the spec's questions, the runtime and the assessment under ``out_dir``.

    With ``workspace`` (or ``workspace = true`` on a problem) a question is a Jupyter workspace
    question: ``workspaceOptions`` for PrairieLearn's JupyterLab image, ``<pl-workspace>``, and
    per variant a workbook and ``ikin_api.py`` (:mod:`.workspace`).

    Into an existing course this adds or replaces only what this spec owns: its questions
    (``questions/<id>/``; a question dropped from the spec is removed), the runtime, its
    assessment, and the topics and tags it uses in ``infoCourse.json``; nothing else is touched.
    """
    out = Path(out_dir)
    topics, tags = [], list(BASE_TAGS)
    for p in spec.problems:
        pt = problem_type(p.type)
        if pt.topic not in topics:
            topics.append(pt.topic)
        if p.type not in tags:
            tags.append(p.type)
    qroot = out / "questions" / spec.slug
    old = _check_owner(qroot, spec)
    created = _merge_info_course(out, spec, topics, tags)
    for rel, data in runtime_files().items():
        atomic_write(out / "serverFilesCourse" / rel, data)
    rid = runtime_id()
    qids = []
    for p in spec.problems:
        pt = problem_type(p.type)
        qid = f"{spec.slug}/{p.id}"
        qdir = qroot / p.id
        info = {"uuid": question_uuid(qid), "type": "v3", "title": f"{spec.title}: {p.title}", "topic": pt.topic,
                "tags": ["kinegrade", p.type, _difficulty(p.options)]}
        ws = workspace or p.workspace
        variables = ws and spec.prairielearn["workbook"] == "variables"
        if ws:  # one variant per student, so the workspace is not reset by a new variant (PrairieLearn's advice)
            info |= {"singleVariant": True, "workspaceOptions": dict(WORKSPACE_OPTIONS)}
        if variables:  # the workbook is the answer: a required file, graded in PrairieLearn's Python grader image
            info |= {"gradingMethod": "External", "externalGradingOptions": EXTERNAL_OPTIONS,
                     "workspaceOptions": dict(WORKSPACE_OPTIONS, gradedFiles=list(WORKBOOK_REQUIRED))}
        if not set(info) <= INFO_KEYS:
            raise ValueError(f"info.json: keys {sorted(set(info) - INFO_KEYS)} are not in PrairieLearn's schema")
        atomic_write(qdir / "info.json", json.dumps(info, indent=2) + "\n")
        atomic_write(qdir / "question.html", render("prairielearn", "prairielearn/question.html.j2", title=p.title, workspace=ws,
                                                   variables=variables))
        docstring_title = p.title.replace("\\", "/").replace('"""', "'''")
        atomic_write(qdir / "server.py", render("prairielearn", "prairielearn/server.py.j2", title=docstring_title, type=p.type,
                                                version=__version__, runtime=rid, options=repr(dict(sorted(p.options.items()))),
                                                grading=repr({"points": float(p.points)} | p.grading.to_dict()),
                                                workspace=ws, variables=variables))
        qids.append(qid)
    removed = []
    for stale in sorted(set(old.get("questions", ())) - {q.split("/", 1)[1] for q in qids}):
        folder = qroot / stale
        if "/" not in stale and ".." not in stale and folder.is_dir():
            shutil.rmtree(folder)
            removed.append(f"{spec.slug}/{stale}")
    atomic_write(qroot / MANIFEST, json.dumps({"title": spec.title, "assignment": spec.slug, "runtime": rid,
                                               "questions": [p.id for p in spec.problems]}, indent=2) + "\n")
    assessment, notes = _assessment(out, spec, qids)
    if spec.prairielearn["workbook"] == "variables":
        boxed = [p.id for p in spec.problems if not (workspace or p.workspace)]
        notes += (("prairielearn.workbook = 'variables' grades workspace questions by their workbook in PrairieLearn's "
                   "external grader (prairielearn/grader-python; the course needs external grading enabled)"
                   + (f"; {', '.join(boxed)} are not workspace questions (--workspace) and are graded by their boxes"
                      if boxed else "")),)
    return ExportReport(out, tuple(qids), created, tuple(topics), tuple(tags), tuple(removed), assessment, notes)
