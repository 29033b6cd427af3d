"""Problem generators: catalogue, reproducibility, robots, well-posedness rules, options."""

import json

import numpy as np
import pytest

from kinegrade import problems, reference as ref
from kinegrade.problems import robots
from kinegrade.problems.model import Kind, Mistake, Part
from kinegrade.problems.registry import Draft, IllPosed, check_draft
from kinegrade.problems.text import num as latex_number

CATALOGUE = """screw-axis twist-matrix screw-motion matrix-log adjoint-twist wrench-transform poe-home poe-screws
poe-fk jacobian-space jacobian-body twist-from-rates dh-link-transform dh-fk dh-jacobian dh-to-poe joint-rates
max-tip-speed singularities manipulability static-torques velocity-propagation ik-numerical ik-planar-2r
ik-planar-3r ik-spherical-wrist workspace-planar""".split()


def test_the_whole_catalogue_is_registered_in_order():
    assert problems.types() == CATALOGUE


@pytest.mark.parametrize("type_id", CATALOGUE)
def test_same_seed_same_bytes_and_seeds_differ(type_id):
    a, b = problems.generate(type_id, 11), problems.generate(type_id, 11)
    assert a.to_json() == b.to_json()
    texts = {problems.generate(type_id, s).to_json() for s in range(12)}
    assert len(texts) >= 6, "variants should vary with the seed"
    assert a.statement and a.steps and a.title and a.topic
    for p in a.parts:
        assert p.prompt and p.tolerance.atol > 0 or p.kind == Kind.CHOICE


def test_instance_json_is_plain():
    inst = problems.generate("jacobian-space", 3, joints="RRPR")
    d = json.loads(inst.to_json())
    assert d["given"]["joints"] == "RRPR" and len(d["given"]["theta"]) == 4
    assert isinstance(d["parts"][0]["answer"][0][0], float)
    assert {"S", "M", "joints", "theta"} <= set(d["given"]) and "J_s" not in d["given"]
    assert d["figure"]["robot"]["joints"][0]["type"] in ("R", "P")
    dh = json.loads(problems.generate("dh-fk", 3).to_json())["given"]
    assert {"joints", "dh", "convention", "q"} <= set(dh)
    assert problems.Instance.from_dict(d).to_json() == inst.to_json()


def test_hand_robots_are_hand_solvable():
    rng = np.random.default_rng(0)
    for _ in range(200):
        rb = robots.hand_robot(rng, "RRPR")
        assert rb.joint_types == "RRPR"
        S = rb.screws_space()
        assert set(np.abs(S[:3]).ravel()) <= {0.0, 1.0}
        assert all(float(x).is_integer() for j in rb.joints for x in j.point)
        assert set(np.abs(rb.M[:3, :3]).ravel()) <= {0.0, 1.0} and np.allclose(rb.M[:3, 3] % 1, 0)
        assert robots.Robot.from_dict(json.loads(json.dumps(rb.to_dict()))).to_dict() == rb.to_dict()


def test_general_robots_are_exact_as_displayed():
    rng = np.random.default_rng(1)
    for _ in range(200):
        rb = robots.general_robot(rng, n=6)
        values = [x for j in rb.joints for x in (*j.axis, *j.point)] + rb.M.ravel().tolist()
        for x in values:  # the 4-decimal display is the number itself
            assert float(latex_number(x)) == pytest.approx(x, abs=1e-12)
        for j in rb.joints:
            assert abs(np.linalg.norm(j.axis) - 1) < 1e-12
        R = rb.M[:3, :3]
        assert np.abs(R.T @ R - np.eye(3)).max() < 1e-12 and np.linalg.det(R) > 0


def test_random_dh_tables():
    rng = np.random.default_rng(2)
    for conv in ("standard", "modified"):
        for _ in range(100):
            rb = robots.random_dh_robot(rng, "RRP", convention=conv)
            assert set(np.round(np.degrees(rb.dh[:, 1]))) <= {0.0, 90.0, -90.0}
            q = robots.nice_theta(rng, rb)
            assert np.abs(rb.fk(q) - ref.fk_dh(ref.DHChain(rb.dh, "RRP", conv), q)).max() < 1e-12


def test_named_robots():
    for name in robots.NAMED:
        rb = robots.named_robot(name)
        q = np.linspace(-0.5, 0.7, rb.n)
        if rb.chain is not None:
            assert np.abs(rb.fk(q) - ref.fk_dh(rb.chain, q)).max() < 1e-12
        assert "seed" not in rb.name and "random" not in rb.name
    rrp = robots.named_robot("lecture-rrp")
    assert robots.named_robot("seed-rrp").to_dict() == rrp.to_dict()  # the old name still works
    assert np.abs(rrp.fk([0.25, 0.5, 0.75])[2, 3] + 6.75) < 1e-12
    with pytest.raises(ValueError, match="unknown named robot"):
        robots.named_robot("r2d2")


def test_nice_poses():
    rng = np.random.default_rng(3)
    rb = robots.lecture_prpr()
    for _ in range(100):
        q = robots.nice_theta(rng, rb)
        assert np.allclose((q / 0.25) % 1, 0) and np.abs(q).max() > 0


def _part(name, answer, mistakes=()):
    from kinegrade.problems.model import part

    return part(name, "?", Kind.MATRIX, answer, mistakes)


