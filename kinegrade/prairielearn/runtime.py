"""The runtime of exported PrairieLearn questions: server.py's phases on PrairieLearn's ``data``.

Exported questions import this module as ``kinegrade_pl.prairielearn.runtime``, from the
copy of kinegrade's runtime modules the exporter writes to ``serverFilesCourse/kinegrade_pl/``
(the explicit list in :data:`kinegrade.prairielearn.export.RUNTIME`: numpy and scipy only;
neither kinegrade nor PrairieLearn's ``prairielearn`` library is needed).

Phases (PrairieLearn's order: generate; then per submission the elements parse, then
``parse``; the elements grade, then ``grade``):

- ``generate``: the variant from ``data["variant_seed"]`` with a seeded
  ``numpy.random.Generator``. ``params`` hold only what the page shows: the student view
  rendered (statement HTML with math, prompts, the shape rule, tolerances, choices);
  ``correct_answers`` are the keys PrairieLearn's answer panel shows (2-D arrays in
  PrairieLearn's ndarray encoding). The instance itself (mistakes, checks) is never stored:
  every later phase regenerates it from the seed, with the problem's points and the course's
  grading policy (``GRADING`` in ``server.py``) applied as in every output.
- ``parse``: re-reads what the element could not (``pi/2``, ``sqrt(3)/2``) with the kinegrade
  parser, turns a 1×n typed for an n×1 into a column with a notice; every message is
  escaped HTML, with the quoted input in ``<code>``.
- ``grade``: :func:`kinegrade.grader.grade_instance` (IK by forward kinematics, named
  mistakes as feedback) written as ``partial_scores``, each weighted by its part's points (as
  whole numbers: the element's ``weight``), and the weighted score PrairieLearn computes from
  them, which is the fraction every other output gives.
- ``test``: correct, incorrect and invalid submissions for PrairieLearn's "Test" button,
  predicting exactly what ``grade`` writes (it runs the same grading).
- ``file``: the variant's figure as SVG.
"""

from __future__ import annotations

import base64
import hashlib
import json
import string
from functools import lru_cache

import numpy as np

from ..grader import FormatError, grade_instance, is_empty_set, parse_matrix
from ..problems import generate as generate_instance
from ..problems.model import Kind
from ..problems.points import integer_weights
from ..problems.policy import GradingPolicy
from ..render.answers import shown, typed
from ..render.figures.svg import render_svg
from ..render.html import escape, inline_html, markdown_html
from ..render.plain import plain_text
from ..render.sheet import problem_sheet
from ..render.workbook import variable
from .workspace import workspace_files

SEED_MODULUS = 2 ** 63


# --- JSON encodings ----------------------------------------------------------------

def to_json(a) -> dict:
    """PrairieLearn's ndarray encoding of a 2-D float array (plain floats, no NaN).

    Kept here rather than importing ``prairielearn.to_json`` so the local tester can run
    questions without PrairieLearn; it writes the same encoding (``np_encoding_version`` 1).
    """
    a = np.asarray(a, dtype=float)
    return {"_type": "ndarray", "_value": [[float(x) + 0.0 for x in r] for r in a], "_dtype": "float64"}


def from_json(v):
    """A value from ``submitted_answers``: ndarray encodings become 2-D arrays; strings stay strings."""
    if isinstance(v, dict) and v.get("_type") == "ndarray":
        return np.atleast_2d(np.array(v["_value"], dtype=float))
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return np.array([[float(v)]])
    if isinstance(v, str):
        return v
    raise FormatError("unrecognised submitted value")


def format_error_html(message: str, raw=None) -> str:
    """A format error as PrairieLearn shows it (HTML): our message, escaped, and the input in ``<code>``."""
    text = escape(message.rstrip(".") + ".")
    if raw is not None:
        raw_text = str(raw)
        raw_text = raw_text if len(raw_text) <= 200 else raw_text[:200] + "…"
        text += f" You typed <code>{escape(raw_text)}</code>."
    return text


# --- the instance, regenerated per phase -------------------------------------------------

@lru_cache(maxsize=64)
def _instance_cached(type_id, seed, options_key, grading_key):
    grading = json.loads(grading_key)
    return GradingPolicy.from_dict(grading).apply(generate_instance(type_id, seed, **dict(options_key)), grading["points"])


