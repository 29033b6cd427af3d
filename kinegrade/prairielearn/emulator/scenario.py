"""One variant put through every check the tester makes, as PrairieLearn's "Test" button and a student would.

For each variant: ``generate``, ``question.html`` rendered and its elements prepared, then correct,
wrong, sign-flipped, shape-mistaken, malformed and markup-carrying answers submitted through the
elements and the phases (each with the outcome it must have, and no typed markup coming back
unescaped), then ``test()`` replayed for each test type and compared, as PrairieLearn compares it,
with what grading gives: every ``partial_scores`` entry, the ``score`` and the ``format_errors`` keys.
"""

from __future__ import annotations

import base64
import copy
import itertools

import numpy as np

from .elements import ElementError, elements, from_json, is_glob, typed, weighted_score
from .external import check_external
from .mustache import render_mustache
from .phases import Failure, run_phase, submit
from .workspace import check_workspace

MARKUP = "<svg/onload=alert(1)><b>x</b>"


def submissions(base, els):
    """The answer sets to try: name → raw answer, with the expected outcome."""
    correct, wrong, flipped, shape, malformed, markup = {}, {}, {}, {}, {}, {}
    for el in els:
        tag, name = el.tag, el.name
        true = base["correct_answers"].get(name)
        if true is None:
            continue
        if tag == "pl-multiple-choice":
            keys = [o["key"] for o in base["params"][name]]
            correct[name] = shape[name] = true["key"]
            wrong[name] = flipped[name] = next((k for k in keys if k != true["key"]), true["key"])
            malformed[name] = markup[name] = "zz"
            continue
        a = from_json(true)
        correct[name] = typed(a)
        wrong[name] = typed(np.round(a + 1000.0 + np.abs(a)))
        flipped[name] = typed(-a - 1.0)
        shape[name] = typed(a.T) if a.shape[1] == 1 and a.shape[0] > 1 else typed(a)
        malformed[name] = "[1, 2" if tag == "pl-matrix-input" else "one and a half"
        markup[name] = f"[{MARKUP}]" if tag == "pl-matrix-input" else MARKUP
    rows_as_columns = bool(base["params"].get("reads_rows_as_columns")) if isinstance(base["params"], dict) else False
    return [("correct", correct, "score == 1"), ("wrong", wrong, "score < 1"), ("sign-flipped", flipped, "score < 1"),
            ("shape", shape, "score == 1" if rows_as_columns else "graded"), ("malformed", malformed, "format error"),
            ("markup", markup, "format error")]


def unescaped_markup(data):
    """Where a message the question wrote would render the student's markup as markup, or None."""
    for where in ("format_errors", "feedback"):
        for name, text in (data.get(where) or {}).items():
            if isinstance(text, str) and ("<svg" in text.lower() or "<b>x</b>" in text):
                return f"{where}[{name!r}]"
    for name, ps in (data.get("partial_scores") or {}).items():
        fb = ps.get("feedback") if isinstance(ps, dict) else None
        if isinstance(fb, str) and ("<svg" in fb.lower() or "<b>x</b>" in fb):
            return f"partial_scores[{name!r}]['feedback']"
    return None


def _saved_files(base):
    """What a student's opened and saved workspace submits: its files as PrairieLearn attaches them (base64)."""
    out = []
    for f in base["params"].get("_workspace_files", []) or []:
        if isinstance(f, dict) and isinstance(f.get("contents"), str):
            encoded = f["contents"] if f.get("encoding") == "base64" else base64.b64encode(f["contents"].encode()).decode()
            out.append({"name": f["name"], "contents": encoded})
    return out


