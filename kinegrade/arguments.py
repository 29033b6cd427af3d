"""The pieces every subcommand is built from: the parser, the registry rooms add their commands to, SPEC.

Rooms import this module (never :mod:`kinegrade.cli`, which imports the rooms).
"""

from __future__ import annotations

import argparse
import sys

#: What SPEC is, in every command that takes one.
SPEC_HELP = ("an assignment spec: a TOML file naming the problems, their options and points, and the course secret "
             "(problems/specs/ has one per topic; `kinegrade list` shows the types and options)")

#: Commands that group others: name -> (help, the attribute that holds the chosen one).
GROUPS = {"export": ("export an assignment spec to a course platform", "target"),
          "notebooks": ("Jupyter assignments and the sandboxed notebook autograder", "action")}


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


class Commands:
    """Where a room registers its subcommands: ``commands.add("exam", "help", handler, group=None)``."""

    def __init__(self, subparsers):
        self._sub, self._groups = subparsers, {}

    def add(self, name: str, help: str, handler, group: str | None = None) -> argparse.ArgumentParser:
        """A subcommand (in ``group``, e.g. ``export``) whose ``handler(args)`` returns the exit status; add its options."""
        where = self._sub
        if group is not None:
            if group not in self._groups:
                text, dest = GROUPS[group]
                self._groups[group] = self._sub.add_parser(group, help=text).add_subparsers(
                    dest=dest, required=True, parser_class=_Parser)
            where = self._groups[group]
        p = where.add_parser(name, help=help)
        p.set_defaults(func=handler)
        return p


def add_spec(p: argparse.ArgumentParser) -> None:
    """The SPEC argument, as every command that takes one states it."""
    p.add_argument("spec", metavar="SPEC", help=SPEC_HELP)


def progress_wanted() -> bool:
    """Progress bars only on a terminal: piped output and logs stay clean."""
    return sys.stderr.isatty()
