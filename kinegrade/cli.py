"""The ``kinegrade`` command: a thin layer over the library.

Bad input gives one clear line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import json
import sys

import numpy as np

from . import __version__
from .files import atomic_write, read_json, read_roster
from .render.answers import typed
from .solve import WHAT, load_robot, solve


def _numbers(name, text, degrees=False):
    try:
        values = [float(x) for x in text.replace(";", ",").split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name}: expected comma-separated numbers such as 0.5,0.25,0.75; got {text!r}") from None
    arr = np.array(values)
    return np.radians(arr) if degrees else arr


def _matrix_file(name, path):
    data = read_json(name, path)
    if isinstance(data, dict):
        data = data.get("T_sd", data.get("T"))
    return np.asarray(data, dtype=float)


def _joint_values(name, text, robot, degrees):
    """Joint values from the command line; with --degrees, revolute joints' values are degrees (prismatic stay lengths)."""
    values = _numbers(name, text)
    if degrees and len(values) == robot.n:
        revolute = np.array([t == "R" for t in robot.joint_types])
        values = np.where(revolute, np.radians(values), values)
    return values


def _cmd_solve(args):
    robot = load_robot(args.robot)
    theta = _joint_values("--theta", args.theta, robot, args.degrees) if args.theta else None
    theta_dot = _joint_values("--theta-dot", args.theta_dot, robot, args.degrees) if args.theta_dot else None
    theta0 = _joint_values("--theta0", args.theta0, robot, args.degrees) if args.theta0 else None
    target = _matrix_file("--target", args.target) if args.target else None
    what = [w.strip() for w in args.what.split(",") if w.strip()] if args.what else None
    rows = [r.strip() for r in args.rows.split(",") if r.strip()] if args.rows else None
    report = solve(robot, theta, theta_dot, target, theta0, what, rows)
    if args.json:
        out = {
            "robot": report.robot.name,
            "answers": {k: v.tolist() for k, v in report.answers.items()},
            "notes": list(report.notes),
        }
        if args.steps:
            out["steps"] = {
                k: [{"title": s.title, "latex": s.latex} for s in v] for k, v in report.steps.items()
            }
        out["failures"] = list(report.failures)
        print(json.dumps(out, indent=2))
        return 1 if report.failures else 0
    print(f"# {report.robot.name} ({report.robot.joint_types})")
    for name, value in report.answers.items():
        print(f"{name} = {typed(value, 8)}")
        if args.steps and name in report.steps:
            _print_steps(report.steps[name])
    if args.steps:
        for name, steps in report.steps.items():
            if name not in report.answers:
                print(f"\n## {name}")
                _print_steps(steps)
    for note in report.notes:
        print(f"note: {note}")
    for failure in report.failures:
        print(f"kinegrade solve: {failure}", file=sys.stderr)
    return 1 if report.failures else 0


def _option_value(type_id, text):
    """key=value from the command line, converted as the option declares."""
    from .problems import problem_type

    if "=" not in text:
        raise ValueError(f"--option: expected key=value; got {text!r}")
    key, value = text.split("=", 1)
    key = key.strip()
    opt = problem_type(type_id).options.get(key)
    if opt is not None and opt.choices is not None and any(isinstance(c, bool) for c in opt.choices):
        if value.lower() not in ("true", "false"):
            raise ValueError(f"--option {key}: expected true or false; got {value!r}")
        return key, value.lower() == "true"
    return key, value


def _cmd_list(args):
    from .problems import problem_type, types

    rows = []
    for t in types():
        pt = problem_type(t)
        rows.append({"id": t, "title": pt.title, "topic": pt.topic, "description": pt.description,
                     "options": {k: {"default": o.default, "choices": list(o.choices) if o.choices else None, "help": o.help}
                                 for k, o in pt.options.items()}})
    if args.json:
        print(json.dumps(rows, indent=2, ensure_ascii=False))
    else:
        width = max(len(r["id"]) for r in rows)
        for r in rows:
            print(f"{r['id']:<{width}}  {r['title']}")
            for name, o in r["options"].items():
                shown = lambda v: str(v).lower() if isinstance(v, bool) else str(v)  # noqa: E731 (as typed after --option)
                values = "|".join(shown(c) for c in o["choices"]) if o["choices"] else "a value"
                print(f"{'':<{width}}    --option {name}={values}  (default {shown(o['default']) if o['default'] != '' else 'none'})")
    return 0


