"""The notebook commands: ``notebooks assign``, ``notebooks gradescope`` and ``notebooks grade``.

    kinegrade notebooks assign SPEC --roster ROSTER.csv --out DIR [--no-execute] [--force] [--jobs N]
    kinegrade notebooks gradescope SPEC --roster ROSTER.csv --out DIR [--match email|sid|id|name] [--visibility ...]
    kinegrade notebooks grade SUBMISSIONS_DIR --key DIR/key --out OUT [--jobs N] [--scheduler ADDRESS] [--lms canvas] ...
"""

from __future__ import annotations

import os


def register(commands) -> None:
    from ..arguments import add_spec
    from .gradescope import FIELDS, VISIBILITY
    from .lms import LMS

    def assignment(p):  # what assign and gradescope both take: the spec, the roster, where, how
        add_spec(p)
        p.add_argument("--roster", required=True, metavar="ROSTER.csv")
        p.add_argument("--out", required=True, metavar="DIR")
        p.add_argument("--no-execute", action="store_true", help="do not execute the solution notebooks")
        p.add_argument("--force", action="store_true", help="replace a key already in --out (students may hold its workbooks)")
        p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                       help="worker processes, each with one kernel for its students' solutions (default: the number of cores)")

    def limits(p, weak_help):  # what gradescope and grade both take: the notebook's time and the weak-sandbox consent
        p.add_argument("--timeout", type=float, default=180.0, help="seconds per notebook")
        p.add_argument("--cell-timeout", type=float, default=30.0, help="seconds per cell")
        p.add_argument("--allow-weak-sandbox", action="store_true", help=weak_help)

    assignment(commands.add("assign", "a notebook per student, solutions, and the key", _assign, group="notebooks"))

    p = commands.add("gradescope", "the notebooks and a Gradescope autograder.zip that grades them", _gradescope,
                     group="notebooks")
    assignment(p)
    p.add_argument("--match", default="email", choices=FIELDS,
                   help="the Gradescope user field matched to the roster: email (the roster's email column, or ids that "
                        "are e-mail addresses), sid (its sid / SIS User ID column) or id (the student ids); not name: "
                        "students can edit it")
    p.add_argument("--allow-name-match", action="store_true",
                   help="allow --match name (refused by default: a student could rename themselves as another)")
    p.add_argument("--visibility", default="visible", choices=VISIBILITY,
                   help="when students see their score and per-part feedback")
    limits(p, "grade even where Gradescope's container cannot run bubblewrap (weaker isolation)")

    p = commands.add("grade", "grade submitted notebooks in sandboxed kernels", _grade, group="notebooks")
    p.add_argument("submissions", metavar="SUBMISSIONS_DIR")
    p.add_argument("--key", required=True, metavar="DIR/key")
    p.add_argument("--out", required=True, metavar="OUT")
    p.add_argument("--jobs", type=int, default=None, help="parallel kernels (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler to send the work to")
    limits(p, "grade even without bubblewrap (weaker isolation; the report says so)")
    p.add_argument("--rerun", action="store_true", help="grade again every student already in results.jsonl")
    p.add_argument("--overrides", metavar="OVERRIDES.csv",
                   help="student,part,score,reason: set a part's points (part: its answer variable) or the total by hand; "
                        "kept in OUT and applied after every later grading (a header-only file removes them)")
    p.add_argument("--submitted-at", metavar="SUBMITTED.csv",
                   help="student,time (ISO 8601 with its offset): when each handed in, for the spec's [late] policy")
    p.add_argument("--student", action="append", metavar="ID",
                   help="grade again only this student (repeatable); other graded rows are kept even if their files changed")
    p.add_argument("--map", metavar="MAP.csv", help="a file,student CSV for submissions whose names match no roster id")
    p.add_argument("--kernel-python", metavar="PYTHON",
                   help="the interpreter the kernels run with: a dedicated environment with numpy, scipy and ipykernel")
    p.add_argument("--lms", action="append", choices=LMS,
                   help="also write the CSV that this LMS's gradebook imports (grades-canvas.csv, grades-moodle.csv); "
                        "repeat for both. The roster's columns are kept (export the LMS's gradebook as the roster)")


def _roster(args) -> dict:
    from ..files import read_roster_rows

    notes = []
    ids, rows = read_roster_rows(args.roster, notes)
    for note in dict.fromkeys(notes):
        print(f"note: {note}")
    return {sid: rows[sid] for sid in ids}


def _assign(args):
    from ..arguments import progress_wanted
    from ..problems.spec import load_spec
    from .assign import assign

    paths = assign(load_spec(args.spec), _roster(args), args.out, execute_solutions=not args.no_execute, force=args.force,
                   progress=progress_wanted(), jobs=args.jobs)
    paths.pop("written")
    for message in paths.pop("messages"):
        print(f"note: {message}")
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


def _gradescope(args):
    from ..arguments import progress_wanted
    from ..problems.spec import load_spec
    from .gradescope import gradescope_config, write_gradescope

    config = gradescope_config(args.match, args.allow_weak_sandbox, args.timeout, args.cell_timeout, args.visibility,
                               allow_name_match=args.allow_name_match)
    roster = _roster(args)
    paths = write_gradescope(load_spec(args.spec), roster, args.out, config, execute_solutions=not args.no_execute,
                             force=args.force, progress=progress_wanted(), jobs=args.jobs)
    for message in paths["messages"]:
        print(f"note: {message}")
    print(f"students: {paths['students']} (hand these out; students upload their one .ipynb to Gradescope)")
    print(f"autograder: {paths['autograder']} (upload it as the assignment's autograder; it holds the key)")
    from .gradescope.matching import match_column

    columns = sorted({c for row in roster.values() for c in row})
    column = match_column(columns, args.match) if args.match in ("email", "sid") else None
    print(f"Gradescope users are matched to the roster by their {args.match}"
          + (f" (the roster's {column!r} column)." if column else " (the roster's student ids)."))
    if not args.allow_weak_sandbox:
        print("note: if Gradescope's container cannot run bubblewrap, runs fail loudly (no score); rebuild with "
              "--allow-weak-sandbox to grade there with the weaker fallback sandbox")
    return 0


def _grade(args):
    from ..arguments import progress_wanted
    from .batch import grade_notebooks
    from .sandbox import describe_sandbox
    from .untrusted import terminal_safe

    r = grade_notebooks(args.submissions, args.key, args.out, args.jobs, args.scheduler, args.timeout, args.cell_timeout,
                        rerun=args.rerun, allow_weak_sandbox=args.allow_weak_sandbox, mapping=args.map,
                        kernel_python_path=args.kernel_python, progress=progress_wanted(), lms=args.lms or (),
                        students=args.student, overrides=args.overrides, submitted_at=args.submitted_at)
    print(f"sandbox: {describe_sandbox(r['sandbox'])}")
    strangers = [terminal_safe(s, 60) for s in r["not_on_roster"]]
    print(f"graded {r['graded']} notebooks ({r['resumed']} already graded, kept); missing: {len(r['missing'])}; "
          f"files matching no roster id (see --map): {', '.join(strangers) or 'none'}")
    for sid, why in r["regraded"].items():
        print(f"{terminal_safe(sid, 60)}: {why}")
    for sid in r["changed_kept"]:
        print(f"{terminal_safe(sid, 60)}: the file changed since it was graded; kept as graded (not named by --student)")
    lms = "".join(f", grades-{x}.csv" for x in args.lms or ())
    print(f"wrote {args.out}/grades.csv{lms}, report.html, results.jsonl and feedback/")
    for note in r["notes"]:
        print(f"note: {note}")
    return 0
