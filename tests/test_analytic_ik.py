"""Analytic IK: every branch reproduces the pose, and the branch counts are right."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade.reference import DHChain, fk_dh, ik_planar_2r, ik_planar_3r, ik_spherical_wrist, wrap_angle

PUMA = np.array([[0, 0, 0, 0], [0, -np.pi / 2, 0, 0], [0.4318, 0, 0.15005, 0],
                 [0.0203, -np.pi / 2, 0.4318, 0], [0, np.pi / 2, 0, 0], [0, -np.pi / 2, 0, 0]])


def _tip_2r(l1, l2, q):
    return np.array([l1 * np.cos(q[0]) + l2 * np.cos(q[0] + q[1]), l1 * np.sin(q[0]) + l2 * np.sin(q[0] + q[1])])


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_planar_2r_branches(seed):
    rng = np.random.default_rng(seed)
    l1, l2 = rng.uniform(0.2, 2, 2)
    q = rng.uniform(-np.pi, np.pi, 2)
    x, y = _tip_2r(l1, l2, q)
    sols = ik_planar_2r(l1, l2, x, y)
    for s in sols:
        assert np.abs(_tip_2r(l1, l2, s) - [x, y]).max() < 1e-9
    assert any(np.abs(wrap_angle(s - q)).max() < 1e-7 for s in sols)
    if abs(np.sin(q[1])) > 1e-3:
        assert len(sols) == 2


def test_planar_2r_zero_one_two_solutions():
    assert ik_planar_2r(1, 1, 2.5, 0) == []  # outside
    assert ik_planar_2r(2, 0.5, 0.2, 0.2) == []  # inside the hole
    one = ik_planar_2r(1, 1, 2, 0)  # fully stretched
    assert len(one) == 1 and np.allclose(one[0], [0, 0])
    assert len(ik_planar_2r(1, 1, 1, 1)) == 2


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_planar_3r(seed):
    rng = np.random.default_rng(seed)
    l = rng.uniform(0.2, 2, 3)
    q = rng.uniform(-np.pi, np.pi, 3)
    dh = np.array([[l[0], 0, 0, 0], [l[1], 0, 0, 0], [l[2], 0, 0, 0]])
    T = fk_dh(DHChain(dh, "RRR", "standard"), q)
    phi = q.sum()
    sols = ik_planar_3r(*l, T[0, 3], T[1, 3], phi)
    assert any(np.abs(wrap_angle(s - q)).max() < 1e-7 for s in sols)
    for s in sols:
        assert np.abs(fk_dh(DHChain(dh, "RRR", "standard"), s) - T).max() < 1e-9


def test_puma_has_eight_distinct_branches_that_match_the_slides():
    rng = np.random.default_rng(31)
    a2, a3, d3, d4 = 0.4318, 0.0203, 0.15005, 0.4318
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        T = fk_dh(DHChain(PUMA, "RRRRRR", "modified"), q)
        sols = ik_spherical_wrist(DHChain(PUMA, "RRRRRR", "modified"), T)
        assert len(sols) == 8
        for s in sols:
            assert np.abs(fk_dh(DHChain(PUMA, "RRRRRR", "modified"), s) - T).max() < 1e-9
        assert any(np.abs(wrap_angle(s - q)).max() < 1e-7 for s in sols)
        for i in range(8):
            for j in range(i):
                assert np.abs(wrap_angle(sols[i] - sols[j])).max() > 1e-6
        # the slides' closed forms (seed 004) for θ1 and θ3, each two-valued
        px, py, pz = T[:3, 3]
        root = np.sqrt(px**2 + py**2 - d3**2)
        theta1 = {round(float(wrap_angle(np.arctan2(py, px) - np.arctan2(d3, sgn * root))), 9) for sgn in (1, -1)}
        K = (px**2 + py**2 + pz**2 - a2**2 - a3**2 - d3**2 - d4**2) / (2 * a2)
        r3 = np.sqrt(a3**2 + d4**2 - K**2)
        theta3 = {round(float(wrap_angle(np.arctan2(a3, d4) - np.arctan2(K, sgn * r3))), 9) for sgn in (1, -1)}
        assert {round(float(s[0]), 9) for s in sols} == theta1
        assert {round(float(s[2]), 9) for s in sols} == theta3


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_spherical_wrist_arms(convention):
    rng = np.random.default_rng(32)
    for _ in range(150):
        dh = rng.normal(size=(6, 4))
        dh[:, 1] = rng.choice([np.pi / 2, -np.pi / 2, 0.7], 6)
        if convention == "modified":
            dh[4, 0] = dh[5, 0] = dh[4, 2] = 0
        else:
            dh[3, 0] = dh[4, 0] = dh[4, 2] = 0
        q = rng.uniform(-np.pi, np.pi, 6)
        T = fk_dh(DHChain(dh, "RRRRRR", convention), q)
        sols = ik_spherical_wrist(DHChain(dh, "RRRRRR", convention), T)
        assert any(np.abs(wrap_angle(s - q)).max() < 1e-6 for s in sols)
        assert len(sols) % 2 == 0 and len(sols) <= 8
        for s in sols:
            assert np.abs(fk_dh(DHChain(dh, "RRRRRR", convention), s) - T).max() < 1e-8


def test_unreachable_and_non_spherical():
    T = np.eye(4)
    T[:3, 3] = [5, 0, 0]
    assert ik_spherical_wrist(DHChain(PUMA, "RRRRRR", "modified"), T) == []
    bent = PUMA.copy()
    bent[4, 0] = 0.1
    with pytest.raises(ValueError, match="spherical wrist"):
        ik_spherical_wrist(DHChain(bent, "RRRRRR", "modified"), np.eye(4))
    planar = PUMA.copy()
    planar[1, 1] = planar[2, 1] = 0
    with pytest.raises(ValueError, match="parallel"):
        ik_spherical_wrist(DHChain(planar, "RRRRRR", "modified"), np.eye(4))


def test_wrist_singular_target_returns_a_valid_representative():
    q = np.array([0.3, -0.5, 0.2, 0.0, 0.0, 0.4])  # θ5 = 0: axes 4 and 6 line up
    T = fk_dh(DHChain(PUMA, "RRRRRR", "modified"), q)
    sols = ik_spherical_wrist(DHChain(PUMA, "RRRRRR", "modified"), T)
    assert sols
    for s in sols:
        assert np.abs(fk_dh(DHChain(PUMA, "RRRRRR", "modified"), s) - T).max() < 1e-9


def test_a_target_on_the_workspace_edge_gets_its_one_solution_exactly():
    """CI's 500-seed run: a 3R wrist point on the 2R edge, off by float noise, gave θ2 = 3e-8 (√ of the noise)."""
    rng = np.random.default_rng(5)
    for _ in range(200):
        l1, l2 = rng.uniform(0.5, 2.0, 2)
        a = rng.uniform(-np.pi, np.pi)
        for r in (l1 + l2, abs(l1 - l2)):
            x, y = r * np.cos(a), r * np.sin(a)  # on the edge, up to rounding
            sols = ik_planar_2r(l1, l2, x, y)
            assert len(sols) == 1 and sols[0][1] in (0.0, np.pi)
            t1, t2 = sols[0]
            tip = np.array([l1 * np.cos(t1) + l2 * np.cos(t1 + t2), l1 * np.sin(t1) + l2 * np.sin(t1 + t2)])
            assert np.abs(tip - [x, y]).max() < 1e-12
    sols = ik_planar_3r(1.0, 1.5, 2.0, -2.0, 2.5, np.pi)  # CI's seed: the wrist point (0, 2.5), 2.5 from the base
    assert len(sols) == 1 and sols[0][1] == 0.0