def _cmd_generate(args):
    from .documents.problemset import instance_markdown
    from .problems import generate, problem_type

    problem_type(args.type)
    if args.seed < 0:
        raise ValueError(f"--seed: expected a non-negative integer; got {args.seed}")
    if args.count < 1:
        raise ValueError(f"--count: expected a positive integer; got {args.count}")
    options = dict(_option_value(args.type, o) for o in args.option)
    instances = [generate(args.type, args.seed + k, **options) for k in range(args.count)]
    if args.json:
        print(json.dumps([i.to_dict() for i in instances], indent=1, sort_keys=True, ensure_ascii=False, allow_nan=False))
    else:
        print("\n".join(instance_markdown(inst, k + 1, None) for k, inst in enumerate(instances)))
    return 0


def _cmd_fairness(args):
    from .problems import problem_type, types
    from .problems.fairness import fairness

    if args.seeds < 1:
        raise ValueError(f"--seeds: expected a positive integer; got {args.seeds}")
    chosen = args.type or types()
    for t in chosen:
        problem_type(t)
    if args.option and len(chosen) != 1:
        raise ValueError("--option: give exactly one TYPE with --option (options differ between types)")
    options = dict(_option_value(chosen[0], o) for o in args.option) if args.option else {}
    for t in chosen:
        print("\n".join(fairness(t, args.seeds, **options).lines()))
    return 0


def _cmd_demo(args):
    from pathlib import Path

    from .demo import write_demo

    out = Path(args.out)
    written = write_demo(out, progress=sys.stderr.isatty())
    for name, path in written.items():
        print(f"{name}: {path}")
    return 0


def _cmd_grade_answers(args):
    import csv

    from .grader import grade_instance
    from .problems.instance import Instance

    key = read_json("KEY", args.key)
    answers = read_json("ANSWERS", args.answers)
    instances = key if isinstance(key, list) else [key]
    if not instances or not all(isinstance(i, dict) and "parts" in i for i in instances):
        raise ValueError("KEY: expected instances as written by `kinegrade generate --json` (a list of objects with 'parts')")
    if isinstance(answers, dict):
        answers = [answers] if len(instances) == 1 else None
    if not isinstance(answers, list) or len(answers) != len(instances) or not all(isinstance(a, dict) for a in answers):
        raise ValueError(f"ANSWERS: expected one object of part name → typed answer per instance of KEY "
                         f"({len(instances)} instance{'s' if len(instances) != 1 else ''}), as a list, or one object for one instance")
    rows = []
    for k, (inst, ans) in enumerate(zip(instances, answers), 1):
        unknown = sorted(set(ans) - {p["name"] for p in inst["parts"]})
        if unknown:
            raise ValueError(f"ANSWERS: instance {k} has no part named {unknown[0]!r}")
        try:
            instance = Instance.from_dict(inst)
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"KEY: instance {k} is not an instance written by `kinegrade generate --json` ({exc})") from None
        result = grade_instance(instance, {n: (v if isinstance(v, str) else json.dumps(v)) for n, v in ans.items()})
        for r in result.rows():
            rows.append({"instance": k, "type": inst["type"], "seed": inst["seed"], "part": r["part"], "score": r["score"],
                         "points": r["points"], "diagnosis": r["diagnosis"], "format_error": r["format_error"],
                         "feedback": r["feedback"]})
    width = max(len(r["part"]) for r in rows)
    print(f"{'#':>3}  {'part':<{width}}  {'score':>5}  {'points':>6}  diagnosis / feedback")
    for r in rows:
        print(f"{r['instance']:>3}  {r['part']:<{width}}  {r['score']:>5.2f}  {r['points']:>6.2f}  "
              f"{(r['diagnosis'] + ': ') if r['diagnosis'] else ''}{r['feedback']}")
    if args.csv:
        import io

        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
        atomic_write(args.csv, buf.getvalue())
    return 0


