"""The runtime of exported PrairieLearn questions: server.py's phases on PrairieLearn's ``data``.

Exported questions import this module from ``serverFilesCourse/kinegrade_pl/pl.py``,
a copy made by the exporter together with the reference solver, the problem
generators and the grader (numpy and scipy only; neither kinegrade nor
PrairieLearn's own ``prairielearn`` library is needed), so a question runs
wherever PrairieLearn runs it.

Phases (PrairieLearn's order: generate; then per submission the elements parse,
then ``parse``; the elements grade, then ``grade``):

- ``generate``: a fresh variant from ``data["variant_seed"]`` with a seeded
  ``numpy.random.Generator``; ``params`` hold the statement (HTML with math),
  prompts, tolerances and the key; ``correct_answers`` are 2-D arrays in
  PrairieLearn's ndarray JSON encoding (vectors as (n, 1) columns).
- ``parse``: re-reads what the element could not (``pi/2``, ``sqrt(3)/2``) with the
  kinegrade parser, and turns a 1×n typed for an n×1 into a column with a notice.
- ``grade``: the kinegrade grader per part (IK by forward kinematics, named mistakes
  as feedback), partial scores with weight 1 and the weighted total PrairieLearn uses.
- ``test``: correct, incorrect and invalid submissions for PrairieLearn's question tester.
- ``file``: the figure of the variant as SVG.
"""

from __future__ import annotations

import html
import re

import numpy as np

from .grader import FormatError, grade as grade_part, parse_matrix
from .problems import generate as generate_instance
from .problems.model import Instance
from .problems.svgfigure import render_robot_svg

NUMBER_KINDS = ("scalar", "choice")


# --- JSON encodings ----------------------------------------------------------------

def to_json(a) -> dict:
    """PrairieLearn's ndarray encoding of a 2-D float array (plain floats, no NaN)."""
    a = np.asarray(a, dtype=float)
    return {"_type": "ndarray", "_value": [[float(x) + 0.0 for x in row] for row in a], "_dtype": "float64"}


def from_json(v):
    """A value from ``submitted_answers``: ndarray encodings become 2-D arrays."""
    if isinstance(v, dict) and v.get("_type") == "ndarray":
        return np.atleast_2d(np.array(v["_value"], dtype=float))
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return np.array([[float(v)]])
    if isinstance(v, str):
        return v
    raise FormatError("unrecognised submitted value")


def typed(a) -> str:
    """A 2-D array as a student types it in PrairieLearn's Python form."""
    a = np.asarray(a, dtype=float)
    return "[" + ", ".join("[" + ", ".join(repr(float(x) + 0.0) for x in row) + "]" for row in a) + "]"


# --- Markdown with math → HTML ---------------------------------------------------------

_MATH = re.compile(r"(\$\$.+?\$\$|\$[^$]+?\$)", re.S)


def _mathjax(tex: str) -> str:
    """Math left for MathJax to render (PrairieLearn), escaped for HTML only."""
    return html.escape(tex, quote=False)


def _inline(text: str, math=_mathjax) -> str:
    out = []
    for k, chunk in enumerate(_MATH.split(text)):
        if k % 2:
            out.append(math(chunk))
            continue
        chunk = html.escape(chunk, quote=False)
        chunk = re.sub(r"`([^`]+)`", r"<code>\1</code>", chunk)
        chunk = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", chunk)
        chunk = re.sub(r"(?<![*\w])\*([^*\n]+)\*(?!\w)", r"<em>\1</em>", chunk)
        out.append(chunk)
    return "".join(out)


