"""The same answers earn the same score in every output: PrairieLearn, notebooks, Gradescope, grade-answers, Moodle.

Two worlds. "uneven": one spec with every problem type at 0.7 points, so parts are worth uneven shares (0.4 / 0.3,
0.3 / 0.2 / 0.2, ...); three students answer in three patterns (only the first part right, only the last, all of
them). "policy": a spec with a course's ``[grading]`` tables (credit for named mistakes, tolerances, points per part);
students answer right, with one part transposed, with angles in degrees, with the rows of a twist swapped, and at
2.5 significant figures. Each output grades each student's answers to their own variants, and every output must give
each problem the fraction ``grade_instance`` gives (Moodle where Cloze can express it).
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
from kinegrade.moodle.export import quiz_xml, write_moodle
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

UNEVEN = spec_from_dict({"title": "Same score", "id": "same-score", "secret": "same-score-secret-1",
                         "problems": [{"type": t, "id": t, "points": 0.7} for t in problems.types()] +
                                     [{"type": t, "id": f"{t}-none", "points": 0.7, "options": {"case": "none"}}  # empty sets
                                      for t in ("ik-planar-2r", "ik-spherical-wrist")]})
POLICY = spec_from_dict({"title": "Same policy", "id": "same-policy", "secret": "same-policy-secret-1",
                         "grading": {"credit": {"transposed": 0.5, "degrees": 0.5, "twist-order-swapped": 0.25}},
                         "problems": [
                             {"type": "jacobian-space", "points": 7, "grading": {"tolerance": {"sigfig": 3}}},
                             {"type": "twist-from-rates", "points": 10, "grading": {"parts": {"V_s": 6, "V_b": 4}}},
                             {"type": "ik-numerical", "points": 5, "grading": {"parts": {"theta1": 2, "theta": 3},
                                                                              "credit": {"degrees": 0.25}}},
                             {"type": "poe-fk", "points": 4, "grading": {"tolerance": {"rtol": 0.02, "atol": 0.01}}},
                             {"type": "screw-axis", "points": 3, "grading": {"tolerance": {"decdig": 2}}}]})
PATTERNS = {"first": lambda n: [k == 0 for k in range(n)], "last": lambda n: [k == n - 1 for k in range(n)],
            "all": lambda n: [True] * n}


def _sig(a, k):
    with np.errstate(divide="ignore"):
        mag = np.floor(np.log10(np.where(a == 0, 1.0, np.abs(a))))
    return np.round(a * 10.0 ** (k - 1 - mag)) / 10.0 ** (k - 1 - mag)


def _policy_answer(part, how):
    """A part answered ``how``: right, transposed, in degrees, rows swapped, or at 2.5 significant figures."""
    a = part.answer
    if how == "transposed" and a.shape[0] > 1 and a.shape[1] > 1:
        return a.T
    if how == "degrees" and (part.kind.is_angles or part.name == "theta1"):
        return np.degrees(a)
    if how == "swapped" and a.shape == (6, 1):
        return np.vstack([a[3:], a[:3]])
    if how == "sigfig":
        return np.where(np.arange(a.size).reshape(a.shape) % 2 == 0, _sig(a, 3), _sig(a, 2)) + 0.0
    return a


def _wrong(part):
    """An answer of the right form that is plainly wrong."""
    a = part.answer
    if part.kind == Kind.CHOICE:
        return np.array([[next(c.number for c in part.choices if c.number != a[0, 0])]], float)
    if part.kind == Kind.COUNT:
        return a + 1
    if a.size == 0:  # no solution: any column is wrong
        return np.full((a.shape[0], 1), 100.0)
    return a + 100.0 + np.abs(a)


def _answers(inst, pattern):
    """Part name -> the value answered: the key where the pattern says right, else a wrong one."""
    if pattern in PATTERNS:
        rights = PATTERNS[pattern](len(inst.parts))
        return {p.name: (p.answer if right else _wrong(p)) for p, right in zip(inst.parts, rights)}
    return {p.name: _policy_answer(p, pattern) for p in inst.parts}


def _expected(inst, answers, strict):
    result = grade_instance(inst, {k: typed(v) for k, v in answers.items()})
    if strict:  # the uneven world: each part exactly right or exactly wrong
        rights = [np.array_equal(answers[p.name], p.answer) for p in inst.parts]
        assert [result.grades[p.name].score for p in inst.parts] == [float(r) for r in rights], (inst.type, result.grades)
    return result.fraction


WORLDS = {"uneven": (UNEVEN, tuple(PATTERNS)), "policy": (POLICY, ("all", "transposed", "degrees", "swapped", "sigfig"))}


@pytest.fixture(scope="module", params=sorted(WORLDS))
def world(request, tmp_path_factory):
    spec, sids = WORLDS[request.param]
    base = tmp_path_factory.mktemp(request.param)
    instances = {sid: instances_for(spec, sid) for sid in sids}
    answers = {sid: [_answers(i, sid) for i in instances[sid]] for sid in sids}
    expected = {sid: [_expected(i, a, spec is UNEVEN) for i, a in zip(instances[sid], answers[sid])] for sid in sids}
    return {"name": request.param, "spec": spec, "sids": sids, "base": base, "instances": instances, "answers": answers,
            "expected": expected}


def test_the_uneven_spec_splits_points_unevenly():
    shares = {tuple(p.points for p in inst.parts) for inst in instances_for(UNEVEN, "first")}
    assert (0.4, 0.3) in shares and (0.3, 0.2, 0.2) in shares


def test_the_policy_world_earns_credit_and_is_graded_to_its_tolerances():
    """The patterns do what they say: credit for the named mistakes, each problem's own tolerance."""
    fractions = {sid: [_expected(i, _answers(i, sid), False) for i in instances_for(POLICY, sid)]
                 for sid in ("all", "transposed", "degrees", "swapped", "sigfig")}
    assert fractions["all"] == [1.0] * 5
    assert fractions["transposed"][0] == 0.5 and fractions["transposed"][3] == 0.5  # J_s and T_sb at half marks
    assert fractions["degrees"][2] == pytest.approx(0.25)  # both angle parts earn the problem's own 0.25
    assert fractions["swapped"][1] == pytest.approx(0.25) and fractions["swapped"][4] == pytest.approx(0.25)
    inst = instances_for(POLICY, "sigfig")
    assert [q.tolerance.words() for q in inst[0].parts] == ["to 3 significant figures"]
    assert [q.points for q in inst[1].parts] == [6.0, 4.0] and inst[3].parts[0].tolerance.words() == "within 2% or ±0.01"