def _cmd_export_prairielearn(args):
    from .prairielearn.export import export_course
    from .problems.spec import load_spec

    report = export_course(load_spec(args.spec), args.out, workspace=args.workspace)
    print(f"{'created' if report.created_course else 'updated'} course {report.course}: {len(report.questions)} questions")
    for qid in report.questions:
        print(f"  questions/{qid}")
    for qid in report.removed:
        print(f"  removed questions/{qid} (no longer in the spec)")
    print(f"assessment: {report.assessment.relative_to(report.course)}")
    if not report.created_course:
        print(f"note: infoCourse.json was kept; the topics {list(report.topics)} and tags {list(report.tags)} are in it")
    return 0


def _cmd_export_moodle(args):
    from .moodle.export import write_moodle
    from .problems.spec import load_spec

    r = write_moodle(load_spec(args.spec), args.variants, args.out)
    print(f"wrote {r.out}: {r.categories} question categories, {r.questions} Cloze questions "
          f"({args.variants} variant(s) each); import it in Moodle under Question bank > Import > Moodle XML format")
    for k, type_id, reason in r.skipped:
        print(f"left out problem {k} ({type_id}): {reason}")
    return 0


def _cmd_pl_test(args):
    from .prairielearn.tester import check_course, format_table

    if args.variants < 1:
        raise ValueError(f"--variants: expected a positive integer; got {args.variants}")
    results = check_course(args.course, args.variants, args.question, args.seed, args.jobs)
    print(format_table(results))
    for r in results:
        for f in r.failures:
            print(f"\n{r.qid}: {f}")
    return 0 if all(r.ok for r in results) else 1


def _cmd_nb_assign(args):
    from .files import read_roster_rows
    from .notebooks.assign import assign
    from .problems.spec import load_spec

    spec = load_spec(args.spec)
    ids, rows = read_roster_rows(args.roster)
    paths = assign(spec, {sid: rows[sid] for sid in ids}, args.out, execute_solutions=not args.no_execute,
                   force=args.force, progress=sys.stderr.isatty(), jobs=args.jobs)
    paths.pop("written")
    for message in paths.pop("messages"):
        print(f"note: {message}")
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


def _cmd_nb_gradescope(args):
    from .files import read_roster_rows
    from .notebooks.gradescope import gradescope_config, write_gradescope
    from .problems.spec import load_spec

    config = gradescope_config(args.match, args.allow_weak_sandbox, args.timeout, args.cell_timeout, args.visibility)
    spec = load_spec(args.spec)
    ids, rows = read_roster_rows(args.roster)
    paths = write_gradescope(spec, {sid: rows[sid] for sid in ids}, args.out, config, execute_solutions=not args.no_execute,
                             force=args.force, progress=sys.stderr.isatty(), jobs=args.jobs)
    for message in paths["messages"]:
        print(f"note: {message}")
    print(f"students: {paths['students']} (hand these out; students upload their one .ipynb to Gradescope)")
    print(f"autograder: {paths['autograder']} (upload it as the assignment's autograder; it holds the key)")
    print(f"Gradescope users are matched to the roster's student ids by their {args.match}.")
    if not args.allow_weak_sandbox:
        print("note: if Gradescope's container cannot run bubblewrap, runs fail loudly (no score); rebuild with "
              "--allow-weak-sandbox to grade there with the weaker fallback sandbox")
    return 0