def markdown_blocks(md: str) -> list:
    """The blocks of a statement: ("ul" | "ol", items), ("table", rows), ("math", tex) or ("p", text).

    The one Markdown reader behind the HTML (here) and LaTeX (kinegrade.documents) renderers.
    """
    blocks = []
    for block in re.split(r"\n\s*\n", md.strip()):
        lines = block.splitlines()
        if all(ln.lstrip().startswith("- ") for ln in lines):
            blocks.append(("ul", [ln.lstrip()[2:] for ln in lines]))
        elif all(re.match(r"\s*\d+\. ", ln) for ln in lines):
            blocks.append(("ol", [re.sub(r"^\s*\d+\. ", "", ln) for ln in lines]))
        elif all(ln.strip().startswith("|") for ln in lines) and len(lines) >= 2:
            rows = [[c.strip() for c in ln.strip().strip("|").split("|")] for ln in lines if not re.match(r"\s*\|[-\s|]+\|\s*$", ln)]
            blocks.append(("table", rows))
        elif block.startswith("$$") and block.endswith("$$"):
            blocks.append(("math", block))
        else:
            blocks.append(("p", " ".join(ln.strip() for ln in lines)))
    return blocks


def markdown_html(md: str, math=_mathjax) -> str:
    """The Markdown of a statement (paragraphs, lists, tables, code, bold) as HTML.

    ``math`` renders each ``$...$`` / ``$$...$$`` span (default: kept for MathJax).

    Examples
    --------
    >>> markdown_html("Find $T_{sb}$:\\n\\n- a `x`\\n- b")
    '<p>Find $T_{sb}$:</p>\\n<ul><li>a <code>x</code></li><li>b</li></ul>'
    """
    out = []
    for kind, body in markdown_blocks(md):
        if kind in ("ul", "ol"):
            out.append(f"<{kind}>" + "".join(f"<li>{_inline(item, math)}</li>" for item in body) + f"</{kind}>")
        elif kind == "table":
            head, *rows = body
            table = "<table class='table table-sm table-bordered' style='width:auto'><thead><tr>" + "".join(f"<th>{_inline(c, math)}</th>" for c in head) + "</tr></thead><tbody>"
            table += "".join("<tr>" + "".join(f"<td>{_inline(c, math)}</td>" for c in row) + "</tr>" for row in rows) + "</tbody></table>"
            out.append(table)
        elif kind == "math":
            out.append(f"<p>{math(body)}</p>")
        else:
            out.append(f"<p>{_inline(body, math)}</p>")
    return "\n".join(out)


def shape_help(part) -> str:
    n, m = part.answer.shape
    if part.kind == "choice":
        return f"Type the number of your choice (0 to {len(part.choices) - 1})."
    if part.kind == "scalar":
        return "A number; arithmetic such as pi/2 or sqrt(3)/2 is fine."
    if part.kind == "joint-angle-set":
        return f"One solution per column: {n} rows, as many columns as solutions, e.g. [[a1, b1], [a2, b2], ...] or [a1 b1; a2 b2; ...]."
    if m == 1:
        return f"A column vector ({n}×1), typed [[a], [b], ...] or [a; b; ...]."
    return f"A {n}×{m} matrix, typed [[a, b, ...], [c, d, ...], ...] or [a b ...; c d ...; ...]."


# --- phases ----------------------------------------------------------------------------

def _instance(data) -> Instance:
    return Instance.from_dict(data["params"]["key"])


def generate(data, type_id, options):
    """Fill ``params`` and ``correct_answers`` for the variant ``data["variant_seed"]``."""
    seed = int(data["variant_seed"]) % (2 ** 63)
    inst = generate_instance(type_id, seed, **options)
    params = data["params"]
    params["statement"] = markdown_html(inst.statement)
    params["figure"] = bool(inst.figure)
    params["parts"] = []
    for p in inst.parts:
        t = p.tolerance
        params["parts"].append({
            "name": p.name, "prompt": markdown_html(p.prompt).removeprefix("<p>").removesuffix("</p>"),
            "number": p.kind in NUMBER_KINDS, "help": shape_help(p), "rtol": float(t.rtol), "atol": float(t.atol),
        })
        if p.kind in NUMBER_KINDS:
            data["correct_answers"][p.name] = float(p.answer[0, 0])
        else:
            data["correct_answers"][p.name] = to_json(p.answer)
    params["key"] = inst.to_dict()


