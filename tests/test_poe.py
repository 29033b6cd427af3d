"""PoE FK and Jacobians: modern_robotics oracle, finite differences, batch = single, seed numbers."""

import modern_robotics as mr
import numpy as np
from hypothesis import given, settings, strategies as st

from helpers import random_robot, random_theta
from kinegrade.reference import (
    adjoint,
    body_screws_from_space,
    exp_twist,
    fk_body,
    fk_jacobian_space_batch,
    fk_space,
    fk_space_batch,
    inverse_transform,
    jacobian_body,
    jacobian_space,
    jacobian_space_batch,
    space_screws_from_body,
    twist_from_matrix,
)
from kinegrade.problems.steps import fk_space_steps, jacobian_body_steps, jacobian_space_steps

RRP_S = np.array([[0, 0, 0], [0, 0, 0], [-1, -1, 0], [0, 0, 0], [-2, -2, 0], [0, 0, -1]], float)
RRP_M = np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -6], [0, 0, 0, 1]], float)
PRPR_S = np.array([[0, -1, 0, -1], [0, 0, 0, 0], [0, 0, 0, 0], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 2, 0, 6]], float)
PRPR_M = np.array([[0, -1, 0, -4], [-1, 0, 0, 6], [0, 0, -1, 0], [0, 0, 0, 1]], float)
PRPR_THETA = [0.0, 0.5, 0.75, 1.0]  # recovered from the seed's J_s, J_b and V_b printouts


def test_modern_robotics_oracle_on_1000_random_robots():
    rng = np.random.default_rng(2)
    worst = 0.0
    for k in range(1000):
        n = 1 + k % 7
        S, M, rev = random_robot(rng, n, prismatic_share=0.25, pitch=True)
        theta = random_theta(rng, rev)
        B = body_screws_from_space(S, M)
        worst = max(
            worst,
            np.abs(fk_space(S, M, theta) - mr.FKinSpace(M, S, theta)).max(),
            np.abs(fk_body(B, M, theta) - mr.FKinBody(M, B, theta)).max(),
            np.abs(jacobian_space(S, theta) - mr.JacobianSpace(S, theta)).max(),
            np.abs(jacobian_body(B, theta) - mr.JacobianBody(B, theta)).max(),
        )
    assert worst <= 1e-10


def _fd_twists(S, M, theta, h=1e-6):
    """Columns of J_s and J_b by central differences of FK: [V_s] = Ṫ T⁻¹, [V_b] = T⁻¹ Ṫ."""
    T = fk_space(S, M, theta)
    Ti = inverse_transform(T)
    Js, Jb = [], []
    for i in range(len(theta)):
        d = np.zeros(len(theta))
        d[i] = h
        dT = (fk_space(S, M, theta + d) - fk_space(S, M, theta - d)) / (2 * h)
        Js.append(twist_from_matrix(_skewify(dT @ Ti)))
        Jb.append(twist_from_matrix(_skewify(Ti @ dT)))
    return np.array(Js).T, np.array(Jb).T


def _skewify(A):
    A = A.copy()
    A[:3, :3] = (A[:3, :3] - A[:3, :3].T) / 2
    A[3] = 0
    return A


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 7))
def test_jacobians_match_finite_differences(seed, n):
    rng = np.random.default_rng(seed)
    S, M, rev = random_robot(rng, n, pitch=True)
    theta = random_theta(rng, rev)
    Js_fd, Jb_fd = _fd_twists(S, M, theta)
    assert np.abs(jacobian_space(S, theta) - Js_fd).max() < 1e-6
    assert np.abs(jacobian_body(body_screws_from_space(S, M), theta) - Jb_fd).max() < 1e-6


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 7))
def test_space_and_body_forms_agree(seed, n):
    rng = np.random.default_rng(seed)
    S, M, rev = random_robot(rng, n)
    theta = random_theta(rng, rev)
    B = body_screws_from_space(S, M)
    assert np.abs(space_screws_from_body(B, M) - S).max() < 1e-12
    T = fk_space(S, M, theta)
    assert np.abs(fk_body(B, M, theta) - T).max() < 1e-12
    assert np.abs(adjoint(inverse_transform(T)) @ jacobian_space(S, theta) - jacobian_body(B, theta)).max() < 1e-10
    # the explicit product of exponentials, matrix by matrix
    P = np.eye(4)
    for i in range(n):
        P = P @ exp_twist(S[:, i], theta[i])
    assert np.abs(P @ M - T).max() < 1e-12