def fingerprint(inst) -> str:
    """A digest of the whole instance (key included), stored with the variant when it is generated."""
    return hashlib.sha256(inst.to_json().encode()).hexdigest()[:16]


class VariantMismatch(RuntimeError):
    """The instance drawn again from the seed is not the one the variant was generated with."""


def instance_of(data, type_id, options, grading):
    """The variant's instance, drawn again from ``data["variant_seed"]`` (deterministic, cached per process), under
    ``grading``: the problem's ``points`` and the course's policy (``credit``, ``tolerance``, ``parts``), as the spec says
    (a number alone is the points, with no policy).

    After ``generate`` the instance must be the one the variant was made with (its fingerprint is
    in ``params``): a course that re-exported with another kinegrade version fails loudly here
    instead of grading against a different key.
    """
    seed = int(data["variant_seed"]) % SEED_MODULUS
    grading = {"points": float(grading)} if isinstance(grading, (int, float)) else grading
    inst = _instance_cached(type_id, seed, tuple(sorted(options.items())), json.dumps(grading, sort_keys=True))
    expected = data.get("params", {}).get("fingerprint")
    if expected is not None and expected != fingerprint(inst):
        raise VariantMismatch(f"this variant was generated by another version of kinegrade's runtime (fingerprint {expected}); "
                              "its key cannot be drawn again here. Start a new variant of the question.")
    return inst


def _choice_keys(n):
    """pl-multiple-choice's keys for ``n`` options in fixed order: a, b, c, ..."""
    return list(string.ascii_lowercase[:n])


# --- phases ----------------------------------------------------------------------------

def generate(data, type_id, options, grading, workspace=False, variables=False):
    """Fill ``params`` (the rendered student view) and ``correct_answers``; with ``workspace``, the JupyterLab files;
    with ``variables`` (graded by the workbook's variables, :mod:`.external`), what the external grader needs to draw
    the instance again (the type, options and grading: nothing of the key)."""
    inst = instance_of(data, type_id, options, grading)
    view = inst.student_view()
    sheet = problem_sheet(view, 1)
    params = data["params"]
    if workspace:
        params["_workspace_files"] = workspace_files(view, inst.title, boxes=not variables)
    if variables:
        params["external"] = {"type": type_id, "options": dict(options), "grading": grading}
    params["fingerprint"] = fingerprint(inst)
    params["reads_rows_as_columns"] = True  # for the local tester: a row typed for a column is graded as the column
    params["statement"] = markdown_html(sheet.statement)
    params["figure"] = sheet.figure is not None
    params["figure_alt"] = sheet.figure_alt
    params["parts"] = []
    for p, weight in zip(sheet.parts, integer_weights([s.points for s in view.slots])):
        slot, part = p.slot, inst.part(p.name)
        t = slot.tolerance
        entry = {"name": slot.name, "variable": variable(0, slot.name), "prompt": inline_html(p.prompt), "label": plain_text(p.prompt), "help": p.typing_help,
                 "matrix": not slot.kind.is_number, "scalar": slot.kind == Kind.SCALAR, "count": slot.kind == Kind.COUNT,
                 "choice": slot.kind == Kind.CHOICE, "weight": weight, "comparison": t.mode.value, "rtol": float(t.rtol),
                 "atol": float(t.atol), "digits": int(t.digits), "choices": []}
        if slot.kind == Kind.CHOICE:
            right = part.answer[0, 0]
            entry["choices"] = [{"text": f"{c.number}. {escape(c.text)}", "correct": "true" if c.number == right else "false"}
                                for c in slot.choices]
        elif slot.kind == Kind.COUNT:
            data["correct_answers"][slot.name] = int(round(part.answer[0, 0]))
        elif slot.kind == Kind.SCALAR:
            data["correct_answers"][slot.name] = float(shown(part.answer)[0, 0])
        else:
            data["correct_answers"][slot.name] = to_json(shown(part.answer))
            if part.answer.size == 0:  # no solution: pl-matrix-input shows an empty array's MATLAB form as "[", so say it
                data["correct_answers"].setdefault("_none", []).append({"label": entry["label"]})
        params["parts"].append(entry)


