"""Export an assignment spec as a PrairieLearn course (questions plus a self-contained runtime).

    kinegrade export prairielearn SPEC --out COURSE_DIR

writes ``infoCourse.json`` (only when the course is new; an existing course keeps
its own), ``questions/<assignment>/<problem>/{info.json, question.html, server.py}``
and ``serverFilesCourse/kinegrade_pl/``: a copy of kinegrade's reference solver,
problem generators and grader, which the questions import (numpy and scipy only).
The export is deterministic: the same spec gives byte-identical files, and each
question's ``uuid`` is derived from its question id, so re-exports keep it.
"""

from __future__ import annotations

import json
import uuid
from dataclasses import dataclass
from pathlib import Path

import jinja2

from . import __version__
from .problems import problem_type
from .problems.spec import Spec, slugify
from .problemset import atomic_write

NAMESPACE = uuid.UUID("6f1c3c1e-8a51-4c43-9a7e-6b0d6c1f2a10")
#: info.json keys PrairieLearn's strict question schema allows.
INFO_KEYS = {"uuid", "type", "title", "topic", "tags", "clientFiles", "clientTemplates", "template", "gradingMethod",
             "singleVariant", "showCorrectAnswer", "partialCredit", "options", "externalGradingOptions",
             "workspaceOptions", "dependencies", "sharingSets", "sharePublicly", "shareSourcePublicly", "preferences"}
COLOURS = ("blue3", "green3", "orange3", "purple3", "red3", "turquoise3", "yellow3", "pink3", "brown3", "gray3")


@dataclass(frozen=True)
class ExportReport:
    course: Path
    questions: tuple
    created_course: bool
    topics: tuple
    tags: tuple


def _env():
    loader = jinja2.PackageLoader("kinegrade.templates", "prairielearn")
    return jinja2.Environment(loader=loader, variable_start_string="[[", variable_end_string="]]",
                              block_start_string="[%", block_end_string="%]", comment_start_string="[#",
                              comment_end_string="#]", keep_trailing_newline=True,
                              autoescape=False, undefined=jinja2.StrictUndefined)


def question_uuid(qid: str) -> str:
    return str(uuid.uuid5(NAMESPACE, qid))


def _difficulty(options: dict) -> str:
    if options.get("robot") == "general" or options.get("hand") is False:
        return "numeric"
    return "by-hand"


def runtime_files() -> dict:
    """Relative path → bytes of the runtime copied to ``serverFilesCourse/``."""
    from . import grader, problems, reference

    root = Path(__file__).resolve().parent
    files = {
        "kinegrade_pl/__init__.py": (f'"""kinegrade {__version__}: the runtime of exported PrairieLearn questions '
                                     '(numpy and scipy only). Generated; do not edit."""\n\n'
                                     f'__version__ = "{__version__}"\n').encode(),
        "kinegrade_pl/pl.py": (root / "plruntime.py").read_bytes(),
    }
    for name, pkg in (("reference", reference), ("problems", problems), ("grader", grader)):
        for f in sorted(Path(pkg.__file__).resolve().parent.glob("*.py")):
            files[f"kinegrade_pl/{name}/{f.name}"] = f.read_bytes()
    return files


def export_course(spec: Spec, out_dir) -> ExportReport:
    """Write the spec's questions and the runtime under ``out_dir``."""
    out = Path(out_dir)
    env = _env()
    topics, tags, qids = [], ["kinegrade", "by-hand", "numeric"], []
    for p in spec.problems:
        pt = problem_type(p.type)
        if pt.topic not in topics:
            topics.append(pt.topic)
        if p.type not in tags:
            tags.append(p.type)
    created = not (out / "infoCourse.json").exists()
    if created:
        info_course = {
            "uuid": question_uuid(f"course:{spec.course or spec.slug}"),
            "name": slugify(spec.course or spec.title)[:20].upper() or "KINEGRADE",
            "title": spec.course or spec.title,
            "topics": [{"name": t, "color": COLOURS[k % len(COLOURS)], "description": f"Kinematics: {t}"} for k, t in enumerate(topics)],
            "tags": [{"name": t, "color": COLOURS[k % len(COLOURS)], "description": f"kinegrade tag {t}"} for k, t in enumerate(tags)],
        }
        atomic_write(out / "infoCourse.json", json.dumps(info_course, indent=2) + "\n")
    for rel, data in runtime_files().items():
        atomic_write(out / "serverFilesCourse" / rel, data)
    for p in spec.problems:
        pt = problem_type(p.type)
        qid = f"{spec.slug}/{p.id}"
        qdir = out / "questions" / spec.slug / p.id
        info = {"uuid": question_uuid(qid), "type": "v3", "title": f"{spec.title}: {p.title}", "topic": pt.topic,
                "tags": ["kinegrade", p.type, _difficulty(p.options)]}
        assert set(info) <= INFO_KEYS
        atomic_write(qdir / "info.json", json.dumps(info, indent=2) + "\n")
        atomic_write(qdir / "question.html", env.get_template("question.html.j2").render(title=p.title))
        atomic_write(qdir / "server.py", env.get_template("server.py.j2").render(
            title=p.title, type=p.type, version=__version__, options=repr(dict(sorted(p.options.items())))))
        qids.append(qid)
    return ExportReport(out, tuple(qids), created, tuple(topics), tuple(tags))
