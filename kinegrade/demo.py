"""``kinegrade demo``: a complete sample course from the shipped demo spec.

Its layout is a contract: ``problems/`` (instances as JSON, figures, a Markdown problem set
with answers), ``prairielearn/`` (a course with one question per type), ``notebooks/`` (a
three-student notebook assignment, and ``autograder.zip`` for Gradescope), ``moodle/``
(``quiz.xml``: a Moodle question bank, two Cloze variants per problem), ``exam/`` (two exam
versions with keys), ``handouts/`` (the sample variant's handout, no answers) and ``keys/``
(its HTML/Markdown/LaTeX key and an index).
"""

from __future__ import annotations

from pathlib import Path

from .documents.exam import write_exam
from .documents.handout import write_handouts
from .documents.keys import SAMPLE, write_keys
from .documents.problemset import write_problem_set
from .moodle.export import write_moodle
from .notebooks.assign import assign
from .notebooks.gradescope import gradescope_config, write_autograder
from .prairielearn.export import export_course
from .problems.spec import example_spec_path, instances_for, load_spec

SAMPLE_ROSTER = ("ada", "grace", "alan")


def write_demo(out, progress=False) -> dict:
    """Write the sample course under ``out``; return what was written, by name (``progress``: bars on stderr)."""
    out = Path(out)
    spec = load_spec(example_spec_path("demo"))
    md = write_problem_set(instances_for(spec, SAMPLE), out / "problems", f"{spec.title}: one problem of every type")
    course = export_course(spec, out / "prairielearn")
    notebooks = assign(load_spec(example_spec_path("jacobians")), SAMPLE_ROSTER, out / "notebooks", force=True,
                       allow_example_secret=True, progress=progress)  # sample data: the example secret is the point
    autograder = write_autograder(notebooks["key"], out / "notebooks" / "autograder.zip", gradescope_config())
    moodle = write_moodle(spec, 2, out / "moodle" / "quiz.xml")
    exam = write_exam(spec, 2, out / "exam", progress=progress)
    handouts = write_handouts(spec, [SAMPLE], out / "handouts", progress=progress)
    write_keys(spec, [SAMPLE], out / "keys", progress=progress)
    return {"problem set": md, "instances": out / "problems" / "all.json",
            "PrairieLearn course": f"{course.course} ({len(course.questions)} questions; `kinegrade pl-test` runs them)",
            "notebooks": f"{notebooks['students'].parent} ({len(SAMPLE_ROSTER)} students; `kinegrade notebooks grade` grades them)",
            "Gradescope autograder": autograder,
            "Moodle question bank": f"{moodle.out} ({moodle.questions} Cloze questions in {moodle.categories} categories; "
                                    f"{len(moodle.skipped)} IK types left out)",
            "exam": f"{exam['out']} (2 versions; {'PDFs built' if exam['pdf'] else exam['message']})",
            "handouts": f"{handouts['out']} (the sample variant, no answers; {'PDF built' if handouts['pdf'] else handouts['message']})",
            "keys": out / "keys" / "index.html"}


def register(commands) -> None:
    """``kinegrade demo [OUT]``."""
    p = commands.add("demo", "write a complete sample course", _command)
    p.add_argument("out", nargs="?", default="kinegrade-demo", metavar="OUT")


def _command(args):
    from .arguments import progress_wanted

    for name, path in write_demo(Path(args.out), progress=progress_wanted()).items():
        print(f"{name}: {path}")
    return 0
