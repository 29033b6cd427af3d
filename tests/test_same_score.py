"""The same answers earn the same score in every output: PrairieLearn, notebooks, Gradescope, grade-answers, Moodle.

One spec with every problem type at 0.7 points, so parts are worth uneven shares (0.4 / 0.3, 0.3 / 0.2 / 0.2, ...).
Three students answer in three patterns (only the first part right, only the last, all of them); each output grades
their answers to their own variants, and every output must give each problem the fraction ``grade_instance`` gives.
"""

import csv
import importlib.util
import json
import re
import sys
import xml.etree.ElementTree as ET

import nbformat
import numpy as np
import pytest

from gradescope_layout import layout, run
from kinegrade import problems
from kinegrade.cli import main
from kinegrade.grader import grade_instance
from kinegrade.moodle.export import quiz_xml
from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks
from kinegrade.notebooks.gradescope import gradescope_config, write_autograder
from kinegrade.prairielearn.export import export_course
from kinegrade.prairielearn.emulator.elements import elements
from kinegrade.prairielearn.emulator.mustache import render_mustache
from kinegrade.prairielearn.emulator.phases import run_phase, submit
from kinegrade.problems.model import Kind
from kinegrade.problems.points import integer_weights
from kinegrade.problems.spec import instances_for, quiz_instance, spec_from_dict, student_seed
from kinegrade.render.answers import python_literal, typed

pytestmark = pytest.mark.xdist_group("sandbox")

SPEC = spec_from_dict({"title": "Same score", "id": "same-score", "secret": "same-score-secret-1",
                       "problems": [{"type": t, "id": t, "points": 0.7} for t in problems.types()]})
PATTERNS = {"first": lambda n: [k == 0 for k in range(n)], "last": lambda n: [k == n - 1 for k in range(n)],
            "all": lambda n: [True] * n}


def _wrong(part):
    """An answer of the right form that is plainly wrong."""
    a = part.answer
    if part.kind == Kind.CHOICE:
        return np.array([[next(c.number for c in part.choices if c.number != a[0, 0])]], float)
    if part.kind == Kind.COUNT:
        return a + 1
    return a + 100.0 + np.abs(a)


def _answers(inst, pattern):
    """Part name -> the value answered: the key where the pattern says right, else a wrong one."""
    rights = PATTERNS[pattern](len(inst.parts))
    return {p.name: (p.answer if right else _wrong(p)) for p, right in zip(inst.parts, rights)}


def _expected(inst, answers):
    result = grade_instance(inst, {k: typed(v) for k, v in answers.items()})
    rights = [np.array_equal(answers[p.name], p.answer) for p in inst.parts]
    assert [result.grades[p.name].score for p in inst.parts] == [float(r) for r in rights], (inst.type, result.grades)
    return result.fraction


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    base = tmp_path_factory.mktemp("same")
    instances = {sid: instances_for(SPEC, sid) for sid in PATTERNS}
    answers = {sid: [_answers(i, sid) for i in instances[sid]] for sid in PATTERNS}
    expected = {sid: [_expected(i, a) for i, a in zip(instances[sid], answers[sid])] for sid in PATTERNS}
    return {"base": base, "instances": instances, "answers": answers, "expected": expected}


def test_the_spec_splits_points_unevenly(world):
    shares = {tuple(p.points for p in inst.parts) for inst in world["instances"]["first"]}
    assert (0.4, 0.3) in shares and (0.3, 0.2, 0.2) in shares


def test_grade_answers(world, capsys):
    base = world["base"]
    for sid in PATTERNS:
        key, ans = base / f"key-{sid}.json", base / f"answers-{sid}.json"
        key.write_text(json.dumps([i.to_dict() for i in world["instances"][sid]]))
        ans.write_text(json.dumps([{k: typed(v) for k, v in a.items()} for a in world["answers"][sid]]))
        assert main(["grade-answers", str(key), str(ans), "--csv", str(base / f"grades-{sid}.csv")]) == 0
        rows = list(csv.DictReader((base / f"grades-{sid}.csv").open()))
        for k, inst in enumerate(world["instances"][sid], 1):
            points = sum(float(r["points"]) for r in rows if int(r["instance"]) == k)
            assert points / inst.points == pytest.approx(world["expected"][sid][k - 1], abs=1e-12), (sid, inst.type)


def _pl_raw(slot, value):
    """What a student types into the element for ``value``."""
    if slot.kind == Kind.CHOICE:
        return "abcdefghij"[[c.number for c in slot.choices].index(value[0, 0])]
    if slot.kind == Kind.COUNT:
        return str(int(value[0, 0]))
    if slot.kind == Kind.SCALAR:
        return repr(float(value[0, 0]))
    return typed(value)


