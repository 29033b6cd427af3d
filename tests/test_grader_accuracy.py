"""The grader accepts every right answer as students type it, names every classic wrong one, never crashes.

Right answers: the key of every part of every type, over many seeds and option sets, typed to
3 and 4 significant figures and to 2 decimals, as PrairieLearn lists, MATLAB rows on separate
lines and numpy's printed form. Wrong answers: built independently (tests/mistake_builders.py);
none may score 1, and each gets its diagnosis. Hostile text: no exception, well under 0.1 s.
"""

import json
import time

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade import problems
from kinegrade.grader import grade
from mistake_builders import all_mistakes, significant

SEEDS = range(12)
OPTION_SETS = {
    "ik-planar-2r": [{"case": "two"}, {"case": "one"}],
    "ik-spherical-wrist": [{"robot": "puma-560"}, {"robot": "random"}],
    "ik-numerical": [{}, {"robot": "general", "n": 4}, {"frame": "space"}],
    "poe-fk": [{}, {"robot": "general"}, {"form": "body"}],
    "jacobian-space": [{}, {"robot": "general", "n": 6}],
    "dh-fk": [{}, {"robot": "puma-560"}, {"hand": False}],
    "matrix-log": [{}, {"case": "near-pi"}, {"hand": False}],
}


def _instances(type_id):
    for options in OPTION_SETS.get(type_id, [{}]):
        for seed in SEEDS:
            yield problems.generate(type_id, seed, **options)


def _matlab(a):
    return "[" + "\n ".join(" ".join(repr(float(x)) for x in row) for row in a) + "]"


def _numpy_printed(a):
    return str(np.asarray(a))


def _typed(a):
    return json.dumps(np.asarray(a).tolist())


@pytest.mark.parametrize("type_id", problems.types())
def test_the_key_as_students_round_and_type_it_scores_1(type_id):
    for inst in _instances(type_id):
        for p in inst.parts:
            a = p.answer
            forms = {"exact": a, "3 s.f.": significant(a, 3), "4 s.f.": significant(a, 4)}
            if p.tolerance.mode == "relabs" and p.tolerance.atol >= 5e-3 and not p.kind.is_number:
                forms["2 decimals"] = np.round(a, 2)
            for label, value in forms.items():
                for writer in (_typed, _matlab, _numpy_printed):
                    g = grade(p, writer(value))
                    assert g.score == 1, (inst.type, inst.seed, inst.options, p.name, label, writer.__name__, g.feedback)


@pytest.mark.parametrize("type_id", problems.types())
def test_classic_mistakes_never_pass_and_are_named(type_id):
    for inst in _instances(type_id):
        mistakes = all_mistakes(inst)
        for name, code, wrong in mistakes:
            part = inst.part(name)
            if _equivalent(part, wrong):
                continue  # this variant's mistake equals the key (a symmetric matrix, zero angles): not a mistake here
            if code == "row-vector":
                continue  # a row typed for a column is read as the column (with a note), checked below
            alike = [c for n, c, w in mistakes if n == name and c != code and w.shape == wrong.shape
                     and np.allclose(w, wrong, atol=1e-6)]
            g = grade(part, _typed(wrong))
            assert g.score < 1, (inst.type, inst.seed, name, code, "scored full marks")
            if not alike:
                assert g.diagnosis == code, (inst.type, inst.seed, inst.options, name, code, g.diagnosis, g.feedback)


def _equivalent(part, wrong):
    """The 'mistake' is the key itself here (angles compared modulo 2π, a set as a set)."""
    a = part.answer
    if wrong.shape != a.shape:
        return False
    if part.kind.is_angles:
        d = (wrong - a + np.pi) % (2 * np.pi) - np.pi
        if part.kind.value == "joint-angle-set":
            return all(any(np.abs((wrong[:, c] - a[:, k] + np.pi) % (2 * np.pi) - np.pi).max() < 1e-2 for k in range(a.shape[1]))
                       for c in range(a.shape[1]))
        return bool(np.abs(d).max() < 1e-2)
    return bool(part.tolerance.accepts(wrong, a).all())