def parse(data):
    """Read what the elements could not; make columns of rows typed for columns."""
    inst = _instance(data)
    for p in inst.parts:
        name = p.name
        raw = data["raw_submitted_answers"].get(name)
        if raw is None:
            continue
        if name in data["format_errors"]:
            try:
                value = parse_matrix(str(raw)).value
            except FormatError as exc:
                data["format_errors"][name] = f"{exc}."
                continue
            del data["format_errors"][name]
        else:
            try:
                value = from_json(data["submitted_answers"].get(name))
                if isinstance(value, str):
                    value = parse_matrix(value).value
            except FormatError as exc:
                data["format_errors"][name] = f"{exc}."
                continue
        if p.kind in NUMBER_KINDS:
            if value.shape != (1, 1):
                data["format_errors"][name] = "Give one number."
                continue
            data["submitted_answers"][name] = float(value[0, 0])
            continue
        if p.answer.shape[1] == 1 and value.shape == p.answer.shape[::-1] and p.shape_policy != "reject":
            value = value.T
            data["feedback"][f"{name}_shape"] = "You typed a row; it was read as a column."
        data["submitted_answers"][name] = to_json(value)


def grade(data):
    """Our grader on every part; PrairieLearn's weighted total."""
    inst = _instance(data)
    total = weight = 0.0
    shown = []
    for p in inst.parts:
        name = p.name
        sub = data["submitted_answers"].get(name)
        if sub is None or name in data["format_errors"]:
            g_score, g_feedback = 0.0, "No answer was given."
        else:
            value = from_json(sub)
            g = grade_part(p, value if not isinstance(value, str) else value)
            g_score, g_feedback = float(g.score), g.feedback
        note = data["feedback"].get(f"{name}_shape")
        text = f"{g_feedback} {note}" if note else g_feedback
        data["partial_scores"][name] = {"score": g_score, "weight": 1, "feedback": text}
        data["feedback"][name] = text
        shown.append({"name": name, "text": text})
        total += g_score
        weight += 1.0
    data["feedback"]["parts"] = shown
    data["score"] = total / weight if weight else 0.0


def test(data):
    """Submissions for PrairieLearn's question tester: correct, incorrect or invalid."""
    inst = _instance(data)
    kind = data["test_type"]
    for p in inst.parts:
        name = p.name
        if kind == "correct":
            data["raw_submitted_answers"][name] = typed(p.answer) if p.kind not in NUMBER_KINDS else repr(float(p.answer[0, 0]))
            data["partial_scores"][name] = {"score": 1.0, "weight": 1}
        elif kind == "incorrect":
            if p.kind == "choice":
                wrong = (p.answer[0, 0] + 1) % max(2, len(p.choices))
                data["raw_submitted_answers"][name] = repr(float(wrong))
            elif p.kind == "scalar":
                data["raw_submitted_answers"][name] = repr(float(p.answer[0, 0] + 10.0 + abs(p.answer[0, 0])))
            else:
                data["raw_submitted_answers"][name] = typed(p.answer + 100.0)
            data["partial_scores"][name] = {"score": 0.0, "weight": 1}
        elif kind == "invalid":
            data["raw_submitted_answers"][name] = "[1, 2"
            data["format_errors"][name] = "a bracket is not closed."
        else:
            raise ValueError(f"test_type: expected correct, incorrect or invalid; got {kind!r}")
    if kind != "invalid":
        data["score"] = 1.0 if kind == "correct" else 0.0


def file(data):
    """The variant's figure (``figure.svg``)."""
    if data.get("filename") == "figure.svg" and data["params"].get("figure"):
        robot = data["params"]["key"]["figure"]["robot"]
        return render_robot_svg(robot)
    return None
