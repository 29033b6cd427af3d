"""The subset of mustache PrairieLearn questions use: sections, inverted sections, escaped and raw variables.

PrairieLearn renders ``question.html`` as a mustache template with the variant's ``data`` before it
finds the elements in the result; :func:`render_mustache` does the same for the local tester.

Examples
--------
>>> render_mustache("{{#params.parts}}<p>{{name}}</p>{{/params.parts}}{{{raw}}}", [{"params": {"parts": [{"name": "a<"}]},
...                  "raw": "<b>"}])
'<p>a&lt;</p><b>'
"""

from __future__ import annotations

import html as htmlmod
import re


def _lookup(stack, name):
    if name == ".":
        return stack[-1]
    for ctx in reversed(stack):
        value, ok = ctx, True
        for part in name.split("."):
            if isinstance(value, dict) and part in value:
                value = value[part]
            else:
                ok = False
                break
        if ok:
            return value
    return None


_SECTION = re.compile(r"\{\{([#^])\s*([\w.]+)\s*\}\}(.*?)\{\{/\s*\2\s*\}\}", re.S)


def render_mustache(template, stack):
    def section(m):
        kind, name, body = m.group(1), m.group(2), m.group(3)
        value = _lookup(stack, name)
        if kind == "^":
            return render_mustache(body, stack) if not value else ""
        if not value:
            return ""
        if isinstance(value, list):
            return "".join(render_mustache(body, stack + [v]) for v in value)
        return render_mustache(body, stack + ([value] if isinstance(value, dict) else []))

    text = _SECTION.sub(section, template)
    text = re.sub(r"\{\{\{\s*([\w.]+)\s*\}\}\}", lambda m: str(_lookup(stack, m.group(1)) or ""), text)
    return re.sub(r"\{\{\s*([\w.]+)\s*\}\}", lambda m: htmlmod.escape(str(v)) if (v := _lookup(stack, m.group(1))) is not None else "", text)