def test_grade_answers(world, capsys):
    base = world["base"]
    for sid in world["sids"]:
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
    export_course(world["spec"], course)
    sys.path.insert(0, str(course / "serverFilesCourse"))
    try:
        spec_ = world["spec"]
        for p, k in zip(spec_.problems, range(len(spec_.problems))):
            qdir = course / "questions" / spec_.slug / p.id
            spec = importlib.util.spec_from_file_location(f"server_{k}", qdir / "server.py")
            server = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(server)
            html = (qdir / "question.html").read_text()
            for sid in world["sids"]:
                inst = world["instances"][sid][k]
                seed = student_seed(spec_.secret, spec_.slug, sid, p.id)  # the variant the student's notebook has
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
    paths = assign(world["spec"], list(world["sids"]), base / "hw", execute_solutions=False)
    key = json.loads((paths["key"] / "key.json").read_text())
    subs = base / "submissions"
    subs.mkdir()
    for sid in world["sids"]:
        nbformat.write(_answered(paths["students"] / f"{sid}.ipynb", world["answers"][sid]), subs / f"{sid}.ipynb")
    report = grade_notebooks(subs, paths["key"], base / "graded", jobs=1, progress=False)
    rows = {r.student: r for r in report["rows"]}
    for sid in world["sids"]:
        variables = key["students"][sid]["variables"]
        got = _per_problem({v: (p.points, p.max) for v, p in rows[sid].parts.items()}, variables)
        assert got == pytest.approx(world["expected"][sid], abs=1e-12), sid
    # Gradescope: the same workbook through run_autograder, one test per part
    paths["autograder"] = write_autograder(paths["key"], base / "autograder.zip", gradescope_config())
    sid = world["sids"][1]
    root = layout(base, paths, "gs", (subs / f"{sid}.ipynb").read_bytes(), [{"email": sid, "name": "F"}])
    proc, results = run(root)
    assert results is not None, proc.stdout + proc.stderr
    tests = {t["tags"][0]: (t["score"], t["max_score"]) for t in results["tests"]}
    got = _per_problem(tests, key["students"][sid]["variables"])
    assert got == pytest.approx(world["expected"][sid], abs=1e-12)
    if world["spec"] is POLICY:  # the feedback says what the course's credit gave
        assert any("as the course set" in t["output"] for t in results["tests"]), results["tests"]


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


def test_moodle(world, tmp_path):
    """Cloze marks each blank on its own, to the part's tolerance at that entry: the same fraction for parts answered
    wholly right or wholly wrong, each blank's margin the part's own rule (the policy's sigfig, decdig or relabs); the
    course's credit for a whole matrix mistake it cannot give, and says so. (A part half right earns half its blanks
    in Moodle and nothing elsewhere: the documented difference of per-blank marking.)"""
    spec = world["spec"]
    root = ET.fromstring(quiz_xml(spec, 1)[0])
    questions = iter(root.findall("question[@type='cloze']"))
    patterns = [p for p in world["sids"] if p in PATTERNS or p == "all"]
    compared = 0
    for k, p in enumerate(spec.problems):
        inst = quiz_instance(spec, k, 1)
        if any(q.kind.is_angles for q in inst.parts):
            continue  # IK answers are graded by forward kinematics: left out of the bank (the exporter says so)
        text = next(questions).find("questiontext/text").text
        for pattern in patterns:
            answers = _answers(inst, pattern)
            # a transform's bottom row [0, 0, 0, 1] is printed in Moodle, not asked
            entries = [float(x) for q in inst.parts for x in (answers[q.name][:3] if q.kind == Kind.TRANSFORM
                                                              else answers[q.name]).ravel()]
            assert _moodle_fraction(text, entries) == pytest.approx(_expected(inst, answers, False), abs=1e-12), (pattern, p.type)
            compared += 1
        margins = [float(b.split(":")[1]) for _, kind, b in _BLANK.findall(text) if kind == "NUMERICAL"]
        keys = [(q, x) for q in inst.parts if q.kind != Kind.CHOICE
                for x in (q.answer[:3] if q.kind == Kind.TRANSFORM else q.answer).ravel()]
        assert margins == pytest.approx([0.0 if q.kind == Kind.COUNT else float(q.tolerance.bound(x)) for q, x in keys],
                                        rel=1e-9, abs=1e-12)
    assert compared >= len(patterns) * (20 if spec is UNEVEN else 4)
    if spec is POLICY:
        report = write_moodle(spec, 1, tmp_path / "q.xml")
        said = {k: codes for k, _, codes in report.unexpressed}
        assert said[1] == ["degrees", "transposed", "twist-order-swapped"] and 3 not in said  # problem 3 is IK: left out