def test_prairielearn(world):
    course = world["base"] / "pl"
    export_course(SPEC, course)
    sys.path.insert(0, str(course / "serverFilesCourse"))
    try:
        for p, k in zip(SPEC.problems, range(len(SPEC.problems))):
            qdir = course / "questions" / SPEC.slug / p.id
            spec = importlib.util.spec_from_file_location(f"server_{k}", qdir / "server.py")
            server = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(server)
            html = (qdir / "question.html").read_text()
            for sid in PATTERNS:
                inst = world["instances"][sid][k]
                seed = student_seed(SPEC.secret, SPEC.slug, sid, p.id)  # the variant the student's notebook has
                base = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
                run_phase(server, "generate", base, seed)
                els = elements(render_mustache(html, [base]))
                for el in els:
                    el.prepare(base)
                weights = {el.name: el.weight for el in els}
                assert weights == dict(zip([q.name for q in inst.parts], integer_weights(
                    [q.points for q in inst.parts]))), p.type
                for el in els:  # each element states its part's own comparison
                    t, attrs = inst.part(el.name).tolerance, el.attrs
                    if el.tag in ("pl-matrix-input", "pl-number-input"):
                        assert (attrs["comparison"], float(attrs["rtol"]), float(attrs["atol"]), int(attrs["digits"])) == \
                            (t.mode.value, t.rtol, t.atol, t.digits)
                raw = {s.name: _pl_raw(s, world["answers"][sid][k][s.name]) for s in inst.student_view().slots}
                data = submit(server, base, els, raw, seed)
                assert not data["format_errors"], (p.type, data["format_errors"])
                assert data["score"] == pytest.approx(world["expected"][sid][k], abs=1e-12), (sid, p.type, data["partial_scores"])
    finally:
        sys.path.pop(0)


def _answered(notebook_path, answers):
    """The student's workbook with every answer cell set to the pattern's answer."""
    nb = nbformat.read(notebook_path, 4)
    for cell in nb.cells:
        meta = cell.get("metadata", {}).get("kinegrade")
        if meta:
            value = answers[meta["problem"]][meta["part"]]
            cell.source = f"{meta['variable']} = {python_literal(value)}"
    return nb


def _per_problem(parts, variables):
    """(points, max) per problem from a grader's per-variable points."""
    out = {}
    for var, k, _ in variables:
        got, top = parts[var]
        p, m = out.get(k, (0.0, 0.0))
        out[k] = (p + got, m + top)
    return [out[k][0] / out[k][1] for k in sorted(out)]


def test_notebooks_and_gradescope(world):
    base = world["base"]
    paths = assign(SPEC, list(PATTERNS), base / "hw", execute_solutions=False)
    key = json.loads((paths["key"] / "key.json").read_text())
    subs = base / "submissions"
    subs.mkdir()
    for sid in PATTERNS:
        nbformat.write(_answered(paths["students"] / f"{sid}.ipynb", world["answers"][sid]), subs / f"{sid}.ipynb")
    report = grade_notebooks(subs, paths["key"], base / "graded", jobs=1, progress=False)
    rows = {r.student: r for r in report["rows"]}
    for sid in PATTERNS:
        variables = key["students"][sid]["variables"]
        got = _per_problem({v: (p.points, p.max) for v, p in rows[sid].parts.items()}, variables)
        assert got == pytest.approx(world["expected"][sid], abs=1e-12), sid
    # Gradescope: the same workbook through run_autograder, one test per part
    paths["autograder"] = write_autograder(paths["key"], base / "autograder.zip", gradescope_config())
    root = layout(base, paths, "gs", (subs / "first.ipynb").read_bytes(), [{"email": "first", "name": "F"}])
    proc, results = run(root)
    assert results is not None, proc.stdout + proc.stderr
    tests = {t["tags"][0]: (t["score"], t["max_score"]) for t in results["tests"]}
    got = _per_problem(tests, key["students"]["first"]["variables"])
    assert got == pytest.approx(world["expected"]["first"], abs=1e-12)


_BLANK = re.compile(r"\{(\d+):(NUMERICAL|MULTICHOICE):([^}]*)\}")


def _moodle_fraction(question_text, entries):
    """How Moodle marks a Cloze question: each blank on its own, weighted; ``entries`` are the typed numbers in order."""
    blanks = _BLANK.findall(question_text)
    assert len(blanks) == len(entries)
    earned = total = 0
    for (weight, kind, body), x in zip(blanks, entries):
        w = int(weight)
        total += w
        if kind == "MULTICHOICE":
            right = next(opt[len("%100%"):] for opt in body.split("~") if opt.startswith("%100%"))
            earned += w * (float(right) == x)
        else:
            value, tol = (float(v) for v in re.fullmatch(r"=(-?[0-9.]+):([0-9.]+)", body).groups())
            earned += w * (abs(x - value) <= tol)
    return earned / total


def test_moodle(world):
    root = ET.fromstring(quiz_xml(SPEC, 1)[0])
    questions = iter(root.findall("question[@type='cloze']"))
    compared = 0
    for k, p in enumerate(SPEC.problems):
        inst = quiz_instance(SPEC, k, 1)
        if any(q.kind.is_angles for q in inst.parts):
            continue  # IK answers are graded by forward kinematics: left out of the bank (the exporter says so)
        text = next(questions).find("questiontext/text").text
        for pattern in PATTERNS:
            answers = _answers(inst, pattern)
            entries = [float(x) for q in inst.parts for x in answers[q.name].ravel()]
            assert _moodle_fraction(text, entries) == pytest.approx(_expected(inst, answers), abs=1e-12), (pattern, p.type)
            compared += 1
    assert compared >= 3 * 20