def check_variant(server, question_html, seed, report, workspace=None, external=None):
    """``workspace``: (course folder, question folder, the question's ``workspaceOptions`` or None); ``external``: its
    ``externalGradingOptions`` when it is graded externally (:mod:`.external`)."""
    base = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
    run_phase(server, "generate", base, seed)
    if external is not None:
        render_mustache(question_html, [base])
        if workspace is not None:
            check_workspace(base, workspace[0], workspace[1], workspace[2] is not None, report)
        check_external(workspace[0], external, base, report)
        return
    options = workspace[2] if workspace is not None else None
    if options is not None:  # PrairieLearn: a workspace's graded files that are not globs are required, before prepare
        required = [g for g in options.get("gradedFiles", []) if isinstance(g, str) and not is_glob(g)]
        base["params"]["_workspace_required_file_names"] = required
        base["params"]["_required_file_names"] = list(base["params"].get("_required_file_names", [])) + required
    rendered = render_mustache(question_html, [base])
    els = elements(rendered)
    inputs = [el for el in els if el.tag != "pl-workspace"]  # pl-workspace takes part in parse only
    if not inputs:
        raise Failure("question.html has no input elements after rendering")
    for el in els:
        try:
            el.prepare(base)
        except ElementError as exc:
            raise Failure(str(exc)) from None
    run_phase(server, "prepare", base, seed)
    if workspace is not None:
        check_workspace(base, workspace[0], workspace[1], options is not None, report)
    for el in inputs:
        if el.name not in base["correct_answers"] and el.tag != "pl-string-input":
            raise Failure(f"{el.tag} {el.name!r} has no correct_answers entry")
        if el.tag == "pl-matrix-input":
            c = base["correct_answers"][el.name]
            if not (isinstance(c, dict) and c.get("_type") == "ndarray" and len(np.shape(c["_value"])) == 2):
                raise Failure(f"correct_answers[{el.name!r}] is not a 2-D ndarray encoding")
    # a student who works on paper, and PrairieLearn's tester, submit no files; one who saved the workspace submits them
    ways = [("", None)] + ([(" with the saved workspace", _saved_files(base))] if options is not None else [])
    for (label, raw, expect), (how, files) in itertools.product(submissions(base, inputs), ways):
        if not raw:
            continue
        label += how
        data = submit(server, base, els, raw, seed, files)
        ok = {"score == 1": lambda d: not d["format_errors"] and abs(d["score"] - 1) < 1e-9,
              "score < 1": lambda d: not d["format_errors"] and d["score"] < 1 - 1e-9,
              "format error": lambda d: bool(d["format_errors"]) and set(d["format_errors"]) == set(raw),
              "graded": lambda d: True}[expect](data)
        report["checks"] += 1
        if not ok:
            got = f"format errors {data['format_errors']}" if data["format_errors"] else f"score {data['score']:.3g}"
            raise Failure(f"{label} answers: expected {expect}, got {got}")
        where = unescaped_markup(data)
        if where:
            raise Failure(f"{label} answers: {where} holds the typed markup unescaped (PrairieLearn shows it as HTML)")
    if hasattr(server, "test"):
        for test_type in ("correct", "incorrect", "invalid"):
            t = copy.deepcopy(base)
            t.update({"raw_submitted_answers": {}, "partial_scores": {}, "score": 0.0, "format_errors": {}, "feedback": {},
                      "test_type": test_type})
            for el in els:
                el.test(t)
            before_keys = set(t)
            run_phase(server, "test", t, seed)
            if set(t) != before_keys:
                raise Failure("test: added or removed top-level keys")
            t["score"] = weighted_score(t)  # PrairieLearn recomputes the expected score from partial_scores
            data = submit(server, base, els, t["raw_submitted_answers"], seed)
            report["checks"] += 1
            if set(data["format_errors"]) != set(t["format_errors"]):
                raise Failure(f"test({test_type}): expected format errors on {sorted(t['format_errors'])}, "
                              f"got {sorted(data['format_errors'])}"
                              + (f" ({data['format_errors']['_files'][0]})" if "_files" in data["format_errors"] else ""))
            if test_type == "invalid":
                continue
            if data["partial_scores"] != t["partial_scores"]:
                diff = sorted(k for k in set(data["partial_scores"]) | set(t["partial_scores"])
                              if data["partial_scores"].get(k) != t["partial_scores"].get(k))
                name = diff[0]
                raise Failure(f"test({test_type}): partial_scores[{name!r}] expected {t['partial_scores'].get(name)}, "
                              f"graded {data['partial_scores'].get(name)} (PrairieLearn compares them exactly)")
            if data["score"] != t["score"]:
                raise Failure(f"test({test_type}): expected score {t['score']}, graded {data['score']}")
