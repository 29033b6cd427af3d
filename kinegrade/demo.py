"""``kinegrade demo``: a complete sample course from the default spec.

Its layout is a contract: ``problems/`` holds instances as JSON and a Markdown
problem set with figures and answers; later outputs (``prairielearn/``,
``notebooks/``, ``exam/``, ``keys/``) join it as they are built.
"""

from __future__ import annotations

from pathlib import Path

from .prairielearn import export_course
from .problems.spec import example_spec_path, instances_for, load_spec
from .problemset import write_problem_set

SAMPLE_STUDENT = "sample-student"
SAMPLE_ROSTER = ("ada", "grace", "alan")


def write_demo(out) -> dict:
    """Write the sample course under ``out``; return what was written, by name."""
    out = Path(out)
    spec = load_spec(example_spec_path("demo"))
    instances = instances_for(spec, SAMPLE_STUDENT)
    md = write_problem_set(instances, out / "problems", f"{spec.title}: one problem of every type")
    course = export_course(spec, out / "prairielearn")
    from .nbassign import assign

    nb_spec = load_spec(example_spec_path("jacobians"))
    notebooks = assign(nb_spec, SAMPLE_ROSTER, out / "notebooks")
    from .documents import write_exam, write_keys

    exam = write_exam(spec, 2, out / "exam")
    write_keys(spec, [SAMPLE_STUDENT], out / "keys")
    return {"problem set": md, "instances": out / "problems" / "all.json",
            "PrairieLearn course": f"{course.course} ({len(course.questions)} questions; `kinegrade pl-test` runs them)",
            "notebooks": f"{notebooks['students'].parent} ({len(SAMPLE_ROSTER)} students; `kinegrade notebooks grade` grades them)",
            "exam": f"{exam['out']} (2 versions; {'PDFs built' if exam['pdf'] else exam['message']})",
            "keys": out / "keys" / "index.html"}