def test_well_posedness_rules():
    A = np.array([[1.0, 2], [3, 4]])
    check_draft(Draft({}, "", [_part("a", A)]))
    for bad in (
        [_part("a", np.zeros((2, 2)))],
        [_part("a", np.eye(3))],
        [_part("a", A), _part("b", A + 1e-6)],
        [_part("a", A), _part("b", A.T)],
        [_part("a", A, [Mistake("transposed", A + 1e-9)])],
        [_part("a", np.array([[np.nan, 1.0]]))],
    ):
        with pytest.raises(IllPosed):
            check_draft(Draft({}, "", bad))
    from kinegrade.problems.model import part

    T = np.array([[0.0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])
    for bad in ([part("a", "?", "transform", T), part("b", "?", "transform", np.linalg.inv(T))],):
        with pytest.raises(IllPosed):
            check_draft(Draft({}, "", bad))
    # given data must not hold an answer, nor its transpose
    for given in ({"A": A}, {"A_T": A.T}, {"robot": {"M": A}}, {"flat": A.ravel().tolist()}):
        with pytest.raises(IllPosed, match="given"):
            check_draft(Draft(given, "", [_part("a", A)]))
    check_draft(Draft({"other": A + 1, "name": "RRP"}, "", [_part("a", A)]))


def test_fixed_data_drops_an_indistinguishable_mistake_instead_of_failing():
    # The lecture RRP's M is its own inverse and has a symmetric R: neither mistake can be told apart.
    assert problems.generate("poe-home", 0, robot="lecture-rrp").part("M").mistakes == ()
    # PRPR's R is symmetric but M⁻¹ ≠ M: only "transposed" goes.
    codes = [m.code for m in problems.generate("poe-home", 0, robot="lecture-prpr").part("M").mistakes]
    assert "transposed" not in codes and "inverse" in codes
    random_inst = problems.generate("poe-home", 0)
    assert "transposed" in [m.code for m in random_inst.part("M").mistakes]


def test_mistakes_are_the_named_wrong_answers():
    inst = problems.generate("jacobian-space", 5, joints="RRRPRR")  # square, so "transposed" applies
    p = inst.part("J_s")
    by = {m.code: m.answer for m in p.mistakes}
    S = np.array(inst.given["S"])
    M = np.array(inst.given["M"])
    th = np.array(inst.given["theta"])
    assert np.allclose(by["space-body-swapped"], ref.jacobian_body(ref.body_screws_from_space(S, M), th))
    assert np.allclose(by["twist-order-swapped"], np.vstack([p.answer[3:], p.answer[:3]]))
    assert np.allclose(by["transposed"], p.answer.T)
    fk = problems.generate("poe-fk", 5)
    codes = {m.code for m in fk.part("T_sb").mistakes}
    assert {"product-order", "missing-home", "inverse"} <= codes


def test_ik_parts_carry_an_fk_check():
    inst = problems.generate("ik-numerical", 4)
    chk = inst.part("theta").check
    assert chk.to_dict()["type"] == "ik-fk"
    T = ref.fk_space(chk.S, chk.M, inst.part("theta").answer)
    assert np.abs(T - chk.T_target).max() < 1e-3
    sw = problems.generate("ik-spherical-wrist", 4)
    assert sw.part("solutions").answer.shape == (6, 8) and sw.part("count").answer[0, 0] == 8


def test_cases_of_planar_ik():
    counts = {case: problems.generate("ik-planar-2r", 3, case=case).part("count").answer[0, 0] for case in ("two", "one", "none")}
    assert counts == {"two": 2, "one": 1, "none": 0}
    none = problems.generate("ik-planar-2r", 3, case="none")
    assert [p.name for p in none.parts] == ["count", "solutions"] and none.part("solutions").answer.shape == (2, 0)


def test_one_layout_whatever_the_count_and_the_count_differs_across_a_class():
    """Issue 27: a case fixed per type made part (a) free points; now the layout is fixed and the count is not."""
    for type_id in ("ik-planar-2r", "ik-planar-3r", "ik-spherical-wrist"):
        insts = [problems.generate(type_id, seed) for seed in range(40)]
        layouts = {tuple((p.name, p.answer.shape[0], p.points) for p in i.parts) for i in insts}
        counts = {int(i.part("count").answer[0, 0]) for i in insts}
        assert len(layouts) == 1 and len(counts) >= 2 and 0 in counts, (type_id, layouts, counts)


@pytest.mark.parametrize("call, message", [
    (lambda: problems.generate("poe-fk", 1, colour="red"), "option 'colour': not an option of poe-fk"),
    (lambda: problems.generate("poe-fk", 1, robot="r2d2"), "option 'robot' of poe-fk: expected one of"),
    (lambda: problems.generate("poe-fk", 1, n="many"), "option 'n' of poe-fk: expected int"),
    (lambda: problems.generate("poe-fk", -1), "seed: expected a non-negative integer"),
    (lambda: problems.generate("poe-fx", 1), "unknown problem type 'poe-fx'"),
    (lambda: problems.generate("poe-fk", 1, joints="RXR"), "joints: expected a string of R/P letters"),
])
def test_bad_options_are_named(call, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        call()


def test_part_validates_kind_and_policy():
    with pytest.raises(ValueError, match="kind"):
        Part("x", "?", "tensor", np.eye(2))
    with pytest.raises(ValueError, match="shape_policy"):
        Part("x", "?", "matrix", np.eye(2), shape_policy="maybe")
    with pytest.raises(ValueError, match="unknown mistake code"):
        Mistake("typo", np.eye(2))
    with pytest.raises(ValueError, match="mode"):
        problems.Tolerance("approximately")
    with pytest.raises(ValueError, match="choices"):
        Part("x", "?", "choice", [[3]], choices=problems.model.numbered("a", "b"))
    with pytest.raises(ValueError, match="check"):
        Part("x", "?", "joint-angles", [[1.0]], check={"type": "ik-fk"})
