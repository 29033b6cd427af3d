"""The commands over the library itself: ``list``, ``generate``, ``fairness`` and ``grade-answers``.

    kinegrade list [--json] [--diagnoses]                    the problem types (their options and defaults), or the diagnoses
    kinegrade generate TYPE --seed N [--count K] [--option KEY=VALUE] [--json]
    kinegrade fairness [TYPE ...] [--seeds N] [--option KEY=VALUE]
    kinegrade grade-answers KEY.json ANSWERS.json [--csv OUT]
"""

from __future__ import annotations

import json


def register(commands) -> None:
    p = commands.add("list", "the problem types, one line each (or the diagnoses the grader gives)", _list)
    p.add_argument("--json", action="store_true", help="with titles, topics and options")
    p.add_argument("--diagnoses", action="store_true",
                   help="the diagnoses the grader gives, the names a spec's [grading] credit table takes")

    p = commands.add("generate", "variants of one problem type", _generate)
    p.add_argument("type", metavar="TYPE")
    p.add_argument("--seed", type=int, required=True)
    p.add_argument("--count", type=int, default=1, help="variants with seeds SEED, SEED+1, ...")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true", help="instances as a JSON list (the answer key); default: Markdown")

    p = commands.add("fairness", "how alike the variants of each type are (redraw rules, layouts, answer spreads)", _fairness)
    p.add_argument("type", nargs="*", metavar="TYPE", help="problem types (default: all)")
    p.add_argument("--seeds", type=int, default=200, help="variants per type (seeds 0..N-1)")
    p.add_argument("--option", action="append", default=[], metavar="KEY=VALUE")

    p = commands.add("grade-answers", "grade typed answers against a key written by generate --json", _grade_answers)
    p.add_argument("key", metavar="KEY.json")
    p.add_argument("answers", metavar="ANSWERS.json")
    p.add_argument("--csv", metavar="OUT", help="also write the table as CSV")


def option_value(type_id, text):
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


def _list(args):
    from .problems import problem_type, types
    from .problems.diagnoses import DEFAULT_CREDIT, MISTAKE_CODES

    if args.diagnoses:
        rows = [{"code": code, "default_credit": DEFAULT_CREDIT.get(code, 0.0), "feedback": fb} for code, fb in MISTAKE_CODES.items()]
        if args.json:
            print(json.dumps(rows, indent=2, ensure_ascii=False))
        else:
            width = max(len(r["code"]) for r in rows)
            for r in rows:
                print(f"{r['code']:<{width}}  {r['default_credit'] * 100:>3g}%  {r['feedback']}")
        return 0

    rows = []
    for t in types():
        pt = problem_type(t)
        rows.append({"id": t, "title": pt.title, "topic": pt.topic, "description": pt.description,
                     "options": {k: {"default": o.default, "choices": list(o.choices) if o.choices else None, "help": o.help}
                                 for k, o in pt.options.items()}})
    if args.json:
        print(json.dumps(rows, indent=2, ensure_ascii=False))
        return 0
    width = max(len(r["id"]) for r in rows)

    def shown(v):  # as typed after --option
        return str(v).lower() if isinstance(v, bool) else str(v)

    for r in rows:
        print(f"{r['id']:<{width}}  {r['title']}")
        for name, o in r["options"].items():
            values = "|".join(shown(c) for c in o["choices"]) if o["choices"] else "a value"
            print(f"{'':<{width}}    --option {name}={values}  (default {shown(o['default']) if o['default'] != '' else 'none'})")
    return 0


def _generate(args):
    from .documents.problemset import instance_markdown
    from .problems import generate, problem_type

    problem_type(args.type)
    if args.seed < 0:
        raise ValueError(f"--seed: expected a non-negative integer; got {args.seed}")
    if args.count < 1:
        raise ValueError(f"--count: expected a positive integer; got {args.count}")
    options = dict(option_value(args.type, o) for o in args.option)
    instances = [generate(args.type, args.seed + k, **options) for k in range(args.count)]
    if args.json:
        print(json.dumps([i.to_dict() for i in instances], indent=1, sort_keys=True, ensure_ascii=False, allow_nan=False))
    else:
        print("\n".join(instance_markdown(inst, k + 1, None) for k, inst in enumerate(instances)))
    return 0


def _fairness(args):
    from .problems import problem_type, types
    from .problems.fairness import fairness

    if args.seeds < 1:
        raise ValueError(f"--seeds: expected a positive integer; got {args.seeds}")
    chosen = args.type or types()
    for t in chosen:
        problem_type(t)
    if args.option and len(chosen) != 1:
        raise ValueError("--option: give exactly one TYPE with --option (options differ between types)")
    options = dict(option_value(chosen[0], o) for o in args.option) if args.option else {}
    for t in chosen:
        print("\n".join(fairness(t, args.seeds, **options).lines()))
    return 0


def _grade_answers(args):
    from .files import atomic_write, csv_text, read_json
    from .grader import grade_answers

    rows = grade_answers(read_json("KEY", args.key), read_json("ANSWERS", args.answers))
    width = max(len(r["part"]) for r in rows)
    print(f"{'#':>3}  {'part':<{width}}  {'score':>5}  {'points':>6}  diagnosis / feedback")
    for r in rows:
        print(f"{r['instance']:>3}  {r['part']:<{width}}  {r['score']:>5.2f}  {r['points']:>6.2f}  "
              f"{(r['diagnosis'] + ': ') if r['diagnosis'] else ''}{r['feedback']}")
    if args.csv:
        atomic_write(args.csv, csv_text(rows))
    return 0
