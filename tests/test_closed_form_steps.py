"""Worked steps of the closed-form keys: every intermediate value a TA reads, checked against the reference.

matrix log (the general branch and both special ones), planar 2R and 3R (law of cosines,
elbow angles, shoulder per branch, the wrist point, θ3), and the spherical wrist (wrist centre,
θ1, θ3, θ2, ³R_6 and the two wrists per arm solution, the count).
"""

import numpy as np
import pytest

from kinegrade import problems
from kinegrade import reference as ref
from kinegrade.problems.closed_form_steps import matrix_log_steps, planar_2r_steps, planar_3r_steps, reach_bound

SEEDS = range(200)


def values(steps, start):
    return [s.value for s in steps if s.title.startswith(start)]


def G(w, theta):
    """G(θ) = Iθ + (1 − cos θ)[ω] + (θ − sin θ)[ω]², independently of the steps' G⁻¹."""
    W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    return np.eye(3) * theta + (1 - np.cos(theta)) * W + (theta - np.sin(theta)) * W @ W


def random_screw(rng):
    w = rng.normal(size=3)
    w /= np.linalg.norm(w)
    return np.r_[w, -np.cross(w, rng.uniform(-2, 2, 3)) + rng.uniform(-1, 1) * w]


@pytest.mark.parametrize("seed", SEEDS[:100])
def test_matrix_log_general_branch(seed):
    rng = np.random.default_rng(seed)
    T = ref.exp_twist(random_screw(rng), rng.uniform(0.1, np.pi - 0.1))
    S, theta = ref.log_transform(T)
    steps = matrix_log_steps(T, S)
    assert "general branch" in steps[1].title
    assert steps[0].value == pytest.approx(theta, abs=1e-12)
    w, G_inv, v = steps[1].value, steps[2].value, steps[3].value
    assert np.allclose(w, S[:3], atol=1e-10) and np.allclose(G_inv @ G(w, theta), np.eye(3), atol=1e-10)
    assert np.allclose(v, S[3:], atol=1e-9) and np.allclose(steps[-1].value, S)


@pytest.mark.parametrize("seed", SEEDS[:50])
def test_matrix_log_half_turn_branch(seed):
    rng = np.random.default_rng(seed)
    S0 = random_screw(rng)
    if seed % 5 == 0:  # axes along a coordinate axis: the diagonal entries 1 + r_kk vanish but one
        S0 = np.r_[np.eye(3)[seed % 3] * (-1) ** seed, rng.integers(-2, 3, 3).astype(float)]
        S0[3:] -= (S0[3:] @ S0[:3]) * S0[:3]
    T = ref.exp_twist(S0, np.pi)
    S, theta = ref.log_transform(T)
    steps = matrix_log_steps(T, S)
    assert "\\theta = \\pi$ branch" in steps[1].title and steps[0].value == pytest.approx(np.pi)
    w = steps[1].value
    assert np.allclose(ref.exp_rotation(w, np.pi), T[:3, :3], atol=1e-9)  # it is the rotation
    assert np.allclose(w, S[:3], atol=1e-8)  # with the key's sign (at θ = π both are right)
    assert np.allclose(steps[3].value, S[3:], atol=1e-8) and np.allclose(G(w, np.pi) @ steps[3].value, T[:3, 3], atol=1e-9)


def test_matrix_log_translation_branch():
    T = np.eye(4)
    T[:3, 3] = [0, -3, 4]
    S, theta = ref.log_transform(T)
    steps = matrix_log_steps(T, S)
    assert "theta = 0$ branch" in steps[0].title and steps[0].value == pytest.approx(theta) == 5
    assert np.allclose(steps[-1].value, [0, 0, 0, 0, -0.6, 0.8])


@pytest.mark.parametrize("case", ["rotation", "near-pi", "translation"])
def test_matrix_log_instances_show_the_key(case):
    for seed in range(20):
        inst = problems.generate("matrix-log", seed=seed, case=case)
        S, theta = inst.part("S").answer.ravel(), inst.part("theta").answer[0, 0]
        assert np.allclose(inst.steps[-1].value, S)
        assert inst.steps[0].value == pytest.approx(theta)


def _same_sets(a, b, tol=1e-9):
    a, b = [np.asarray(x, float) for x in a], [np.asarray(x, float) for x in b]
    gap = lambda x, y: np.abs(np.asarray(ref.wrap_angle(x - y))).max()  # noqa: E731
    return len(a) == len(b) and all(min(gap(x, y) for y in b) < tol for x in a)


