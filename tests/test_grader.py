"""The grader: parsing, PrairieLearn comparisons, shapes, every mistake code, IK by FK, totals."""

import json
import math
import time

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade import problems, reference as ref
from kinegrade.grader import FormatError, entries_ok, grade, grade_instance, parse_matrix, prepare, summarize
from kinegrade.problems.model import MISTAKE_CODES, IKCheck, Mistake, Part, Tolerance


# --- parsing -------------------------------------------------------------------------

@pytest.mark.parametrize("text, expected, form", [
    ("[[0.1], [0.2]]", [[0.1], [0.2]], "python"),
    ("[0.1; 0.2]", [[0.1], [0.2]], "matlab"),
    ("[1 2; 3 4]", [[1, 2], [3, 4]], "matlab"),
    ("[1, 2; 3, 4]", [[1, 2], [3, 4]], "matlab"),
    ("[0.1, 0.2]", [[0.1, 0.2]], "matlab"),
    ("[1 -2]", [[1, -2]], "matlab"),
    ("[1 - 2]", [[-1]], "matlab"),
    ("[pi/2 sqrt(3)/2]", [[math.pi / 2, math.sqrt(3) / 2]], "matlab"),
    ("[[cos(0.5)], [deg(90)], [2^3], [atan2(1, 1)]]", [[math.cos(0.5)], [math.pi / 2], [8], [math.pi / 4]], "python"),
    ("array([[1., 2.], [3., 4.]])", [[1, 2], [3, 4]], "numpy"),
    ("np.array([[1, 2]], dtype=float)", [[1, 2]], "numpy"),
    ("1 2\n3 4", [[1, 2], [3, 4]], "rows"),
    ("  −0.5 ", [[-0.5]], "scalar"),
    ("[[1,2],[3,4]]", [[1, 2], [3, 4]], "python"),
    ('[[1, 2], [3, 4]]', [[1, 2], [3, 4]], "python"),
    ("[1; 2;]", [[1], [2]], "matlab"),
    ("[1, 2, 3]", [[1, 2, 3]], "matlab"),
])
def test_forms(text, expected, form):
    p = parse_matrix(text)
    assert p.form == form and np.allclose(p.value, expected) and p.value.ndim == 2


@pytest.mark.parametrize("text, needle", [
    ("", "empty"),
    ("[]", "empty"),
    ("[[1, 2], [3]]", "rows 1 and 2 have different numbers of entries"),
    ("[1 2; 3]", "rows 1 and 2"),
    ("[1, a]", "row 1, entry 2: unknown name 'a'"),
    ("[1, nan]", "unknown name 'nan'"),
    ("[[1e400]]", "not a finite real number"),
    ("[1j]", "complex"),
    ("[sqrt(-1)]", "not a real number"),
    ("[1/0]", "division by zero"),
    ("[1,,2]", "row 1, entry 2: empty entry"),
    ("[[[1]]]", "a list inside a row"),
    ("[[1], [2]]'", "text outside the brackets"),
    ("[1, 2", "not closed"),
    ("1, 2]", "no opening bracket"),
    ("[" * 50 + "1" + "]" * 50, "nested too deeply"),
    ("9**9**9", "too large"),
    ("x" * 30000, "too long"),
    ("__import__('os').system('echo hacked')", "only numbers and arithmetic"),
    ("[().__class__]", "only numbers and arithmetic"),
    ("[open('/etc/passwd')]", "unknown function 'open'"),
    ("[[1; 2]]", "semicolons cannot separate rows"),
])
def test_format_errors_say_where(text, needle):
    with pytest.raises(FormatError, match=needle.replace("(", r"\(").replace("[", r"\[")):
        parse_matrix(text)


def test_arrays_as_submissions():
    assert parse_matrix(np.eye(2)).value.shape == (2, 2)
    assert parse_matrix([1, 2, 3]).value.shape == (1, 3)
    assert parse_matrix(np.float64(2.5)).value.tolist() == [[2.5]]
    for bad, needle in ((np.array([np.nan]), "NaN"), (np.array([1j]), "complex"), (np.zeros((2, 2, 2)), "2-D"),
                        ([[1, 2], [3]], "ragged"), (np.array([]), "empty"), (np.array(["a"]), "expected numbers")):
        with pytest.raises(FormatError, match=needle):
            parse_matrix(bad)


