"""Random robots and poses for the tests (numpy Generators only)."""

import numpy as np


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
