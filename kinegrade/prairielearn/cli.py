"""The PrairieLearn commands: ``export prairielearn`` and ``pl-test``.

    kinegrade export prairielearn SPEC --out COURSE_DIR [--workspace]
    kinegrade pl-test COURSE_DIR [--variants N] [--question QID] [--seed S] [--jobs J]
"""

from __future__ import annotations


def register(commands) -> None:
    from ..arguments import add_spec

    p = commands.add("prairielearn", "PrairieLearn questions (merged into a course, or a new one)", _export, group="export")
    add_spec(p)
    p.add_argument("--out", required=True, metavar="COURSE_DIR")
    p.add_argument("--workspace", action="store_true",
                   help="Jupyter workspace questions: each variant opens a JupyterLab with its workbook and ikin_api.py "
                        "(or set workspace = true on a problem in the spec)")

    p = commands.add("pl-test", "run PrairieLearn questions locally as PrairieLearn does", _pl_test)
    p.add_argument("course", metavar="COURSE_DIR")
    p.add_argument("--variants", type=int, default=20)
    p.add_argument("--question", metavar="QID")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)


def _export(args):
    from ..problems.spec import load_spec
    from .export import export_course

    report = export_course(load_spec(args.spec), args.out, workspace=args.workspace)
    print(f"{'created' if report.created_course else 'updated'} course {report.course}: {len(report.questions)} questions")
    for qid in report.questions:
        print(f"  questions/{qid}")
    for qid in report.removed:
        print(f"  removed questions/{qid} (no longer in the spec)")
    print(f"assessment: {report.assessment.relative_to(report.course)}")
    if not report.created_course:
        print(f"note: infoCourse.json was kept; the topics {list(report.topics)} and tags {list(report.tags)} are in it")
    for note in report.notes:
        print(f"note: {note}")
    return 0


def _pl_test(args):
    from .tester import check_course, format_table

    if args.variants < 1:
        raise ValueError(f"--variants: expected a positive integer; got {args.variants}")
    results = check_course(args.course, args.variants, args.question, args.seed, args.jobs)
    print(format_table(results))
    for r in results:
        for f in r.failures:
            print(f"\n{r.qid}: {f}")
    return 0 if all(r.ok for r in results) else 1