@settings(max_examples=600, deadline=None)
@given(st.text(max_size=300))
def test_fuzz_text_never_crashes(text):
    t0 = time.perf_counter()
    try:
        assert parse_matrix(text).value.ndim == 2
    except FormatError:
        pass
    assert time.perf_counter() - t0 < 0.5


ENTRY = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), st.integers(-10**30, 10**30).map(str),
                  st.sampled_from(["pi", "sqrt(2)", "-", "1e999", "2**2000", "(", ")", "1/0", "e", "deg(45)", "x", "[", "]", ";", ","]))


@settings(max_examples=600, deadline=None)
@given(st.lists(st.lists(ENTRY, max_size=6), max_size=6), st.sampled_from(["python", "matlab"]), st.integers(0, 60))
def test_fuzz_structured_never_crashes(rows, style, depth):
    if style == "python":
        text = "[" + ", ".join("[" + ", ".join(r) + "]" for r in rows) + "]"
    else:
        text = "[" + "; ".join(" ".join(r) for r in rows) + "]"
    text = "[" * depth + text + "]" * depth
    try:
        value = parse_matrix(text).value
        assert np.isfinite(value).all() and np.abs(value).max() <= 1e12
    except FormatError:
        pass


# --- comparisons, as PrairieLearn documents them ---------------------------------------

def test_relabs():
    assert entries_ok([[1.0099]], [[1.0]]).all() and not entries_ok([[1.0101]], [[1.0]]).all()
    assert entries_ok([[1e-8]], [[0.0]]).all() and not entries_ok([[2e-8]], [[0.0]]).all()  # default atol
    assert entries_ok([[-2.01]], [[-2.0]]).all()  # relative to |key|
    assert entries_ok([[0.003]], [[0.0]], atol=5e-3).all()


def test_sigfig_and_decdig_bounds_are_strict_at_0_51():
    assert entries_ok([[3.14]], [[3.14159]], "sigfig", digits=3).all()
    assert not entries_ok([[3.15]], [[3.14159]], "sigfig", digits=3).all()
    # key 2.0, 2 digits: n = 1, bound 0.051 (strict)
    assert entries_ok([[2.0509]], [[2.0]], "sigfig", digits=2).all()
    assert not entries_ok([[2.0511]], [[2.0]], "sigfig", digits=2).all()
    assert entries_ok([[-0.0123]], [[-0.01234]], "sigfig", digits=3).all()  # negatives, small magnitudes
    assert entries_ok([[0.04]], [[0.0]], "sigfig", digits=2).all() and not entries_ok([[0.06]], [[0.0]], "sigfig", digits=2).all()
    assert entries_ok([[1.2345]], [[1.23]], "decdig", digits=2).all()  # |diff| 0.0045 < 0.0051
    assert not entries_ok([[1.236]], [[1.23]], "decdig", digits=2).all()


@settings(max_examples=300, deadline=None)
@given(mode=st.sampled_from(["relabs", "sigfig", "decdig"]), key=st.floats(-1e4, 1e4), offset=st.floats(-2, 2),
       digits=st.integers(1, 5), rtol=st.floats(0, 0.1), atol=st.floats(0, 0.1))
def test_a_tolerance_accepts_exactly_what_its_bound_allows(mode, key, offset, digits, rtol, atol):
    """The margin an LMS blank is given (bound) is the margin the grader applies (accepts): one rule, two askers."""
    t = Tolerance(mode, rtol, atol, digits)
    bound = float(t.bound([[key]])[0, 0])
    sub = key + offset * bound
    within = abs(sub - key) <= bound if mode == "relabs" else abs(sub - key) < bound
    assert bool(t.accepts([[sub]], [[key]])[0, 0]) == within
    assert bool(t.accepts([[sub]], [[key]])[0, 0]) == bool(entries_ok([[sub]], [[key]], mode, rtol, atol, digits)[0, 0])


def test_a_tolerance_states_itself():
    relabs, sigfig, decdig = Tolerance("relabs", 1e-2, 5e-3), Tolerance("sigfig", digits=3), Tolerance("decdig", digits=2)
    assert [t.words() for t in (relabs, sigfig, decdig)] == ["within 1% or ±0.005", "to 3 significant figures",
                                                             "to 2 decimal places"]
    assert Tolerance.from_dict(sigfig.to_dict()) == sigfig and sigfig.to_dict()["mode"] == "sigfig"
    with pytest.raises(ValueError, match="mode: expected 'relabs', 'sigfig' or 'decdig'; got 'abs'"):
        Tolerance("abs")


