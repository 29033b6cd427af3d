"""Inverse kinematics helpers for the course workbooks: IKinBody and IKinSpace.

Newton-Raphson iterations on the product of exponentials, as in Modern Robotics:

    IKinBody(Blist, M, T, thetalist0, eomg, ev)  -> (thetalist, success)
    IKinSpace(Slist, M, T, thetalist0, eomg, ev) -> (thetalist, success)

Blist/Slist are 6×n screw axes [ω; v], one column per joint; M is the home pose;
T the desired pose T_sd; eomg, ev the tolerances on the angular and linear parts
of the error twist. At most 20 iterations. ``success`` is True when the final
error twist is within both tolerances. ``thetalist`` has shape (n,); PrairieLearn
and the grader expect a column: thetalist.reshape((-1, 1)).
"""

import numpy as np
from scipy.linalg import expm, logm

MAX_ITERATIONS = 20


def _twist_matrix(V):
    w, v = V[:3], V[3:]
    return np.array([[0, -w[2], w[1], v[0]], [w[2], 0, -w[0], v[1]], [-w[1], w[0], 0, v[2]], [0, 0, 0, 0]], dtype=float)


def _adjoint(T):
    R, p = T[:3, :3], T[:3, 3]
    P = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    A = np.zeros((6, 6))
    A[:3, :3], A[3:, 3:], A[3:, :3] = R, R, P @ R
    return A


def _log_twist(T):
    L = np.real(logm(T))
    return np.array([L[2, 1], L[0, 2], L[1, 0], L[0, 3], L[1, 3], L[2, 3]])


def _fk(screws, M, theta, body):
    T = np.eye(4)
    for i in range(screws.shape[1]):
        T = T @ expm(_twist_matrix(screws[:, i]) * theta[i])
    return M @ T if body else T @ M


def _jacobian(screws, theta, body):
    n = screws.shape[1]
    J = np.zeros((6, n))
    T = np.eye(4)
    order = range(n - 1, -1, -1) if body else range(n)
    for i in order:
        J[:, i] = _adjoint(T) @ screws[:, i]
        T = T @ expm(_twist_matrix(screws[:, i]) * (-theta[i] if body else theta[i]))
    return J


def _solve(screws, M, T, thetalist0, eomg, ev, body):
    screws = np.asarray(screws, dtype=float)
    theta = np.array(thetalist0, dtype=float).reshape(-1)
    for i in range(MAX_ITERATIONS + 1):
        T_sb = _fk(screws, M, theta, body)
        V = _log_twist(np.linalg.inv(T_sb) @ T)
        if not body:
            V = _adjoint(T_sb) @ V
        done = np.linalg.norm(V[:3]) <= eomg and np.linalg.norm(V[3:]) <= ev
        if done or i == MAX_ITERATIONS:
            return theta, bool(done)
        theta = theta + np.linalg.pinv(_jacobian(screws, theta, body)) @ V


def IKinBody(Blist, M, T, thetalist0, eomg, ev):
    """Newton-Raphson IK with the body twist V_b = log(T_sb⁻¹ T_sd)."""
    return _solve(Blist, np.asarray(M, float), np.asarray(T, float), thetalist0, eomg, ev, body=True)


def IKinSpace(Slist, M, T, thetalist0, eomg, ev):
    """Newton-Raphson IK with the space twist V_s = [Ad_T_sb] V_b."""
    return _solve(Slist, np.asarray(M, float), np.asarray(T, float), thetalist0, eomg, ev, body=False)
