"""The Moodle command: ``export moodle SPEC --variants N --out QUIZ.xml``."""

from __future__ import annotations


def register(commands) -> None:
    from ..arguments import add_spec

    p = commands.add("moodle", "a Moodle XML question bank: a category per problem, N Cloze variants in each", _export,
                     group="export")
    add_spec(p)
    p.add_argument("--variants", type=int, default=10, help="variants per problem (a quiz draws one at random)")
    p.add_argument("--out", required=True, metavar="QUIZ.xml")


def _export(args):
    from ..problems.spec import load_spec
    from .export import write_moodle

    r = write_moodle(load_spec(args.spec), args.variants, args.out)
    print(f"wrote {r.out}: {r.categories} question categories, {r.questions} Cloze questions "
          f"({args.variants} variant(s) each); import it in Moodle under Question bank > Import > Moodle XML format")
    for k, type_id, reason in r.skipped:
        print(f"left out problem {k} ({type_id}): {reason}")
    for k, type_id, codes in r.unexpressed:
        print(f"note: problem {k} ({type_id}): Moodle marks each blank on its own, so the course's credit for "
              f"{', '.join(codes)} cannot be given there (such an answer earns only the blanks it gets right)")
    return 0