def test_rows_for_columns_and_solution_sets_typed_as_rows_are_read_with_a_note():
    inst = problems.generate("ik-planar-3r", 2)
    sols = inst.part("solutions")
    g = grade(sols, _typed(sols.answer.T))
    assert g.score == 1 and g.diagnosis == "row-vector" and "rows" in g.feedback
    g = grade(sols, _typed(np.degrees(sols.answer)))
    assert g.score == 0 and g.diagnosis == "degrees"
    two = problems.generate("ik-planar-2r", 2, case="two").part("solutions")  # square: 2 joints, 2 solutions
    g = grade(two, _typed(two.answer.T))
    assert g.score == 1 and g.diagnosis == "row-vector"
    v = problems.generate("adjoint-twist", 2).part("V_s")
    g = grade(v, _typed(v.answer.T))
    assert g.score == 1 and g.diagnosis == "row-vector"


def test_a_jacobian_typed_transposed_is_named_not_a_shape_error():
    part = problems.generate("jacobian-space", 4, joints="RRP").part("J_s")  # 6×3
    g = grade(part, _typed(part.answer.T))
    assert g.diagnosis == "transposed" and g.score == 0
    tm = problems.generate("twist-matrix", 4).part("V_mat")
    assert grade(tm, _typed(tm.answer.T)).diagnosis == "transposed"


def test_insufficient_precision_means_the_key_rounded_and_nothing_else():
    part = problems.generate("jacobian-space", 5, robot="general").part("J_s")
    near_miss = part.answer * 1.05  # 5 % off everywhere: wrong, not "rounded"
    assert grade(part, _typed(near_miss)).diagnosis != "insufficient-precision"
    assert grade(part, _typed(significant(part.answer, 1))).diagnosis == "insufficient-precision"


def test_small_entries_are_held_to_the_floor_whatever_the_largest_entry():
    for seed in range(20):
        part = problems.generate("poe-fk", seed).part("T_sb")
        big = np.abs(part.answer).max()
        wrong = part.answer.copy()
        wrong[0, 0] += 0.05  # a rotation entry 0.05 off, next to position entries up to `big`
        assert grade(part, _typed(wrong)).score == 0, (seed, big)


def test_first_iterate_is_named_when_far_from_the_converged_angles():
    found = 0
    for seed in range(40):
        inst = problems.generate("ik-numerical", seed)
        codes = [m.code for m in inst.part("theta").mistakes]
        if "first-iterate" in codes:
            theta1 = inst.part("theta1").answer
            g = grade(inst.part("theta"), _typed(theta1))
            assert g.score == 0 and g.diagnosis == "first-iterate"
            found += 1
    assert found >= 5


HOSTILE = st.one_of(
    st.text(max_size=400),
    st.integers(-10**400, 10**400).map(str),
    st.integers(-10**400, 10**400).map(lambda n: f"[{n}, 1]"),
    st.integers(0, 10**400).map(lambda n: f"[[{n}], [2**{n % 5000}]]"),
    st.integers(1, 20000).map(lambda n: "1" * n + "x"),
    st.integers(1, 20000).map(lambda n: "[" + "9" * n + "]"),
    st.integers(1, 3000).map(lambda n: "(" * n + "1" + ")" * n),
    st.integers(1, 5000).map(lambda n: "[" + "1+" * n + "1]"),
    st.just("[" + "1 " * 10000 + "]"),
)


@settings(max_examples=300, deadline=None)
@given(HOSTILE)
def test_hostile_input_is_a_clean_format_error_or_a_grade_and_never_hangs(text):
    part = problems.generate("jacobian-space", 1).part("J_s")
    t0 = time.perf_counter()
    g = grade(part, text)
    # Not a speed test (bench_grader measures speed): a backtracking or quadratic parse of these
    # 20,000-character inputs would take many seconds; a linear one takes milliseconds.
    assert time.perf_counter() - t0 < 2.0
    assert 0.0 <= g.score <= 1.0 and isinstance(g.feedback, str)
