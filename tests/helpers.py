"""Random robots and poses for the tests (numpy Generators only), and the option sets every type is tried with."""

import numpy as np

from kinegrade import problems


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def random_transform(rng, scale=1.0):
    T = np.eye(4)
    T[:3, :3] = random_rotation(rng)
    T[:3, 3] = rng.uniform(-scale, scale, 3)
    return T


def random_robot(rng, n, prismatic_share=0.2, pitch=False):
    """(S, M, revolute mask): random axes through points in [-1, 1]^3."""
    cols, revolute = [], []
    for _ in range(n):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        if rng.random() < prismatic_share:
            cols.append(np.r_[0.0, 0.0, 0.0, w])
            revolute.append(False)
        else:
            q = rng.uniform(-1, 1, 3)
            h = rng.normal() if pitch and rng.random() < 0.3 else 0.0
            cols.append(np.r_[w, -np.cross(w, q) + h * w])
            revolute.append(h == 0.0)
    return np.array(cols).T, random_transform(rng), np.array(revolute)


def random_theta(rng, revolute):
    return np.where(revolute, rng.uniform(-np.pi, np.pi, len(revolute)), rng.uniform(-0.5, 0.5, len(revolute)))


def rotation_angle(R):
    """The angle of a rotation (independent of the library's log)."""
    return float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))


def rot_x(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x=0.0, z=0.0):
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def dh_fk(dh, q, joints, convention):
    """FK by elementary matrices (independent of reference.dh)."""
    T = np.eye(4)
    for (a, al, d, th), qi, k in zip(np.asarray(dh, float), q, joints):
        th, d = (th + qi, d) if k == "R" else (th, d + qi)
        if convention == "standard":
            T = T @ rot_z(th) @ trans(z=d) @ trans(x=a) @ rot_x(al)
        else:
            T = T @ rot_x(al) @ trans(x=a) @ rot_z(th) @ trans(z=d)
    return T


#: Extra option sets beyond one-at-a-time changes of each enumerated option.
EXTRA_SETS = {
    "matrix-log": [{"case": "near-pi", "hand": False}, {"case": "rotation", "hand": False}],
    "jacobian-space": [{"joints": "RRR"}, {"joints": "RRPR"}, {"robot": "general", "n": 6}, {"n": 6}],
    "jacobian-body": [{"n": 6}, {"robot": "general", "n": 6}],
    "twist-from-rates": [{"joints": "RRR"}, {"n": 6}],
    "poe-fk": [{"joints": "RRR"}, {"n": 6}],
    "poe-screws": [{"n": 6}],
    "ik-numerical": [{"n": 6}, {"robot": "general", "n": 6}, {"joints": "RRR"}],
    "ik-spherical-wrist": [{"robot": "random", "convention": "modified"}],
    "dh-fk": [{"robot": "puma-560", "convention": "standard"}, {"robot": "ur5", "convention": "modified"},
              {"robot": "scara", "convention": "modified"}, {"robot": "stanford", "convention": "modified"},
              {"robot": "planar-2r", "convention": "modified"}, {"robot": "planar-3r", "convention": "modified"}],
    "dh-jacobian": [{"robot": "puma-560", "convention": "standard"}, {"robot": "ur5", "convention": "modified"},
                    {"robot": "planar-2r", "convention": "modified"}, {"robot": "planar-3r", "convention": "modified"}],
    "dh-to-poe": [{"robot": "puma-560", "convention": "standard"}, {"robot": "planar-3r", "convention": "modified"},
                  {"robot": "planar-2r", "convention": "modified"}],
}


def option_sets(type_id) -> list:
    """The default options, each enumerated option's other values one at a time, and the extra sets."""
    out = [{}]
    for name, opt in problems.problem_type(type_id).options.items():
        for value in opt.choices or ():
            if value != opt.default:
                out.append({name: value})
    return out + [x for x in EXTRA_SETS.get(type_id, []) if x not in out]