def _read(slot, value):
    """A parsed value checked against the slot: numbers are one number; a row typed for a column is turned."""
    if slot.kind.is_number:
        if value.shape != (1, 1):
            raise FormatError("give one number")
        return float(value[0, 0]), None
    if slot.columns == 1 and value.shape == (1, slot.rows) and slot.rows > 1:
        return value.T, "You typed a row; it was read as a column."
    return value, None


def workbook_problem(files) -> str | None:
    """What is wrong with a saved ``Workbook.ipynb`` among the submitted ``_files`` (None: absent or a notebook).

    The boxes are what is graded; this only tells the student (and the instructor reviewing it) that the
    file saved with the submission cannot be opened as a notebook (:func:`.workspace.notebook_problem`, the
    check the workbook grader makes). Nothing of the file is quoted.

    Examples
    --------
    >>> import base64, json
    >>> ok = base64.b64encode(json.dumps({"nbformat": 4, "nbformat_minor": 5, "metadata": {}, "cells": []}).encode())
    >>> workbook_problem([{"name": "Workbook.ipynb", "contents": ok.decode()}]) is None
    True
    >>> workbook_problem([{"name": "Workbook.ipynb", "contents": base64.b64encode(b"not json").decode()}])
    'it is not JSON'
    """
    from .workspace import MAX_WORKBOOK_BYTES, WORKBOOK, notebook_problem

    entry = next((f for f in files or () if isinstance(f, dict) and f.get("name") == WORKBOOK), None)
    if entry is None:
        return None
    contents = entry.get("contents")
    if not isinstance(contents, str) or len(contents) > MAX_WORKBOOK_BYTES * 4 // 3 + 4:
        return "it is larger than 5 MB" if isinstance(contents, str) else "its contents are missing"
    try:
        raw = base64.b64decode(contents, validate=True)
    except ValueError:
        return "it is not JSON"
    return notebook_problem(raw)[1]


def parse(data, type_id, options, grading):
    """Read what the elements could not; make columns of rows typed for columns; check a saved workbook. Messages are
    escaped HTML."""
    view = instance_of(data, type_id, options, grading).student_view()
    broken = workbook_problem(data["submitted_answers"].get("_files"))
    if broken:
        data["feedback"]["workbook"] = (f"The Workbook.ipynb saved with this submission cannot be opened as a notebook "
                                        f"({broken}); your answers in the boxes were graded as usual.")
    for slot in view.slots:
        name = slot.name
        if slot.kind == Kind.CHOICE:
            continue  # pl-multiple-choice parses its own options
        raw = data["raw_submitted_answers"].get(name)
        if raw is None:
            continue
        if slot.kind == Kind.JOINT_ANGLE_SET and is_empty_set(str(raw)):  # "none": no solution
            data["format_errors"].pop(name, None)
            data["submitted_answers"][name] = to_json(np.zeros((slot.rows, 0)))
            data["submitted_answers"].setdefault("_pl_matrix_input_format", {})[name] = "python"  # shown as [], not "["
            continue
        try:
            value = parse_matrix(str(raw)).value if name in data["format_errors"] else from_json(data["submitted_answers"].get(name))
            if isinstance(value, str):
                value = parse_matrix(value).value
            value, note = _read(slot, value)
        except FormatError as exc:
            data["format_errors"][name] = format_error_html(f"{str(exc)[:1].upper()}{str(exc)[1:]}", raw)
            continue
        data["format_errors"].pop(name, None)
        data["submitted_answers"][name] = value if isinstance(value, float) else to_json(value)
        if note:
            data["feedback"][f"{name}_shape"] = note


def _submissions(data, view):
    """What to grade, part by part, from ``submitted_answers`` after parsing."""
    subs = {}
    for slot in view.slots:
        name = slot.name
        if name in data["format_errors"]:
            continue
        sub = data["submitted_answers"].get(name)
        if sub is None:
            continue
        if slot.kind == Kind.CHOICE:
            keys = [o.get("key") for o in data["params"].get(name, [])] or _choice_keys(len(slot.choices))
            if sub in keys and keys.index(sub) < len(slot.choices):
                subs[name] = np.array([[float(slot.choices[keys.index(sub)].number)]])
            continue
        subs[name] = from_json(sub)
    return subs


