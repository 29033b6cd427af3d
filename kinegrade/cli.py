"""The ``kinegrade`` command: a thin layer over the library.

Each room registers its own subcommands beside their options (``register(commands)`` in
:mod:`.solve`, :mod:`.commands`, :mod:`.demo`, and each product folder's ``cli``, with the pieces
of :mod:`.arguments`); this module only builds the parser from them and runs the chosen one. Bad input gives one clear line on
stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys

from . import __version__
from .arguments import Commands, _Parser

def build_parser() -> argparse.ArgumentParser:
    from . import commands, demo, solve
    from .documents import cli as documents
    from .moodle import cli as moodle
    from .notebooks import cli as notebooks
    from .prairielearn import cli as prairielearn

    parser = _Parser(prog="kinegrade", description="Kinematics problems, answer keys and grading.")
    parser.add_argument("--version", action="version", version=f"kinegrade {__version__}")
    registry = Commands(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    for room in (solve, commands, prairielearn, moodle, notebooks, documents, demo):  # the order --help lists them
        room.register(registry)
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
