"""Joint rates, tip-speed limits, manipulability, singularities, velocity and force propagation."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade.reference import (
    DHChain,
    fk_dh,
    frames_dh,
    is_singular,
    jacobian_dh,
    joint_rates,
    joint_torques,
    manipulability,
    manipulability_ellipsoid,
    max_tip_speed,
    propagate_forces,
    propagate_velocities,
    singularity_analysis,
)

TWO_LINK = [[0.5, 0, 0, 0], [0.5, 0, 0, 0]]


def test_seed_002_example_3_joint_rates():
    q = np.radians([45, 170])
    J = jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), q)
    q_dot = joint_rates(J, [0.1, 0], rows=[0, 1])
    a1 = a2 = 0.5
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q.sum()), np.cos(q.sum())
    inv = np.array([[a2 * c12, a2 * s12], [-a1 * c1 - a2 * c12, -a1 * s1 - a2 * s12]]) / (a1 * a2 * np.sin(q[1]))
    assert np.abs(q_dot - inv @ [0.1, 0]).max() < 1e-12
    assert np.abs(J[:2] @ q_dot - [0.1, 0]).max() < 1e-12


def test_joint_rates_redundant_and_singular():
    rng = np.random.default_rng(41)
    J = rng.normal(size=(3, 5))
    V = rng.normal(size=3)
    q_dot = joint_rates(J, V)
    assert np.abs(J @ q_dot - V).max() < 1e-12
    assert np.abs(q_dot - np.linalg.pinv(J) @ V).max() < 1e-12  # minimum norm
    J = jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), [0.3, 0.0])  # stretched: θ2 = 0
    with pytest.raises(ValueError, match="singular"):
        joint_rates(J, [0.1, 0], rows=[0, 1])


def test_seed_002_example_4_max_speed():
    assert max_tip_speed([[-0.0668, 0.2868]], 20, [1]) == pytest.approx(7.072)
    J = jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), np.radians([45, 170]))
    assert max_tip_speed(J[:2], 20, [1, 0]) == pytest.approx(20 * 0.5 * np.sin(np.pi / 4), abs=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_max_tip_speed_against_brute_force_over_the_box(seed):
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(2, 3))
    lim = rng.uniform(0.5, 2, 3)
    d = rng.normal(size=2)
    d /= np.linalg.norm(d)
    corners = np.array(np.meshgrid(*[[-x, x] for x in lim])).reshape(3, -1).T
    assert max_tip_speed(J, lim, d) == pytest.approx(max(d @ J @ c for c in corners), abs=1e-12)
    pure = max_tip_speed(J, lim, d, mode="pure")
    # Brute force over the vertices of {J θ̇ = s d, |θ̇_i| ≤ lim_i}: two of the three rates at a bound, the
    # third rate and s from the two equations (a sampled search only approximates the line, and overshoots).
    best = 0.0
    for free in range(3):
        fixed = [i for i in range(3) if i != free]
        for signs in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            rates = np.zeros(3)
            rates[fixed] = np.array(signs) * lim[fixed]
            A = np.column_stack([J[:, free], -d])  # unknowns: the free rate and s
            if abs(np.linalg.det(A)) < 1e-12:
                continue
            r_free, speed = np.linalg.solve(A, -J[:, fixed] @ rates[fixed])
            if abs(r_free) <= lim[free] + 1e-12:
                best = max(best, speed)
    assert pure == pytest.approx(best, abs=1e-9)
    assert pure <= max_tip_speed(J, lim, d) + 1e-9


def test_manipulability_and_ellipsoid():
    rng = np.random.default_rng(42)
    for _ in range(50):
        J = rng.normal(size=(3, 4))
        assert manipulability(J) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)))
        E = manipulability_ellipsoid(J)
        for k in range(3):  # each axis is J θ̇ for a unit θ̇
            u = E.axes[:, k] * E.lengths[k]
            t = np.linalg.pinv(J) @ u
            assert np.linalg.norm(t) == pytest.approx(1) and np.allclose(J @ t, u)
    J = jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), [0.4, 0.0])[:2]
    assert manipulability(J) == pytest.approx(0, abs=1e-15)
    assert manipulability_ellipsoid(J).condition == np.inf


def test_singularity_of_the_stretched_2r_arm():
    J = jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), [0.4, 0.0])[:2]
    a = singularity_analysis(J)
    assert a.singular and a.rank == 1
    radial = np.array([np.cos(0.4), np.sin(0.4)])
    assert abs(abs(a.lost_directions[:, 0] @ radial) - 1) < 1e-12  # cannot move along the arm
    assert not is_singular(jacobian_dh(DHChain(TWO_LINK, "RR", "standard"), [0.4, 0.3])[:2])


def test_craigs_two_link_velocity_example():
    l1, l2 = 1.3, 0.7
    rng = np.random.default_rng(43)
    tool = np.eye(4)
    tool[0, 3] = l2
    for _ in range(20):
        q, qd = rng.uniform(-3, 3, 2), rng.normal(size=2)
        r = propagate_velocities(DHChain([[0, 0, 0, 0], [l1, 0, 0, 0]], "RR", "modified", tool), q, qd)
        s1, c1, s2, c2 = np.sin(q[0]), np.cos(q[0]), np.sin(q[1]), np.cos(q[1])
        s12, c12 = np.sin(q.sum()), np.cos(q.sum())
        assert np.allclose(r.v[-1], [l1 * s2 * qd[0], l1 * c2 * qd[0] + l2 * qd.sum(), 0], atol=1e-14)
        assert np.allclose(r.omega[-1], [0, 0, qd.sum()], atol=1e-14)
        assert np.allclose(r.v_base, [-l1 * s1 * qd[0] - l2 * s12 * qd.sum(), l1 * c1 * qd[0] + l2 * c12 * qd.sum(), 0], atol=1e-14)


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 6), st.sampled_from(["standard", "modified"]))
def test_propagation_agrees_with_the_jacobian(seed, n, convention):
    rng = np.random.default_rng(seed)
    dh = rng.normal(size=(n, 4))
    joints = "".join(rng.choice(["R", "P"], n))
    q, qd = rng.uniform(-3, 3, n), rng.normal(size=n)
    J = jacobian_dh(DHChain(dh, joints, convention), q)
    r = propagate_velocities(DHChain(dh, joints, convention), q, qd)
    assert np.abs(r.v_base - J[:3] @ qd).max() < 1e-11
    assert np.abs(r.omega_base - J[3:] @ qd).max() < 1e-11
    # statics: τ = Jᵀ F with F = [f; n] at the tip, in base axes
    F_tip = rng.normal(size=6)
    R = fk_dh(DHChain(dh, joints, convention), q)[:3, :3]
    F_base = np.r_[R @ F_tip[:3], R @ F_tip[3:]]
    forces = propagate_forces(DHChain(dh, joints, convention), q, F_tip)
    assert np.abs(forces.tau - joint_torques(J, F_base)).max() < 1e-11
    assert len(frames_dh(DHChain(dh, joints, convention), q)) == n + 1


def test_craigs_two_link_statics_example():
    l1, l2 = 1.3, 0.7
    tool = np.eye(4)
    tool[0, 3] = l2
    q = np.array([0.4, 1.1])
    fx, fy = 2.0, -3.0
    r = propagate_forces(DHChain([[0, 0, 0, 0], [l1, 0, 0, 0]], "RR", "modified", tool), q, [fx, fy, 0, 0, 0, 0])
    s2, c2 = np.sin(q[1]), np.cos(q[1])
    assert np.allclose(r.tau, [l1 * s2 * fx + (l2 + l1 * c2) * fy, l2 * fy], atol=1e-14)
    # τ = ³Jᵀ ³F with Craig's ³J = [[l1 s2, 0], [l1 c2 + l2, l2]]
    assert np.allclose(joint_torques([[l1 * s2, 0], [l1 * c2 + l2, l2]], [fx, fy]), r.tau, atol=1e-14)