def _cmd_nb_grade(args):
    from .notebooks.batch import grade_notebooks
    from .notebooks.sandbox import describe_sandbox

    for name in ("timeout", "cell_timeout"):
        if getattr(args, name) <= 0:
            raise ValueError(f"--{name.replace('_', '-')}: expected a positive number of seconds; got {getattr(args, name)}")
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs: expected a positive integer; got {args.jobs}")
    from .notebooks.untrusted import terminal_safe

    r = grade_notebooks(args.submissions, args.key, args.out, args.jobs, args.scheduler, args.timeout, args.cell_timeout,
                        rerun=args.rerun, allow_weak_sandbox=args.allow_weak_sandbox, mapping=args.map,
                        kernel_python_path=args.kernel_python, progress=sys.stderr.isatty(), lms=args.lms or ())
    print(f"sandbox: {describe_sandbox(r['sandbox'])}")
    strangers = [terminal_safe(s, 60) for s in r["not_on_roster"]]
    print(f"graded {r['graded']} notebooks ({r['resumed']} already graded, kept); missing: {len(r['missing'])}; "
          f"files matching no roster id (see --map): {', '.join(strangers) or 'none'}")
    lms = "".join(f", grades-{x}.csv" for x in args.lms or ())
    print(f"wrote {args.out}/grades.csv{lms}, report.html, results.jsonl and feedback/")
    for note in r["notes"]:
        print(f"note: {note}")
    return 0


def _cmd_exam(args):
    from .documents.exam import write_exam
    from .problems.spec import load_spec

    r = write_exam(load_spec(args.spec), args.versions, args.out, pdf=not args.no_pdf, progress=sys.stderr.isatty())
    print(f"wrote {r['versions']} exam version(s) under {r['out']} (exam.tex, key.tex per version; versions.csv)")
    print("PDFs built." if r["pdf"] else "No PDFs (--no-pdf)." if args.no_pdf else f"No PDFs: {r['message']}")
    return 0


def _cmd_key(args):
    from .documents.keys import SAMPLE, write_keys
    from .problems.spec import load_spec

    students = read_roster(args.roster) if args.roster else [SAMPLE]
    r = write_keys(load_spec(args.spec), students, args.out, progress=sys.stderr.isatty())
    print(f"wrote {r['keys']} answer key(s) (HTML with MathML, Markdown, LaTeX) and {r['out']}/index.html")
    if r["removed"]:
        print(f"removed {len(r['removed'])} key file(s) of an earlier run for students not listed now")
    return 0


def _cmd_handout(args):
    from .documents.handout import SAMPLE, write_handouts
    from .problems.spec import load_spec

    students = read_roster(args.roster) if args.roster else [SAMPLE]
    r = write_handouts(load_spec(args.spec), students, args.out, pdf=not args.no_pdf, progress=sys.stderr.isatty())
    print(f"wrote {r['handouts']} handout(s) without answers under {r['out']} (Markdown, LaTeX, figures)")
    print("PDFs built." if r["pdf"] else "No PDFs (--no-pdf)." if args.no_pdf else f"No PDFs: {r['message']}")
    return 0


def _print_steps(steps):
    for s in steps:
        value = s.value
        shown = typed(np.atleast_2d(value), 8) if isinstance(value, np.ndarray) else ""
        print(f"  - {s.title}: {shown}")


#: What SPEC is, in every command that takes one.
SPEC_HELP = ("an assignment spec: a TOML file naming the problems, their options and points, and the course secret "
             "(problems/specs/ has one per topic; `kinegrade list` shows the types and options)")