def write_scores(data, inst, result, notes) -> None:
    """``partial_scores`` (each part weighted by its points, as whole numbers), the score PrairieLearn
    computes from them (``set_weighted_score_data``'s sum) and the feedback shown, escaped HTML.

    ``notes`` are what ``parse`` said of a part's input (a row read as a column), added to its feedback.
    """
    weights = dict(zip([p.name for p in inst.parts], integer_weights([p.points for p in inst.parts])))
    labels = {p.name: plain_text(p.prompt) for p in inst.parts}
    shown = []
    for name, g in result.grades.items():
        text = escape(g.feedback) + (" " + escape(notes[name]) if notes.get(name) else "")
        data["partial_scores"][name] = {"score": float(g.score), "weight": weights[name], "feedback": text}
        shown.append({"name": name, "label": labels[name], "text": text})
    data["feedback"]["parts"] = shown
    total = sum(ps["weight"] for ps in data["partial_scores"].values())
    data["score"] = sum(ps["score"] * ps["weight"] for ps in data["partial_scores"].values()) / total if total else 0.0


def grade(data, type_id, options, grading):
    """The kinegrade grader on every part; PrairieLearn's weighted total (the fraction every output gives)."""
    inst = instance_of(data, type_id, options, grading)
    result = grade_instance(inst, _submissions(data, inst.student_view()))
    write_scores(data, inst, result, {name: data["feedback"].get(f"{name}_shape") for name in result.grades})
    # pl-number-input and pl-multiple-choice show their own feedback beside the box: not listed twice
    own = {s.name for s in inst.student_view().slots if s.kind in (Kind.SCALAR, Kind.CHOICE)}
    data["feedback"]["parts"] = [item for item in data["feedback"]["parts"] if item["name"] not in own]


def test(data, type_id, options, grading):
    """Submissions for PrairieLearn's question tester, with exactly the results ``grade`` will write."""
    inst = instance_of(data, type_id, options, grading)
    view = inst.student_view()
    kind = data["test_type"]
    if kind not in ("correct", "incorrect", "invalid"):
        raise ValueError(f"test_type: expected correct, incorrect or invalid; got {kind!r}")
    data["partial_scores"].clear()
    data["format_errors"].clear()
    subs = {}
    for slot in view.slots:
        name, part = slot.name, inst.part(slot.name)
        if kind == "invalid":
            if slot.kind == Kind.CHOICE:
                data["raw_submitted_answers"][name] = "0"
                data["format_errors"][name] = "INVALID choice"
            else:
                data["raw_submitted_answers"][name] = "[1, 2"
                data["format_errors"][name] = format_error_html("A bracket is not closed", "[1, 2")
            continue
        if slot.kind == Kind.CHOICE:
            numbers = [c.number for c in slot.choices]
            right = numbers.index(part.answer[0, 0])
            pick = right if kind == "correct" else (right + 1) % len(numbers)
            data["raw_submitted_answers"][name] = _choice_keys(len(numbers))[pick]
            subs[name] = np.array([[float(numbers[pick])]])
            continue
        if kind == "correct":
            value = part.answer
        elif slot.kind.is_number:
            value = part.answer + 10.0 + abs(part.answer)
        elif part.answer.size == 0:  # no solution: any column is wrong
            value = np.full((part.answer.shape[0], 1), 100.0)
        else:
            value = part.answer + 100.0
        value = np.round(value) if slot.kind == Kind.COUNT else value
        data["raw_submitted_answers"][name] = repr(float(value[0, 0])) if slot.kind.is_number and slot.kind != Kind.COUNT \
            else (str(int(value[0, 0])) if slot.kind == Kind.COUNT else typed(value))
        subs[name] = value
    if kind == "invalid":
        return
    write_scores(data, inst, grade_instance(inst, subs), {})
    data["feedback"].clear()


def test_variables(data, type_id, options, grading):
    """PrairieLearn's tester on a question graded by its workbook (:mod:`.external`): its submissions carry no
    files, so each is invalid for the missing required ``Workbook.ipynb`` (what ``pl-workspace`` says), predicted."""
    from .workspace import WORKBOOK

    data["partial_scores"].clear()
    data["format_errors"].clear()
    data["format_errors"]["_files"] = [f"The following required files were missing: {WORKBOOK}"]
    data["score"] = 0.0


def file(data, type_id, options, grading):
    """The variant's figure (``figure.svg``)."""
    if data.get("filename") != "figure.svg":
        return None
    inst = instance_of(data, type_id, options, grading)
    return render_svg(inst.figure) if inst.figure is not None else None
