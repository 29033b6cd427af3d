"""The paper commands: ``exam``, ``key`` and ``handout``.

    kinegrade exam SPEC --versions N --out DIR [--no-pdf]
    kinegrade key SPEC [--roster ROSTER.csv] --out DIR
    kinegrade handout SPEC [--roster ROSTER.csv] --out DIR [--no-pdf]
"""

from __future__ import annotations


def register(commands) -> None:
    from ..arguments import add_spec

    p = commands.add("exam", "printable exam versions with answer keys (LaTeX, PDF)", _exam)
    add_spec(p)
    p.add_argument("--versions", type=int, default=1, help="exam versions, each with its own seeds and key")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-pdf", action="store_true", help="write the .tex files only")

    p = commands.add("key", "answer keys with worked steps (HTML, Markdown, LaTeX)", _key)
    add_spec(p)
    p.add_argument("--roster", metavar="ROSTER.csv", help="one key per student (default: one variant)")
    p.add_argument("--out", required=True, metavar="DIR")

    p = commands.add("handout", "student handouts without answers: statements, figures, answer space (PDF, Markdown)",
                     _handout)
    add_spec(p)
    p.add_argument("--roster", metavar="ROSTER.csv", help="one handout per student, with their variants (default: one variant)")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument("--no-pdf", action="store_true", help="write the Markdown and .tex files only")


def _students(args):
    from ..files import read_roster
    from .keys import SAMPLE

    if not args.roster:
        return [SAMPLE]
    notes = []
    ids = read_roster(args.roster, notes)
    for note in dict.fromkeys(notes):
        print(f"note: {note}")
    return ids


def _pdf_line(r, no_pdf) -> str:
    return "PDFs built." if r["pdf"] else "No PDFs (--no-pdf)." if no_pdf else f"No PDFs: {r['message']}"


def _exam(args):
    from ..arguments import progress_wanted
    from ..problems.spec import load_spec
    from .exam import write_exam

    r = write_exam(load_spec(args.spec), args.versions, args.out, pdf=not args.no_pdf, progress=progress_wanted())
    print(f"wrote {r['versions']} exam version(s) under {r['out']} (exam.tex, key.tex per version; versions.csv)")
    print(_pdf_line(r, args.no_pdf))
    return 0


def _key(args):
    from ..arguments import progress_wanted
    from ..problems.spec import load_spec
    from .keys import write_keys

    r = write_keys(load_spec(args.spec), _students(args), args.out, progress=progress_wanted())
    print(f"wrote {r['keys']} answer key(s) (HTML with MathML, Markdown, LaTeX) and {r['out']}/index.html")
    if r["removed"]:
        print(f"removed {len(r['removed'])} key file(s) of an earlier run for students not listed now")
    return 0


def _handout(args):
    from ..arguments import progress_wanted
    from ..problems.spec import load_spec
    from .handout import write_handouts

    r = write_handouts(load_spec(args.spec), _students(args), args.out, pdf=not args.no_pdf, progress=progress_wanted())
    print(f"wrote {r['handouts']} handout(s) without answers under {r['out']} (Markdown, LaTeX, figures)")
    print(_pdf_line(r, args.no_pdf))
    return 0