@pytest.mark.parametrize("seed", SEEDS)
def test_planar_2r_steps(seed):
    rng = np.random.default_rng(seed)
    l1, l2 = rng.uniform(0.3, 2, 2)
    r = rng.uniform(0, l1 + l2 + 0.5) if seed % 10 else (l1 + l2 if seed % 20 else abs(l1 - l2))
    x, y = r * np.cos(a := rng.uniform(-np.pi, np.pi)), r * np.sin(a)
    steps = planar_2r_steps(l1, l2, x, y)
    assert steps[0].value == pytest.approx((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2))
    sols = ref.ik_planar_2r(l1, l2, x, y)
    branches = values(steps, "Branch")
    branches = [b for b in branches if np.ndim(b) == 1]
    assert _same_sets(branches, sols, 1e-7)
    shoulders = [s.value for s in steps if "shoulder angle" in s.title]
    assert _same_sets([[t] for t in shoulders], [[q[0]] for q in sols], 1e-7)
    if sols:
        elbows = steps[1].value
        assert _same_sets([[t] for t in elbows], [[q[1]] for q in sols], 1e-7)
        for q in sols:
            T = ref.fk_dh(ref.DHChain([[l1, 0, 0, 0], [l2, 0, 0, 0]], "RR", "standard"), q)
            assert np.allclose(T[:2, 3], [x, y], atol=1e-9)


@pytest.mark.parametrize("seed", SEEDS[:100])
def test_planar_3r_steps(seed):
    rng = np.random.default_rng(seed)
    l = rng.uniform(0.3, 2, 3)
    q0 = rng.uniform(-np.pi, np.pi, 3)
    chain = ref.DHChain([[v, 0, 0, 0] for v in l], "RRR", "standard")
    T = ref.fk_dh(chain, q0)
    x, y, phi = T[0, 3], T[1, 3], float(np.sum(q0))
    steps = planar_3r_steps(l, x, y, phi)
    assert np.allclose(steps[0].value, ref.frames_dh(chain, q0)[2][:2, 3])  # the wrist point is joint 3's position
    sols = ref.ik_planar_3r(*l, x, y, phi)
    found = [s.value for s in steps if s.title.endswith("the tool angle")]
    assert _same_sets(found, sols, 1e-7) and len(found) == len(sols) >= 1


@pytest.mark.parametrize("options", [{}, {"robot": "random"}, {"robot": "random", "convention": "modified"},
                                     {"convention": "standard"}])
def test_spherical_wrist_steps(options):
    for seed in range(8):
        inst = problems.generate("ik-spherical-wrist", seed=seed, case="reachable", **options)
        chk = inst.part("solutions").check
        sols = inst.part("solutions").answer
        g = inst.given
        chain = ref.DHChain(g["dh"], g["joints"], g["convention"], g.get("tool"))  # the table as printed
        steps = inst.steps
        p_w = steps[0].value
        for k in range(sols.shape[1]):  # the wrist centre is on axes 4, 5 and 6 at every solution
            J = ref.jacobian_space(chk.S, sols[:, k])
            for i in (3, 4, 5):
                w, v = J[:3, i], J[3:, i]
                assert np.linalg.norm(np.cross(w, p_w) + v) < 1e-8  # v = −ω × q for every point q on the axis
        theta1 = values(steps, "Shoulder")[0]
        assert _same_sets([[t] for t in theta1], [[t] for t in set(np.round(sols[0], 9))], 1e-6)
        wrists = [s for s in steps if s.title.startswith("Wrist for")]
        arms = {tuple(np.round(sols[:3, k], 6)) for k in range(sols.shape[1])}
        assert len(wrists) == len(arms)
        for s in wrists:
            R_36 = s.value
            t = [float(x) for x in s.title.split("= (")[1].split(")")[0].split(", ")]
            for k in range(sols.shape[1]):
                if np.abs(ref.wrap_angle(sols[:3, k] - t)).max() < 1e-3:
                    F = ref.frames_dh(chain, sols[:, k])
                    assert np.allclose(F[3][:3, :3].T @ F[6][:3, :3], R_36, atol=1e-9)
        assert steps[-1].value == sols.shape[1] and "Why" in steps[-1].title
        if not options.get("robot"):
            assert "2 shoulder × 2 elbow × 2 wrist = 8" in steps[-1].title


@pytest.mark.parametrize("robot", ["puma-560", "random"])
def test_an_unreachable_wrist_pose_has_no_solution_and_the_steps_say_why(robot):
    for seed in range(6):
        inst = problems.generate("ik-spherical-wrist", seed=seed, case="none", robot=robot)
        chk = inst.part("solutions").check
        assert inst.part("count").answer[0, 0] == 0 and inst.part("solutions").answer.shape == (6, 0)
        far, bound = inst.steps[1].value, reach_bound(ref.DHChain(inst.given["dh"], inst.given["joints"], inst.given["convention"]))
        assert far == pytest.approx(np.linalg.norm(np.array(inst.given["T_sd"])[:3, 3])) and far > bound
        rng = np.random.default_rng(seed)
        for _ in range(40):  # reached at random joint values: never as far as the bound, so never the target
            T = ref.fk_space(chk.S, chk.M, rng.uniform(-np.pi, np.pi, 6))
            assert np.linalg.norm(T[:3, 3]) <= bound + 1e-9
        assert inst.steps[-1].title == "Why 0 solutions: the pose is out of reach"