def test_batch_equals_single():
    rng = np.random.default_rng(4)
    for n in (1, 3, 6, 7):
        S, M, rev = random_robot(rng, n)
        thetas = np.array([random_theta(rng, rev) for _ in range(50)])
        T_b = fk_space_batch(S, M, thetas)
        J_b = jacobian_space_batch(S, thetas)
        T2, J2 = fk_jacobian_space_batch(S, M, thetas)
        for k in range(50):
            assert np.abs(T_b[k] - fk_space(S, M, thetas[k])).max() < 1e-12
            assert np.abs(J_b[k] - jacobian_space(S, thetas[k])).max() < 1e-12
        assert np.array_equal(T2, T_b) and np.array_equal(J2, J_b)


def test_seed_rrp_end_effector_pose():
    expected = [[0.68163876, 0.73168887, 0, -0.53662226], [0.73168887, -0.68163876, 0, -1.36327752],
                [0, 0, -1, -6.75], [0, 0, 0, 1]]
    B = body_screws_from_space(RRP_S, RRP_M)
    # the seed's body screws: B1 = B2 = (0, 0, 1, −2, 0, 0), B3 = (0, 0, 0, 0, 0, 1)
    assert np.allclose(B.T, [[0, 0, 1, -2, 0, 0], [0, 0, 1, -2, 0, 0], [0, 0, 0, 0, 0, 1]], atol=1e-15)
    for theta in ([0.25, 0.5, 0.75], [0.5, 0.25, 0.75]):  # only θ1 + θ2 = 0.75 and θ3 = 0.75 matter
        assert np.abs(fk_space(RRP_S, RRP_M, theta) - expected).max() < 5e-9
        assert np.abs(fk_body(B, RRP_M, theta) - expected).max() < 5e-9


def test_seed_prpr_jacobians_and_twists():
    J_s = jacobian_space(PRPR_S, PRPR_THETA)
    assert np.abs(J_s - [[0, -1, 0, -1], [0, 0, 0, 0], [0, 0, 0, 0], [-1, 0, 0, 0],
                         [0, 0, 0.87758256, 2.27727131], [0, 2, -0.47942554, 6.16851717]]).max() < 5e-9
    theta_dot = np.array([0.1, 0.2, 0.3, 0.4])
    V_s = J_s @ theta_dot
    assert np.abs(V_s - [-0.6, 0, 0, -0.1, 1.17418329, 2.72357921]).max() < 5e-9
    B = body_screws_from_space(PRPR_S, PRPR_M)
    J_b = jacobian_body(B, PRPR_THETA)
    assert np.abs(J_b - [[0, 0, 0, 0], [0, 1, 0, 1], [0, 0, 0, 0], [0, -3.99698718, -5.40302306e-01, 0],
                         [1, 0, 0, 0], [0, 2.56643595, -8.41470985e-01, 0]]).max() < 5e-9
    assert np.abs(J_b @ theta_dot - [0, 0.6, 0, -0.96148813, 0.1, 0.2608459]).max() < 5e-9
    # J_b = [Ad_{T_bs}] J_s, the seed's second route
    T_bs = inverse_transform(fk_space(PRPR_S, PRPR_M, PRPR_THETA))
    assert np.abs(adjoint(T_bs) @ J_s - J_b).max() < 1e-12


def test_worked_steps_end_in_the_solver_answer():
    rng = np.random.default_rng(5)
    for n in (1, 4, 6):
        S, M, rev = random_robot(rng, n)
        theta = random_theta(rng, rev)
        B = body_screws_from_space(S, M)
        fk = fk_space_steps(S, M, theta)
        assert np.abs(fk[-1].value - fk_space(S, M, theta)).max() < 1e-12
        titles = [s.title for s in fk]
        assert sum(": exponential at" in t for t in titles) == n and "Product of exponentials" in titles[-1]
        assert np.abs(jacobian_space_steps(S, theta)[-1].value - jacobian_space(S, theta)).max() < 1e-12
        assert np.abs(jacobian_body_steps(B, theta)[-1].value - jacobian_body(B, theta)).max() < 1e-12
        for s in fk:
            assert "nan" not in s.latex and "\\begin{bmatrix}" in s.latex


def test_seed_rrp_steps_show_omega_q_v():
    steps = fk_space_steps(RRP_S, RRP_M, [0.25, 0.5, 0.75])
    by_title = {s.title: s for s in steps}
    # point closest to the origin on joint 1's axis (the seed's q = (−2, 0, −2) lies on the same line)
    q = by_title["Joint 1: a point q on the axis"].value
    assert np.allclose(np.cross([0, 0, -1], q - np.array([-2, 0, -2])), 0)
    assert by_title["Joint 1: v = −ω × q"].value.tolist() == [0, -2, 0]