# --- shapes ----------------------------------------------------------------------------

COL = Part("v", "?", "vector", [[1.0], [2.0], [3.0]], Tolerance("relabs", 1e-2, 1e-3))


def test_row_typed_for_a_column_per_policy():
    from dataclasses import replace

    g = grade(COL, "[1, 2, 3]")
    assert g.score == 1 and g.diagnosis == "row-vector" and "column" in g.feedback
    assert grade(replace(COL, shape_policy="accept"), "[1 2 3]").diagnosis is None
    g = grade(replace(COL, shape_policy="reject"), "[1, 2, 3]")
    assert g.score == 0 and g.diagnosis == "row-vector"
    assert grade(COL, "[1; 2; 3]").diagnosis is None


def test_transform_without_bottom_row():
    T = np.array([[0.0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])
    p = Part("T", "?", "transform", T, Tolerance("relabs", 1e-2, 5e-3))
    g = grade(p, json.dumps(T[:3].tolist()))
    assert g.score == 1 and "bottom row" in g.feedback
    g = grade(p, "[1 2; 3 4]")
    assert g.score == 0 and "Expected a 4×4 matrix" in g.feedback


# --- every mistake code, produced by its mistake and absent for the right answer ---------

def _inst(type_id, seed=3, **opts):
    return problems.generate(type_id, seed, **opts)


def _sub(a):
    return json.dumps(np.asarray(a).tolist())


def _named(part, code):
    return next(m.answer for m in part.mistakes if m.code == code)


def _cases():
    js = _inst("jacobian-space", 3, joints="RRPRRR").part("J_s")
    fk = _inst("poe-fk", 3).part("T_sb")
    dh = _inst("dh-fk", 3).part("T_0n")
    tw = _inst("adjoint-twist", 3).part("V_s")
    ik = _inst("ik-numerical", 3).part("theta")
    axes = _inst("manipulability", 3).part("axes")
    wrench = _inst("wrench-transform", 3).part("F_a")
    return {
        "order-reversed": (axes, axes.answer[::-1]),
        "wrench-as-twist": (wrench, _named(wrench, "wrench-as-twist")),
        "twist-order-swapped": (tw, np.vstack([tw.answer[3:], tw.answer[:3]])),
        "space-body-swapped": (js, _named(js, "space-body-swapped")),
        "transposed": (js, js.answer.T),
        "inverse": (fk, np.linalg.inv(fk.answer)),
        "degrees": (ik, np.degrees(ik.answer)),
        "sign-flipped": (tw, -tw.answer),
        "product-order": (fk, _named(fk, "product-order")),
        "missing-home": (fk, _named(fk, "missing-home")),
        "dh-convention-swapped": (dh, _named(dh, "dh-convention-swapped")),
        "geometric-vs-space-jacobian": (js, _named(js, "geometric-vs-space-jacobian")),
    }


CASES = _cases()


@pytest.mark.parametrize("code", sorted(CASES))
def test_named_mistake_is_diagnosed_and_right_answer_is_not(code):
    part, wrong = CASES[code]
    g = grade(part, _sub(wrong))
    assert g.diagnosis == code and g.score == 0 and g.feedback
    right = grade(part, _sub(part.answer))
    assert right.score == 1 and right.diagnosis is None


def test_row_vector_code():
    part = _inst("adjoint-twist", 3).part("V_s")
    assert grade(part, _sub(part.answer.T)).diagnosis == "row-vector"
    assert grade(part, _sub(part.answer)).diagnosis is None


def test_wrong_columns_names_the_columns_and_partial_credit():
    from dataclasses import replace

    part = _inst("jacobian-space", 4, joints="RRPR").part("J_s")
    bad = part.answer.copy()
    bad[:, 2] += 0.5
    g = grade(part, _sub(bad))
    assert g.diagnosis == "wrong-columns" and "Column 3" in g.feedback and g.details["wrong_columns"] == [2]
    assert g.score == 0
    assert grade(replace(part, partial="column"), _sub(bad)).score == pytest.approx(0.75)
    assert grade(replace(part, partial="entry"), _sub(bad)).score == pytest.approx(1 - np.mean(np.abs(bad - part.answer) > 0.1))
    assert grade(part, _sub(part.answer)).diagnosis is None


def test_insufficient_precision():
    part = Part("T", "?", "matrix", [[0.123456, 2.34567]], Tolerance("relabs", 1e-3, 1e-6))
    g = grade(part, "[0.12 2.35]")
    assert g.diagnosis == "insufficient-precision" and g.score == 0
    assert grade(part, "[0.1235 2.3457]").diagnosis is None


def _planar_ik_part(theta):
    S = np.array([[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]], float)
    M = np.eye(4)
    M[0, 3] = 2
    T = ref.fk_space(S, M, theta)
    check = IKCheck(S, M, T, (True, True), position_only=True)
    return Part("theta", "?", "joint-angles", np.reshape(theta, (-1, 1)), Tolerance("relabs", 1e-2, 1e-2), check=check)


def test_ik_by_forward_kinematics_other_branch_and_wrapping():
    theta = np.array([0.3, 0.9])
    part = _planar_ik_part(theta)
    other = ref.ik_planar_2r(1, 1, *ref.fk_space(part.check.S, part.check.M, theta)[:2, 3])
    elbow = next(s for s in other if abs(s[1] - 0.9) > 0.1)
    g = grade(part, _sub(elbow.reshape(-1, 1)))
    assert g.score == 1 and g.diagnosis == "other-ik-branch"
    g = grade(part, _sub((theta + [2 * np.pi, -2 * np.pi]).reshape(-1, 1)))
    assert g.score == 1 and g.diagnosis == "angle-wrapped"
    assert grade(part, _sub(np.degrees(theta).reshape(-1, 1))).diagnosis == "degrees"
    assert grade(part, "[0.3; 0.9]").diagnosis is None and grade(part, "[0.3; 0.9]").score == 1
    assert grade(part, "[0.5; 0.9]").score == 0


def test_ik_numerical_part_accepts_any_joint_vector_reaching_the_target():
    inst = _inst("ik-numerical", 5)
    part = inst.part("theta")
    wrapped = part.answer + 2 * np.pi * np.array(part.check.revolute, float).reshape(-1, 1)
    assert grade(part, _sub(wrapped)).score == 1


def test_all_solutions_match_as_sets_with_partial_credit():
    part = _inst("ik-spherical-wrist", 2).part("solutions")
    sols = part.answer
    assert grade(part, _sub(sols[:, ::-1])).score == 1  # any order
    g = grade(part, _sub(sols[:, :5]))
    assert g.score == pytest.approx(5 / 8) and "5 of the 8" in g.feedback
    dup = np.hstack([sols[:, :4], sols[:, :1]])
    assert grade(part, _sub(dup)).details["duplicate_columns"] == [4]
    junk = np.hstack([sols[:, :6], np.zeros((6, 1))])
    g = grade(part, _sub(junk))
    assert g.score == pytest.approx(5 / 8) and g.details["wrong_columns"] == [6]


def test_choice_parts_accept_the_number_printed_beside_the_choice():
    part = _inst("singularities", 1).part("why")
    numbers = [c.number for c in part.choices]
    assert numbers == [1, 2, 3]
    right = int(part.answer[0, 0])
    assert grade(part, str(right)).score == 1
    assert grade(part, str(next(n for n in numbers if n != right))).score == 0
    assert grade(part, "0").format_error is not None and "1, 2, 3" in grade(part, "0").feedback
    assert grade(part, "7").format_error is not None
    yes_no = _inst("singularities", 1).part("singular")
    assert [c.number for c in yes_no.choices] == [1, 2] and grade(yes_no, str(int(yes_no.answer[0, 0]))).score == 1  # from 1, every list


def test_configurable_credit_per_mistake():
    part, wrong = CASES["space-body-swapped"]
    assert grade(part, _sub(wrong), credit={"space-body-swapped": 0.25}).score == 0.25
    p = Part("J", "?", "jacobian", part.answer, part.tolerance, (Mistake("space-body-swapped", wrong, credit=0.5),))
    assert grade(p, _sub(wrong)).score == 0.5


def test_diagnoses_a_course_meets():
    """Found tried as students would type them (issue 28): each built mistake has its name."""
    # a wrench mapped with [Ad_Tab] as a twist is, instead of [Ad_Tba]^T
    inst = _inst("wrench-transform", 5)
    T_ab = np.linalg.inv(np.array(inst.given["T_ba"]))
    from kinegrade import reference as ref

    g = grade(inst.part("F_a"), _sub(ref.adjoint(T_ab) @ np.array(inst.given["F_b"])))
    assert g.diagnosis == "wrench-as-twist" and g.score == 0
    # manipulability semi-axes given shortest first
    axes = _inst("manipulability", 7).part("axes")
    assert grade(axes, _sub(axes.answer[::-1])).diagnosis == "order-reversed"
    # a Newton–Raphson first iterate off by 2π in one joint: the same angles
    inst = next(i for i in (_inst("ik-numerical", s) for s in range(20)) if any(i.part("theta1").periodic))
    th1 = inst.part("theta1")
    wrapped = th1.answer.copy()
    wrapped[th1.periodic.index(True), 0] += 2 * np.pi
    g = grade(th1, _sub(wrapped))
    assert g.diagnosis == "angle-wrapped" and g.score == 1
    assert grade(th1, _sub(wrapped), credit={"angle-wrapped": 0.5}).score == 0.5
    # a torque's sign: the force's direction, not "the axis or the rotation"
    tau = _inst("static-torques", 2).part("tau")
    g = grade(tau, _sub(-tau.answer))
    assert g.diagnosis == "sign-flipped" and "force" in g.feedback and "rotation" not in g.feedback
    # MATLAB students type columns with a transpose
    tw = _inst("adjoint-twist", 3).part("V_s")
    assert grade(tw, "[" + " ".join(f"{x:.6f}" for x in tw.answer.ravel()) + "]'").score == 1


def test_an_all_zero_answer_is_not_insufficient_precision():
    """The key rounded to whole numbers when every entry is below 0.5 is all zeros: no digit of it is right."""
    p = Part("v", "?", "vector", [[0.21], [-0.34], [0.12]], Tolerance("relabs", 1e-2, 5e-3))
    g = grade(p, "[0; 0; 0]")
    assert g.diagnosis is None and "more digits" not in g.feedback and g.score == 0
    assert grade(p, "[0.2; -0.3; 0.1]").diagnosis == "insufficient-precision"  # a digit of each is right: more digits


def test_the_course_sets_what_a_diagnosis_earns_and_the_feedback_says_so():
    js = _inst("jacobian-space", 3, joints="RRPRRR").part("J_s")
    from dataclasses import replace

    policy = replace(js, credit={"transposed": 0.5, "sign-flipped": 0.25})
    g = grade(policy, _sub(js.answer.T))
    assert g.score == 0.5 and g.diagnosis == "transposed"
    assert "transposed: 50% of the part's points, as the course set." in g.feedback
    assert grade(policy, _sub(-js.answer)).score == 0.25
    assert grade(policy, _sub(js.answer.T), credit={"transposed": 0.0}).score == 0  # the call's credit comes last
    assert grade(js, _sub(js.answer.T)).score == 0 and "course" not in grade(js, _sub(js.answer.T)).feedback
    tw = replace(_inst("adjoint-twist", 3).part("V_s"), credit={"row-vector": 0.5})
    g = grade(tw, _sub(tw.answer.T))
    assert g.score == 0.5 and g.diagnosis == "row-vector"
    with pytest.raises(ValueError, match=r"credit.transposd: not a diagnosis the grader gives"):
        replace(js, credit={"transposd": 0.5})
    with pytest.raises(ValueError, match=r"credit.transposed: expected a share of the part's points from 0 to 1; got 2"):
        replace(js, credit={"transposed": 2})


def test_every_code_has_a_test():
    tested = set(CASES) | {"row-vector", "wrong-columns", "insufficient-precision", "other-ik-branch", "angle-wrapped",
                           "first-iterate"}  # the last one in test_grader_accuracy.py
    assert tested == set(MISTAKE_CODES)


def test_right_answers_score_1_on_every_type():
    for t in problems.types():
        for seed in range(20):
            inst = problems.generate(t, seed)
            subs = {p.name: _sub(p.answer) for p in inst.parts}
            result = grade_instance(inst, subs)
            assert result.total == pytest.approx(result.max_total), (t, seed, {k: g.feedback for k, g in result.grades.items()})
            assert all(g.diagnosis in (None,) for g in result.grades.values()), (t, seed)


def test_grade_instance_totals_missing_and_format_errors():
    inst = problems.generate("twist-from-rates", 2)
    V_s = inst.part("V_s").answer
    r = grade_instance(inst, {"V_s": _sub(V_s), "V_b": "[1, 2"})
    assert r.points["V_s"] == inst.part("V_s").points and r.grades["V_b"].format_error and r.points["V_b"] == 0
    r = grade_instance(problems.Instance.from_dict(inst.to_dict()), {"V_s": _sub(V_s)})
    assert r.grades["V_b"].details["missing"] and "No answer" in r.grades["V_b"].feedback
    assert json.loads(json.dumps(r.to_dict()))["total"] == r.total


def test_summarize_counts_diagnoses():
    inst = problems.generate("jacobian-space", 6, joints="RRP")
    part = inst.part("J_s")
    J_b = _named(part, "space-body-swapped")
    results = [grade_instance(inst, {"J_s": _sub(a)}) for a in [part.answer, J_b, J_b, "[[1"]]
    s = summarize(results)["J_s"]
    assert s["n"] == 4 and s["mean"] == 0.25 and s["diagnoses"] == {"space-body-swapped": 2}
    assert s["diagnosis_share"]["space-body-swapped"] == 0.5 and s["format_errors"] == 1 and sum(s["histogram"]) == 4


def test_prepared_keys_give_the_same_grades():
    part = CASES["transposed"][0]
    key = prepare(Part.from_dict(part.to_dict()))
    for sub in (_sub(part.answer), _sub(part.answer.T), "[1, 2"):
        assert grade(key, sub) == grade(part, sub)


def test_grade_answers_command(capsys, tmp_path):
    from kinegrade.cli import main

    insts = [problems.generate("poe-fk", 2), problems.generate("twist-from-rates", 2)]
    (tmp_path / "key.json").write_text(json.dumps([i.to_dict() for i in insts]))
    T = insts[0].part("T_sb").answer
    answers = [{"T_sb": _sub(np.linalg.inv(T))}, {"V_s": _sub(insts[1].part("V_s").answer), "V_b": "[1, 2"}]
    (tmp_path / "answers.json").write_text(json.dumps(answers))
    code = main(["grade-answers", str(tmp_path / "key.json"), str(tmp_path / "answers.json"), "--csv", str(tmp_path / "out.csv")])
    out = capsys.readouterr().out
    assert code == 0 and "inverse" in out and "Could not read" in out
    rows = (tmp_path / "out.csv").read_text().splitlines()
    assert rows[0].startswith("instance,type,seed,part,score") and len(rows) == 4
    (tmp_path / "bad.json").write_text(json.dumps({"nope": "1"}))
    assert main(["grade-answers", str(tmp_path / "key.json"), str(tmp_path / "bad.json")]) == 2
    assert "one object of part name" in capsys.readouterr().err


@pytest.mark.parametrize("type_id", ["ik-planar-2r", "ik-planar-3r", "ik-spherical-wrist"])
def test_an_empty_solution_set_is_answered_with_none_and_graded_as_a_set(type_id):
    """Issue 27: the set is asked in every variant; "none" (or [], or a 2×0 array) is right exactly when there is none."""
    empty = problems.generate(type_id, 2, case="none").part("solutions")
    full = problems.generate(type_id, 2, case="two" if type_id != "ik-spherical-wrist" else "reachable").part("solutions")
    n = empty.answer.shape[0]
    for said in ("none", "None.", "[]", " [ ] ", "no solutions", json.dumps(np.zeros((n, 0)).tolist()), np.zeros((n, 0)), []):
        assert grade(empty, said).score == 1.0, said
        g = grade(full, said)
        assert g.score == 0.0 and g.format_error is None and "you gave none" in g.feedback
    g = grade(empty, _sub(np.ones((n, 1))))
    assert g.score == 0.0 and g.feedback.startswith("There is no solution")
    assert grade(empty, "").format_error and grade(empty, "nothing").format_error  # not an answer: a format error
    assert grade(full, _sub(full.answer)).score == 1.0
