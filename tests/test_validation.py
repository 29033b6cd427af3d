"""Bad input: a ValueError that names the argument, what it got and what was expected."""

import re

import numpy as np
import pytest

from kinegrade import reference as ref

S2 = np.array([[0, 0], [0, 0], [1, 1], [0, 0], [0, -1], [0, 0]], float)
M = np.eye(4)
BAD_M = np.eye(4)
BAD_M[3] = [0, 0, 1, 1]
SHEARED = np.eye(4)
SHEARED[0, 1] = 0.3
MIRROR = np.diag([1.0, 1, -1, 1])
NAN_THETA = [0.1, np.nan]

CASES = [
    (ref.fk_space, (S2, M, [0.1]), "theta", "2 joint values"),
    (ref.fk_space, (S2, M, NAN_THETA), "theta", "finite"),
    (ref.fk_space, (S2, BAD_M, [0, 0]), "M", r"bottom row .* \[0, 0, 0, 1\]"),
    (ref.fk_space, (S2, SHEARED, [0, 0]), "M", "not orthonormal"),
    (ref.fk_space, (S2, MIRROR, [0, 0]), "M", "determinant"),
    (ref.fk_space, (S2[:5], M, [0, 0]), "S", r"6×n"),
    (ref.fk_space, (2 * S2, M, [0, 0]), "S", "column 1 is not a unit screw"),
    (ref.fk_space, ([["a"] * 2] * 6, M, [0, 0]), "S", "numbers"),
    (ref.jacobian_body, (S2, "zero"), "theta", "numbers"),
    (ref.exp_twist, ([1, 2, 3], 0.1), "S", "length 6"),
    (ref.log_transform, (BAD_M,), "T", "bottom row"),
    (ref.adjoint, (np.eye(3),), "T", "4×4"),
    (ref.revolute_screw, ([0, 0, 0], [1, 2, 3]), "axis", "non-zero"),
    (ref.DHChain, ([[0, 0, 0, 0]], "RR", "standard"), "joints", "1 letters"),
    (ref.DHChain, ([[0, 0, 0, 0]], "X", "standard"), "joints", "R .*revolute"),
    (ref.DHChain, ([[0, 0, 0, 0]], "R", "craig"), "convention", "'standard'"),
    (ref.DHChain, ([[0, 0, 0]], "R", "standard"), "dh", r"n×4"),
    (ref.DHChain, ([[0, 0, 0, 0]], "R", "standard", np.eye(3)), "tool", "4×4"),
    (ref.fk_dh, (ref.DHChain([[0, 0, 0, 0]], "R", "standard"), [0, 1]), "q", "1 joint value"),
    (ref.fk_dh, ([[0, 0, 0, 0]], [0]), "chain", "DHChain"),
    (ref.ik_body, (S2, M, M, [0, 0], -1.0), "eomg", "positive"),
    (ref.ik_body, (S2, M, M, [0, 0], 1e-3, 1e-3, 2.5), "max_iterations", "non-negative integer"),
    (ref.solve_ik, (S2, M, M), None, None),
    (ref.ik_planar_2r, (-1, 1, 0, 0), "l1", "positive"),
    (ref.joint_rates, (np.eye(2), [1, 2, 3]), "V", "2 components"),
    (ref.max_tip_speed, (np.eye(2), [1, -1], [1, 0]), "limits", "positive"),
    (ref.max_tip_speed, (np.eye(2), 1, [1, 0], "fastest"), "mode", "'component' or 'pure'"),
    (ref.ik_spherical_wrist, (ref.DHChain(np.zeros((5, 4)), "RRRRR", "modified"), np.eye(4)), "chain", "six-joint"),
]


@pytest.mark.parametrize("func, args, argname, expected", CASES, ids=lambda x: getattr(x, "__name__", None))
def test_bad_input_names_the_argument(func, args, argname, expected):
    if argname is None:
        func(*args)  # a valid call in the list keeps the table honest
        return
    with pytest.raises(ValueError) as info:
        func(*args)
    message = str(info.value)
    assert message.startswith(argname + ":"), message
    assert __import__("re").search(expected, message), message


def test_solve_ik_rejects_a_legacy_random_state():
    with pytest.raises(ValueError, match="rng: expected a numpy.random.Generator"):
        ref.solve_ik(S2, M, M, rng=np.random.RandomState(0))


def test_the_old_dh_argument_order_still_works_for_one_release_and_warns():
    dh = [[1, 0, 0, 0], [1, 0, 0, 0]]
    chain = ref.DHChain(dh, "RR", "standard")
    with pytest.warns(DeprecationWarning, match="DHChain"):
        old = ref.fk_dh(dh, [0.3, 0.4], "RR", "standard")
    assert np.array_equal(old, ref.fk_dh(chain, [0.3, 0.4]))
    with pytest.warns(DeprecationWarning):
        S, B, M = ref.dh_to_poe(dh, "RR", "standard")
    assert np.array_equal(M, ref.dh_to_poe(chain)[2])
    with pytest.raises(ValueError, match="extra arguments"):
        ref.fk_dh(chain, [0, 0], "RR", "standard")


def test_a_spec_s_late_policy_is_checked_with_the_value_named():
    import datetime as dt

    from kinegrade.problems.spec import spec_from_dict

    base = {"title": "L", "secret": "late-secret-1", "problems": [{"type": "screw-axis"}]}
    due = dt.datetime(2026, 10, 1, 23, 59, tzinfo=dt.timezone(dt.timedelta(hours=-4)))  # TOML's own datetime
    assert spec_from_dict(base | {"late": {"due": due, "max_days": 2}}).late == {"due": "2026-10-01T23:59:00-04:00",
                                                                                 "penalty_per_day": 0.1, "max_days": 2}
    for late, said in [({"due": "2026-10-01T23:59"}, "has no UTC offset"), ({"penalty_per_day": 0.1}, "late.due is required"),
                       ({"due": "2026-10-01T23:59Z", "penalty_per_day": 1.5}, "late.penalty_per_day: expected a share"),
                       ({"due": "2026-10-01T23:59Z", "max_days": 2.5}, "late.max_days: expected a whole number"),
                       ({"due": "soon"}, "expected an ISO 8601 time"), ({"due": "2026-10-01T23:59Z", "grace": 1}, "unknown key 'grace'")]:
        with pytest.raises(ValueError, match=re.escape(said)):
            spec_from_dict(base | {"late": late})