class _Formatter(argparse.HelpFormatter):
    """--help shows each option's default (unless its help already says it, or it is a flag or has none)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if (action.default not in (None, False, argparse.SUPPRESS) and "default" not in text
                and action.option_strings and not isinstance(action, argparse._VersionAction)):
            text = f"{text} (default: {action.default})".strip()
        return text


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage dump), exit status 2, and defaults in --help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        print(f"{self.prog}: {message}", file=sys.stderr)
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="kinegrade", description="Kinematics problems, answer keys and grading.")
    parser.add_argument("--version", action="version", version=f"kinegrade {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("solve", help="answers and worked steps for your own robot (JSON)")
    p.add_argument("robot", metavar="ROBOT.json")
    p.add_argument("--theta", help="joint values, comma-separated (radians unless --degrees); needed for all but "
                                   "screws and ik")
    p.add_argument("--theta-dot", help="joint rates, comma-separated")
    p.add_argument("--theta0", help="initial guess for --what ik")
    p.add_argument("--target", metavar="T.json", help="desired pose T_sd (a 4×4 JSON list) for ik")
    p.add_argument("--what", help=f"comma-separated subset of: {', '.join(WHAT)}")
    p.add_argument("--degrees", action="store_true",
                   help="revolute joints' --theta/--theta-dot/--theta0 values are degrees (prismatic ones stay lengths)")
    p.add_argument("--rows", metavar="ROWS", help="Jacobian rows for --what manipulability, e.g. wz,vx,vy "
                                                   "(default: the rows the arm moves in)")
    p.add_argument("--steps", action="store_true", help="print the worked steps")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser("list", help="the problem types, one line each")
    p.add_argument("--json", action="store_true", help="with titles, topics and options")
    p.set_defaults(func=_cmd_list)

    p = sub.add_parser("generate", help="variants of one problem type")
    p.add_argument("type", metavar="TYPE")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--count", type=int, default=1, help="variants with seeds SEED, SEED+1, ...")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true", help="instances as a JSON list (the answer key); default: Markdown")
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser("fairness", help="how alike the variants of each type are (redraw rules, layouts, answer spreads)")
    p.add_argument("type", nargs="*", metavar="TYPE", help="problem types (default: all)")
    p.add_argument("--seeds", type=int, default=200, help="variants per type (seeds 0..N-1)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE")
    p.set_defaults(func=_cmd_fairness)

    p = sub.add_parser("grade-answers", help="grade typed answers against a key written by generate --json")
    p.add_argument("key", metavar="KEY.json")
    p.add_argument("answers", metavar="ANSWERS.json")
    p.add_argument("--csv", metavar="OUT", help="also write the table as CSV")
    p.set_defaults(func=_cmd_grade_answers)

    ex = sub.add_parser("export", help="export an assignment spec to a course platform")
    exsub = ex.add_subparsers(dest="target", required=True, parser_class=_Parser)
    p = exsub.add_parser("prairielearn", help="PrairieLearn questions (merged into a course, or a new one)")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--out", required=True, metavar="COURSE_DIR")
    p.add_argument("--workspace", action="store_true",
                   help="Jupyter workspace questions: each variant opens a JupyterLab with its workbook and ikin_api.py "
                        "(or set workspace = true on a problem in the spec)")
    p.set_defaults(func=_cmd_export_prairielearn)
    p = exsub.add_parser("moodle", help="a Moodle XML question bank: a category per problem, N Cloze variants in each")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--variants", type=int, default=10, help="variants per problem (a quiz draws one at random)")
    p.add_argument("--out", required=True, metavar="QUIZ.xml")
    p.set_defaults(func=_cmd_export_moodle)

    p = sub.add_parser("pl-test", help="run PrairieLearn questions locally as PrairieLearn does")
    p.add_argument("course", metavar="COURSE_DIR")
    p.add_argument("--variants", type=int, default=20)
    p.add_argument("--question", metavar="QID")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(func=_cmd_pl_test)

    nb = sub.add_parser("notebooks", help="Jupyter assignments and the sandboxed notebook autograder")
    nbsub = nb.add_subparsers(dest="action", required=True, parser_class=_Parser)
    p = nbsub.add_parser("assign", help="a notebook per student, solutions, and the key")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--roster", required=True, metavar="ROSTER.csv")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-execute", action="store_true", help="do not execute the solution notebooks")
    p.add_argument("--force", action="store_true", help="replace a key already in --out (students may hold its workbooks)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes, each with one kernel for its students' solutions (default: the number of cores)")
    p.set_defaults(func=_cmd_nb_assign)
    p = nbsub.add_parser("gradescope", help="the notebooks and a Gradescope autograder.zip that grades them")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--roster", required=True, metavar="ROSTER.csv")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--match", default="email", choices=("email", "sid", "id", "name"),
                   help="the Gradescope user field that holds the roster's student id (not name: students can edit it)")
    p.add_argument("--visibility", default="visible", choices=("visible", "hidden", "after_due_date", "after_published"),
                   help="when students see their score and per-part feedback")
    p.add_argument("--timeout", type=float, default=180.0, help="seconds per notebook")
    p.add_argument("--cell-timeout", type=float, default=30.0, help="seconds per cell")
    p.add_argument("--allow-weak-sandbox", action="store_true",
                   help="grade even where Gradescope's container cannot run bubblewrap (weaker isolation)")
    p.add_argument("--no-execute", action="store_true", help="do not execute the solution notebooks")
    p.add_argument("--force", action="store_true", help="replace a key already in --out (students may hold its workbooks)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes for the solution notebooks")
    p.set_defaults(func=_cmd_nb_gradescope)
    p = nbsub.add_parser("grade", help="grade submitted notebooks in sandboxed kernels")
    p.add_argument("submissions", metavar="SUBMISSIONS_DIR")
    p.add_argument("--key", required=True, metavar="DIR/key")
    p.add_argument("--out", required=True, metavar="OUT")
    p.add_argument("--jobs", type=int, default=None, help="parallel kernels (default: the number of cores)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler to send the work to")
    p.add_argument("--timeout", type=float, default=180.0, help="seconds per notebook")
    p.add_argument("--cell-timeout", type=float, default=30.0, help="seconds per cell")
    p.add_argument("--rerun", action="store_true", help="grade again students already in results.jsonl")
    p.add_argument("--map", metavar="MAP.csv", help="a file,student CSV for submissions whose names match no roster id")
    p.add_argument("--kernel-python", metavar="PYTHON",
                   help="the interpreter the kernels run with: a dedicated environment with numpy, scipy and ipykernel")
    p.add_argument("--allow-weak-sandbox", action="store_true",
                   help="grade even without bubblewrap (weaker isolation; the report says so)")
    p.add_argument("--lms", action="append", choices=("canvas", "moodle"),
                   help="also write the CSV that this LMS's gradebook imports (grades-canvas.csv, grades-moodle.csv); "
                        "repeat for both. The roster's columns are kept (export the LMS's gradebook as the roster)")
    p.set_defaults(func=_cmd_nb_grade)

    p = sub.add_parser("exam", help="printable exam versions with answer keys (LaTeX, PDF)")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--versions", type=int, default=1, help="exam versions, each with its own seeds and key")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-pdf", action="store_true", help="write the .tex files only")
    p.set_defaults(func=_cmd_exam)

    p = sub.add_parser("key", help="answer keys with worked steps (HTML, Markdown, LaTeX)")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--roster", metavar="ROSTER.csv", help="one key per student (default: one variant)")
    p.add_argument("--out", required=True, metavar="DIR")
    p.set_defaults(func=_cmd_key)

    p = sub.add_parser("handout", help="student handouts without answers: statements, figures, answer space (PDF, Markdown)")
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)
    p.add_argument("--roster", metavar="ROSTER.csv", help="one handout per student, with their variants (default: one variant)")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-pdf", action="store_true", help="write the Markdown and .tex files only")
    p.set_defaults(func=_cmd_handout)

    p = sub.add_parser("demo", help="write a complete sample course")
    p.add_argument("out", nargs="?", default="kinegrade-demo", metavar="OUT")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line usage error
        return int(exc.code or 0) and 2
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"kinegrade {args.command}: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # `kinegrade list | head`: the reader left; say nothing more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
