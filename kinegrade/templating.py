r"""The Jinja environments over ``kinegrade.templates``: one per kind of document.

- ``"html"``: ``.html.j2`` files, autoescaped (what is not marked safe is escaped);
- ``"markdown"``: ``.md.j2`` files;
- ``"latex"``: ``.tex.j2`` files with LaTeX-looking delimiters, ``\VAR{var}`` and
  ``\BLOCK{block}``, so LaTeX's braces and parentheses stay LaTeX's;
- ``"prairielearn"``: question files with ``[[ var ]]`` and ``[% block %]``, so PrairieLearn's
  own mustache ``{{ }}`` passes through.
"""

from __future__ import annotations

from functools import lru_cache

import jinja2

_DELIMITERS = {
    "html": {},
    "markdown": {},
    "latex": dict(variable_start_string="\\VAR{", variable_end_string="}", block_start_string="\\BLOCK{",
                  block_end_string="}", comment_start_string="\\#{", comment_end_string="}"),
    "prairielearn": dict(variable_start_string="[[", variable_end_string="]]", block_start_string="[%",
                         block_end_string="%]", comment_start_string="[#", comment_end_string="#]"),
}


@lru_cache(maxsize=None)
def environment(kind: str) -> jinja2.Environment:
    """The environment for ``kind`` (see the module docstring)."""
    if kind not in _DELIMITERS:
        raise ValueError(f"kind: expected one of {sorted(_DELIMITERS)}; got {kind!r}")
    return jinja2.Environment(loader=jinja2.PackageLoader("kinegrade.templates", "."), autoescape=kind == "html",
                              keep_trailing_newline=True, trim_blocks=True, lstrip_blocks=True,
                              undefined=jinja2.StrictUndefined, **_DELIMITERS[kind])


def render(kind: str, name: str, **context) -> str:
    """Render the template ``name`` (a path under ``templates/``) with ``context``."""
    return environment(kind).get_template(name).render(**context)
