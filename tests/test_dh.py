"""DH: link transforms, FK and the geometric Jacobian against PoE, finite differences and the seeds."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade.reference import (
    DHChain,
    dh_from_degrees,
    dh_to_poe,
    fk_body,
    fk_dh,
    fk_space,
    geometric_from_space_jacobian,
    jacobian_dh,
    jacobian_space,
    transform_from_dh,
)

PUMA = np.array([  # Craig's table (seed 004): (a_{i−1}, α_{i−1}, d_i, θ_i), metres
    [0, 0, 0, 0], [0, -np.pi / 2, 0, 0], [0.4318, 0, 0.15005, 0],
    [0.0203, -np.pi / 2, 0.4318, 0], [0, np.pi / 2, 0, 0], [0, -np.pi / 2, 0, 0]])


def _random_table(rng, n):
    dh = rng.normal(size=(n, 4))
    dh[:, 1] = rng.choice([0, np.pi / 2, -np.pi / 2, rng.uniform(-3, 3)], n)
    return dh


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 7), st.sampled_from(["standard", "modified"]))
def test_dh_fk_and_jacobian_equal_the_poe_conversion(seed, n, convention):
    rng = np.random.default_rng(seed)
    dh = _random_table(rng, n)
    joints = "".join(rng.choice(["R", "P"], n))
    q = rng.uniform(-3, 3, n)
    S, B, M = dh_to_poe(DHChain(dh, joints, convention))
    T = fk_dh(DHChain(dh, joints, convention), q)
    assert np.abs(fk_space(S, M, q) - T).max() < 1e-12
    assert np.abs(fk_body(B, M, q) - T).max() < 1e-12
    J = jacobian_dh(DHChain(dh, joints, convention), q)
    assert np.abs(geometric_from_space_jacobian(jacobian_space(S, q), T[:3, 3]) - J).max() < 1e-11


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 7), st.sampled_from(["standard", "modified"]))
def test_geometric_jacobian_matches_finite_differences(seed, n, convention):
    rng = np.random.default_rng(seed)
    dh = _random_table(rng, n)
    joints = "".join(rng.choice(["R", "P"], n))
    q = rng.uniform(-3, 3, n)
    J = jacobian_dh(DHChain(dh, joints, convention), q)
    T = fk_dh(DHChain(dh, joints, convention), q)
    h = 1e-6
    for i in range(n):
        d = np.zeros(n)
        d[i] = h
        Tp, Tm = fk_dh(DHChain(dh, joints, convention), q + d), fk_dh(DHChain(dh, joints, convention), q - d)
        v = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        W = ((Tp[:3, :3] - Tm[:3, :3]) / (2 * h)) @ T[:3, :3].T
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        assert np.abs(J[:3, i] - v).max() < 1e-6 and np.abs(J[3:, i] - w).max() < 1e-6


def test_link_transform_matrices_as_in_the_seeds():
    a, al, d, th = 0.7, 0.4, 0.3, 1.1
    ca, sa, ct, st_ = np.cos(al), np.sin(al), np.cos(th), np.sin(th)
    # seed 002: ^{i−1}T_i for the standard convention
    std = [[ct, -st_ * ca, st_ * sa, a * ct], [st_, ct * ca, -ct * sa, a * st_], [0, sa, ca, d], [0, 0, 0, 1]]
    assert np.abs(transform_from_dh(a, al, d, th, "standard") - std).max() < 1e-15

    def rot_x(t):
        return np.array([[1, 0, 0, 0], [0, np.cos(t), -np.sin(t), 0], [0, np.sin(t), np.cos(t), 0], [0, 0, 0, 1]])

    def rot_z(t):
        return np.array([[np.cos(t), -np.sin(t), 0, 0], [np.sin(t), np.cos(t), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    def trans(x, z):
        T = np.eye(4)
        T[0, 3], T[2, 3] = x, z
        return T

    assert np.abs(transform_from_dh(a, al, d, th, "modified") - rot_x(al) @ trans(a, 0) @ rot_z(th) @ trans(0, d)).max() < 1e-15
    assert np.abs(transform_from_dh(a, al, d, th, "standard") - rot_z(th) @ trans(0, d) @ trans(a, 0) @ rot_x(al)).max() < 1e-15
    # seed 004: Craig's ¹₂T of the PUMA: [[c2, −s2, 0, 0], [0, 0, 1, 0], [−s2, −c2, 0, 0], [0, 0, 0, 1]]
    c2, s2 = np.cos(0.3), np.sin(0.3)
    assert np.abs(transform_from_dh(0, -np.pi / 2, 0, 0.3, "modified")
                  - [[c2, -s2, 0, 0], [0, 0, 1, 0], [-s2, -c2, 0, 0], [0, 0, 0, 1]]).max() < 1e-15


def test_seed_002_three_link_table_in_degrees():
    dh = dh_from_degrees([[3, 0, 0, 25], [4, 0, 0, 40], [0, 0, 0, 0]])
    T = fk_dh(DHChain(dh, "RRR", "standard"), np.zeros(3))
    t1, t12 = np.radians(25), np.radians(65)
    assert np.allclose(T[:3, 3], [3 * np.cos(t1) + 4 * np.cos(t12), 3 * np.sin(t1) + 4 * np.sin(t12), 0], atol=1e-14)
    assert np.allclose(T[:2, :2], [[np.cos(t12), -np.sin(t12)], [np.sin(t12), np.cos(t12)]], atol=1e-15)


def test_seed_002_two_link_jacobian_and_its_inverse():
    a1, a2 = 0.5, 0.5
    q = np.radians([45, 170])
    J = jacobian_dh(DHChain([[a1, 0, 0, 0], [a2, 0, 0, 0]], "RR", "standard"), q)
    s1, c1, s12, c12 = np.sin(q[0]), np.cos(q[0]), np.sin(q.sum()), np.cos(q.sum())
    closed = [[-a1 * s1 - a2 * s12, -a2 * s12], [a1 * c1 + a2 * c12, a2 * c12], [0, 0], [0, 0], [0, 0], [1, 1]]
    assert np.abs(J - closed).max() < 1e-15
    inverse = np.array([[a2 * c12, a2 * s12], [-a1 * c1 - a2 * c12, -a1 * s1 - a2 * s12]]) / (a1 * a2 * np.sin(q[1]))
    assert np.abs(np.linalg.inv(J[:2]) - inverse).max() < 1e-12
    assert np.abs(J[0] - [-0.0668, 0.2868]).max() < 5e-5  # the seed's printed row


def _puma_closed_form(q, a2=0.4318, a3=0.0203, d3=0.15005, d4=0.4318):
    """Craig's PUMA 560 FK (seed 004) with the slide's extraction typos corrected:
    r11 has s4s6 (not s4s5) and s23s5c6 (not s23s5c5); r21's bracket closes before −c1(...)."""
    c = np.cos(q)
    s = np.sin(q)
    c1, c2, c4, c5, c6 = c[0], c[1], c[3], c[4], c[5]
    s1, s2, s4, s5, s6 = s[0], s[1], s[3], s[4], s[5]
    c23, s23 = np.cos(q[1] + q[2]), np.sin(q[1] + q[2])
    r11 = c1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) + s1 * (s4 * c5 * c6 + c4 * s6)
    r21 = s1 * (c23 * (c4 * c5 * c6 - s4 * s6) - s23 * s5 * c6) - c1 * (s4 * c5 * c6 + c4 * s6)
    r31 = -s23 * (c4 * c5 * c6 - s4 * s6) - c23 * s5 * c6
    r12 = c1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) + s1 * (c4 * c6 - s4 * c5 * s6)
    r22 = s1 * (c23 * (-c4 * c5 * s6 - s4 * c6) + s23 * s5 * s6) - c1 * (c4 * c6 - s4 * c5 * s6)
    r32 = -s23 * (-c4 * c5 * s6 - s4 * c6) + c23 * s5 * s6
    r13 = -c1 * (c23 * c4 * s5 + s23 * c5) - s1 * s4 * s5
    r23 = -s1 * (c23 * c4 * s5 + s23 * c5) + c1 * s4 * s5
    r33 = s23 * c4 * s5 - c23 * c5
    px = c1 * (a2 * c2 + a3 * c23 - d4 * s23) - d3 * s1
    py = s1 * (a2 * c2 + a3 * c23 - d4 * s23) + d3 * c1
    pz = -a3 * s23 - a2 * s2 - d4 * c23
    return np.array([[r11, r12, r13, px], [r21, r22, r23, py], [r31, r32, r33, pz], [0, 0, 0, 1]])


