"""Numerical IK: identical to IKinBody/IKinSpace, honest flags, and the robust solver."""

import modern_robotics as mr
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from helpers import random_robot, random_theta, rotation_angle
from kinegrade.reference import body_screws_from_space, fk_space, ik_body, ik_space, solve_ik


def _pose_error(S, M, theta, T):
    Tq = fk_space(S, M, theta)
    return rotation_angle(Tq[:3, :3].T @ T[:3, :3]), float(np.linalg.norm(Tq[:3, 3] - T[:3, 3]))


def test_classic_newton_raphson_matches_modern_robotics():
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(200):
        S, M, rev = random_robot(rng, 6)
        true = random_theta(rng, rev)
        T = fk_space(S, M, true)
        theta0 = true + rng.normal(0, 0.3, 6)
        B = body_screws_from_space(S, M)
        for ours, theirs in (
            (ik_body(B, M, T, theta0, 1e-3, 1e-3), mr.IKinBody(B, M, T, theta0, 1e-3, 1e-3)),
            (ik_space(S, M, T, theta0, 1e-3, 1e-3), mr.IKinSpace(S, M, T, theta0, 1e-3, 1e-3)),
        ):
            # Runs that wander far (|θ| ~ 1e6) are chaotic; compare the well-conditioned ones,
            # which must agree in flag and iterate, up to MR's arccos-based log.
            if ours.success and ours.iterations <= 10:
                assert theirs[1]
                assert np.allclose(ours.theta, theirs[0], rtol=1e-7, atol=1e-7)
                compared += 1
            assert ours.iterations <= 20 and len(ours.history) == ours.iterations + 1
    assert compared > 200


def test_first_iterate_by_hand():
    # θ¹ = θ⁰ + J_b(θ⁰)† V_b, as a student computes it
    from kinegrade.reference import jacobian_body, log_transform, inverse_transform

    rng = np.random.default_rng(12)
    S, M, rev = random_robot(rng, 5)
    B = body_screws_from_space(S, M)
    T = fk_space(S, M, random_theta(rng, rev))
    theta0 = np.zeros(5)
    V_b = np.multiply(*log_transform(inverse_transform(fk_space(S, M, theta0)) @ T))
    step = np.linalg.pinv(jacobian_body(B, theta0)) @ V_b
    r = ik_body(B, M, T, theta0, 1e-9, 1e-9, max_iterations=1)
    assert np.abs(r.history[0].twist - V_b).max() < 1e-12
    assert np.abs(r.theta - step).max() < 1e-12 and r.iterations == 1


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_success_flags_never_lie(seed):
    rng = np.random.default_rng(seed)
    S, M, rev = random_robot(rng, 6)
    T = fk_space(S, M, random_theta(rng, rev))
    B = body_screws_from_space(S, M)
    r = ik_body(B, M, T, np.zeros(6), 1e-4, 1e-4)
    if r.success:
        assert r.error_omega <= 1e-4 and r.error_v <= 1e-4
    r = solve_ik(S, M, T, max_iterations=60, rng=np.random.default_rng(seed))
    w, p = _pose_error(S, M, r.theta, T)
    if r.success:
        assert w < 1e-6 and p < 1e-6
    assert r.success == (r.error_omega <= 1e-7 and r.error_v <= 1e-7)


def test_solve_ik_from_zero_on_300_random_targets():
    rng = np.random.default_rng(13)
    solved = 0
    for _ in range(300):
        S, M, rev = random_robot(rng, 6)
        T = fk_space(S, M, random_theta(rng, rev))
        r = solve_ik(S, M, T)
        w, p = _pose_error(S, M, r.theta, T)
        assert r.success == (w < 1e-3 and p < 1e-3) or not r.success
        solved += w < 1e-3 and p < 1e-3
        if r.success:
            assert (np.abs(r.theta[rev]) <= np.pi + 1e-12).all()  # revolute angles wrapped
    assert solved >= 297


def test_solve_ik_is_deterministic_and_uses_the_injected_generator():
    rng = np.random.default_rng(14)
    S, M, rev = random_robot(rng, 6)
    T = fk_space(S, M, random_theta(rng, rev))
    a = solve_ik(S, M, T, max_iterations=120)
    b = solve_ik(S, M, T, max_iterations=120)
    assert np.array_equal(a.theta, b.theta) and a.iterations == b.iterations
    c = solve_ik(S, M, T, max_iterations=120, rng=np.random.default_rng(5))
    d = solve_ik(S, M, T, max_iterations=120, rng=np.random.default_rng(5))
    assert np.array_equal(c.theta, d.theta)


def test_solve_ik_respects_joint_limits():
    rng = np.random.default_rng(15)
    hits = 0
    for _ in range(40):
        S, M, rev = random_robot(rng, 6, prismatic_share=0.0)
        limits = np.tile([-2.5, 2.5], (6, 1))
        true = rng.uniform(-2.4, 2.4, 6)
        T = fk_space(S, M, true)
        r = solve_ik(S, M, T, limits=limits)
        assert (r.theta >= -2.5).all() and (r.theta <= 2.5).all()
        for it in r.history:
            assert (it.theta >= -2.5).all() and (it.theta <= 2.5).all()
        hits += r.success
    assert hits >= 36


def test_unreachable_target_is_reported_as_failure():
    S = np.array([[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]], float)  # planar 2R, l1 = l2 = 1
    M = np.eye(4)
    M[0, 3] = 2
    T = np.eye(4)
    T[0, 3] = 3  # out of reach
    r = solve_ik(S, M, T, max_iterations=100)
    assert not r.success and r.error_v > 0.5


def test_ik_results_are_frozen():
    r = solve_ik(np.array([[0], [0], [1], [0], [0], [0]], float), np.eye(4), np.eye(4))
    with pytest.raises(Exception):
        r.success = False
    with pytest.raises(ValueError):
        r.theta[0] = 1.0
