"""SE(3) primitives against modern_robotics, round trips and algebraic identities."""

import modern_robotics as mr
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from helpers import random_transform
from kinegrade.reference import (
    adjoint,
    exp_rotation,
    exp_twist,
    inverse_transform,
    log_rotation,
    log_transform,
    prismatic_screw,
    revolute_screw,
    skew,
    so3_to_vec,
    transform_wrench,
    twist_from_matrix,
    twist_matrix,
)

seeds = st.integers(0, 2**32 - 1)


def test_against_modern_robotics_on_1000_random_transforms():
    rng = np.random.default_rng(1)
    for _ in range(1000):
        T = random_transform(rng, 3.0)
        V = rng.normal(size=6)
        theta = rng.uniform(-4, 4)
        assert np.abs(adjoint(T) - mr.Adjoint(T)).max() < 1e-12
        assert np.abs(inverse_transform(T) - mr.TransInv(T)).max() < 1e-12
        assert np.abs(twist_matrix(V) - mr.VecTose3(V)).max() == 0
        assert np.abs(skew(V[:3]) - mr.VecToso3(V[:3])).max() == 0
        assert np.abs(exp_twist(V, theta) - mr.MatrixExp6(mr.VecTose3(V) * theta)).max() < 1e-10
        # MR's MatrixLog6 is accurate away from θ = π; compare where it is
        S, t = log_transform(T)
        if t < 3.0:
            assert np.abs(twist_matrix(S * t) - mr.MatrixLog6(T)).max() < 1e-10


def test_seed_rrp_screws_and_matrix_forms():
    # seed 000: joint 1 in {s}: ω = (0, 0, −1), q = (−2, 0, −2) → v = (0, −2, 0)
    assert revolute_screw([0, 0, -1], [-2, 0, -2]).tolist() == [0, 0, -1, 0, -2, 0]
    # in {b}: ω = (0, 0, 1), q = (0, −2, −4) → v = (−2, 0, 0)
    assert revolute_screw([0, 0, 1], [0, -2, -4]).tolist() == [0, 0, 1, -2, 0, 0]
    assert prismatic_screw([0, 0, -1]).tolist() == [0, 0, 0, 0, 0, -1]
    assert twist_matrix([0, 0, 1, -2, 0, 0]).tolist() == [
        [0, -1, 0, -2], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]
    # PRPR joint 1: ω = (−1, 0, 0), q = (−2, 2, 0) → v = (0, 0, 2); [S1] as printed
    S1 = revolute_screw([-1, 0, 0], [-2, 2, 0])
    assert S1.tolist() == [-1, 0, 0, 0, 0, 2]
    assert twist_matrix(S1).tolist() == [[0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 2], [0, 0, 0, 0]]


def test_pitch_gives_v_equal_minus_omega_cross_q_plus_h_omega():
    S = revolute_screw([0, 0, 2], [1, 0, 0], pitch=0.5)
    w, q, h = np.array([0, 0, 1.0]), np.array([1.0, 0, 0]), 0.5
    assert np.allclose(S, np.r_[w, -np.cross(w, q) + h * w], atol=0)


@pytest.mark.parametrize("near", ["zero", "pi"])
def test_exp_log_round_trip_to_1e12(near):
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(2000):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        eps = 10 ** rng.uniform(-12, -2)
        theta = eps if near == "zero" else np.pi - eps
        R = exp_rotation(w, theta)
        T = np.eye(4)
        T[:3, :3] = R
        T[:3, 3] = rng.uniform(-2, 2, 3)
        S, t = log_transform(T)
        worst = max(worst, np.abs(exp_twist(S, t) - T).max())
        k, a = log_rotation(R)
        assert abs(a - theta) < 1e-12 and 0 <= a <= np.pi
    assert worst <= 1e-12


def test_log_at_exactly_pi_and_identity_and_translation():
    T = np.diag([1.0, -1.0, -1.0, 1.0])  # rotation by π about x
    S, t = log_transform(T)
    assert t == pytest.approx(np.pi) and np.allclose(np.abs(S[:3]), [1, 0, 0])
    assert np.abs(exp_twist(S, t) - T).max() < 1e-15
    S, t = log_transform(np.eye(4))
    assert t == 0 and not S.any()
    T = np.eye(4)
    T[:3, 3] = [0, 3, 4]
    S, t = log_transform(T)
    assert t == 5 and S.tolist() == [0, 0, 0, 0, 0.6, 0.8]


@settings(max_examples=300, deadline=None)
@given(seeds)
def test_adjoint_identities(seed):
    rng = np.random.default_rng(seed)
    T1, T2 = random_transform(rng, 5), random_transform(rng, 5)
    assert np.abs(adjoint(T1) @ adjoint(inverse_transform(T1)) - np.eye(6)).max() < 1e-12
    assert np.abs(adjoint(T1 @ T2) - adjoint(T1) @ adjoint(T2)).max() < 1e-11
    # [Ad_T V] = T [V] T⁻¹
    V = rng.normal(size=6)
    assert np.abs(twist_matrix(adjoint(T1) @ V) - T1 @ twist_matrix(V) @ inverse_transform(T1)).max() < 1e-11
    # power is frame-invariant: V_aᵀ F_a = V_bᵀ F_b with V_a = Ad_{T_ab} V_b, F_b = Ad_{T_ab}ᵀ F_a
    F_a = rng.normal(size=6)
    F_b = transform_wrench(T1, F_a)  # T1 = T_ab: pose of {b} in {a}
    assert abs((adjoint(T1) @ V) @ F_a - V @ F_b) < 1e-10


@settings(max_examples=300, deadline=None)
@given(seeds)
def test_log_exp_round_trip_property(seed):
    rng = np.random.default_rng(seed)
    T = random_transform(rng, 10)
    S, t = log_transform(T)
    assert np.abs(exp_twist(S, t) - T).max() < 1e-12
    assert abs(np.linalg.norm(S[:3]) - 1) < 1e-12 and 0 <= t <= np.pi + 1e-15
    V = twist_from_matrix(twist_matrix(S * t))
    assert np.allclose(V, S * t, atol=0)
    assert np.allclose(so3_to_vec(skew(S[:3])), S[:3], atol=0)


def test_exp_against_series_definition():
    # e^{[V]} by its power series, an independent route from Rodrigues
    rng = np.random.default_rng(3)
    for _ in range(50):
        V = rng.normal(size=6)
        A = twist_matrix(V)
        E, term = np.eye(4), np.eye(4)
        for k in range(1, 60):
            term = term @ A / k
            E = E + term
        assert np.abs(exp_twist(V, 1.0) - E).max() < 1e-10