def test_puma_560_fk_matches_craigs_closed_form():
    rng = np.random.default_rng(21)
    for _ in range(500):
        q = rng.uniform(-np.pi, np.pi, 6)
        assert np.abs(fk_dh(DHChain(PUMA, "RRRRRR", "modified"), q) - _puma_closed_form(q)).max() < 1e-14


def test_the_slides_r11_as_printed_is_a_typo():
    q = np.array([0.3, -0.5, 0.2, 0.4, 0.6, -0.3])
    c, s = np.cos(q), np.sin(q)
    c23, s23 = np.cos(q[1] + q[2]), np.sin(q[1] + q[2])
    printed = c[0] * (c23 * (c[3] * c[4] * c[5] - s[3] * s[4]) - s23 * s[4] * c[4]) + s[0] * (s[3] * c[4] * c[5] + c[3] * s[5])
    assert abs(printed - fk_dh(DHChain(PUMA, "RRRRRR", "modified"), q)[0, 0]) > 1e-3


def test_offsets_in_the_theta_column_add_to_the_joint_variable():
    # seed 002, example 5: θ_i + 90° rows
    dh = dh_from_degrees([[0, 90, 0, 90], [2, 0, 1, 90], [0, 90, 3, 90]])
    q = np.array([0.1, 0.2, 0.3])
    moved = dh.copy()
    moved[:, 3] += q
    assert np.abs(fk_dh(DHChain(dh, "RRR", "standard"), q) - fk_dh(DHChain(moved, "RRR", "standard"), np.zeros(3))).max() < 1e-15


def test_prismatic_joint_variable_adds_to_d():
    T = fk_dh(DHChain([[0, 0, 1, 0]], "P", "standard"), [0.5])
    assert T[2, 3] == pytest.approx(1.5)


def test_dh_and_ik_steps_end_in_the_solver_answers():
    from kinegrade.reference import ik_body, dh_to_poe, ik_planar_2r
    from kinegrade.problems.steps import dh_fk_steps, ik_branch_steps, ik_steps

    rng = np.random.default_rng(22)
    for convention in ("standard", "modified"):
        dh = _random_table(rng, 4)
        q = rng.uniform(-2, 2, 4)
        steps = dh_fk_steps(DHChain(dh, "RRPR", convention), q)
        assert len(steps) == 5
        assert np.abs(steps[-1].value - fk_dh(DHChain(dh, "RRPR", convention), q)).max() < 1e-12
        S, B, M = dh_to_poe(DHChain(dh, "RRPR", convention))
        T = fk_space(S, M, q + rng.normal(0, 0.1, 4))
        result = ik_body(B, M, T, q, 1e-6, 1e-6)
        steps = ik_steps(result)
        assert len(steps) == len(result.history) + 1
        assert np.array_equal(steps[-1].value, result.theta)
        assert all("nan" not in s.latex for s in steps)
    sols = ik_planar_2r(1, 1, 0.5, 1.2)
    assert [s.value.tolist() for s in ik_branch_steps(sols)] == [s.tolist() for s in sols]


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 7))
def test_a_table_converted_to_the_other_convention_gives_the_same_tool_pose(seed, n):
    rng = np.random.default_rng(seed)
    dh = _random_table(rng, n)
    joints = "".join(rng.choice(["R", "P"], n))
    std = DHChain(dh, joints, "standard")
    mod = std.with_convention("modified")
    back = mod.with_convention("standard")
    for _ in range(3):
        q = rng.uniform(-3, 3, n)
        T = fk_dh(std, q)
        assert np.abs(fk_dh(mod, q) - T).max() < 1e-12
        assert np.abs(fk_dh(back, q) - T).max() < 1e-12
        assert np.abs(jacobian_dh(mod, q) - jacobian_dh(std, q)).max() < 1e-11
    assert np.abs(dh_to_poe(mod)[0] - dh_to_poe(std)[0]).max() < 1e-12  # the same joint screws
    craig = dh.copy()
    craig[0, :2] = 0.0  # a modified table with no fixed base transform converts to standard
    assert np.abs(fk_dh(DHChain(craig, joints, "modified").with_convention("standard"), np.zeros(n))
                  - fk_dh(DHChain(craig, joints, "modified"), np.zeros(n))).max() < 1e-12
    if abs(dh[0, 0]) > 1e-9:
        with pytest.raises(ValueError, match="base transform"):
            DHChain(dh, joints, "modified").with_convention("standard")
