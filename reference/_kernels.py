"""Scalar kernels for single-configuration kinematics on plain Python floats.

A rigid transform is a 12-tuple ``(r00, r01, r02, r10, r11, r12, r20, r21, r22,
p0, p1, p2)`` (rotation row-major, then position). For one configuration these
run an order of magnitude faster than 4×4 numpy arithmetic, whose per-call
overhead dominates at this size. Inputs are assumed validated by the caller.
"""

from __future__ import annotations

from math import atan2, cos, sin, sqrt

import numpy as np

#: Rotation angle below which an exponential or logarithm is a pure translation.
#: Treating such a rotation as the identity changes the transform by < 1e-13.
TINY_ANGLE = 1e-13

IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)


def exp6(wx, wy, wz, vx, vy, vz, theta):
    """e^{[S]θ} for a screw S = (ω, v): Rodrigues for R, G(θ)v for p."""
    ax = wx * theta
    ay = wy * theta
    az = wz * theta
    ang = sqrt(ax * ax + ay * ay + az * az)
    if ang < TINY_ANGLE:
        return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, vx * theta, vy * theta, vz * theta)
    inv = 1.0 / ang
    kx = ax * inv
    ky = ay * inv
    kz = az * inv
    s = sin(ang)
    h = sin(0.5 * ang)
    c1 = 2.0 * h * h  # 1 - cos(ang), without cancellation
    xy = c1 * kx * ky
    xz = c1 * kx * kz
    yz = c1 * ky * kz
    f = theta * inv
    ux = vx * f
    uy = vy * f
    uz = vz * f
    cx = ky * uz - kz * uy
    cy = kz * ux - kx * uz
    cz = kx * uy - ky * ux
    d = kx * ux + ky * uy + kz * uz
    g = ang - s
    return (
        1.0 + c1 * (kx * kx - 1.0), xy - s * kz, xz + s * ky,
        xy + s * kz, 1.0 + c1 * (ky * ky - 1.0), yz - s * kx,
        xz - s * ky, yz + s * kx, 1.0 + c1 * (kz * kz - 1.0),
        ang * ux + c1 * cx + g * (kx * d - ux),
        ang * uy + c1 * cy + g * (ky * d - uy),
        ang * uz + c1 * cz + g * (kz * d - uz),
    )


def mul(A, B):
    """The product A·B of two transforms."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22, ax, ay, az = A
    b00, b01, b02, b10, b11, b12, b20, b21, b22, bx, by, bz = B
    return (
        a00 * b00 + a01 * b10 + a02 * b20,
        a00 * b01 + a01 * b11 + a02 * b21,
        a00 * b02 + a01 * b12 + a02 * b22,
        a10 * b00 + a11 * b10 + a12 * b20,
        a10 * b01 + a11 * b11 + a12 * b21,
        a10 * b02 + a11 * b12 + a12 * b22,
        a20 * b00 + a21 * b10 + a22 * b20,
        a20 * b01 + a21 * b11 + a22 * b21,
        a20 * b02 + a21 * b12 + a22 * b22,
        a00 * bx + a01 * by + a02 * bz + ax,
        a10 * bx + a11 * by + a12 * bz + ay,
        a20 * bx + a21 * by + a22 * bz + az,
    )


def inverse(A):
    """A⁻¹ = (Rᵀ, −Rᵀp)."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22, px, py, pz = A
    return (
        a00, a10, a20, a01, a11, a21, a02, a12, a22,
        -(a00 * px + a10 * py + a20 * pz),
        -(a01 * px + a11 * py + a21 * pz),
        -(a02 * px + a12 * py + a22 * pz),
    )


def adjoint_apply(A, wx, wy, wz, vx, vy, vz):
    """[Ad_A] (ω, v) = (Rω, p × Rω + Rv) as a 6-tuple."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22, px, py, pz = A
    rwx = a00 * wx + a01 * wy + a02 * wz
    rwy = a10 * wx + a11 * wy + a12 * wz
    rwz = a20 * wx + a21 * wy + a22 * wz
    return (
        rwx, rwy, rwz,
        py * rwz - pz * rwy + a00 * vx + a01 * vy + a02 * vz,
        pz * rwx - px * rwz + a10 * vx + a11 * vy + a12 * vz,
        px * rwy - py * rwx + a20 * vx + a21 * vy + a22 * vz,
    )


def from_matrix(T):
    """A 12-tuple from a validated 4×4 numpy array."""
    r = T.tolist()
    r0, r1, r2 = r[0], r[1], r[2]
    return (r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2], r0[3], r1[3], r2[3])


def to_rows(A):
    """A 12-tuple as nested lists of a 4×4 homogeneous matrix."""
    return [
        [A[0], A[1], A[2], A[9]],
        [A[3], A[4], A[5], A[10]],
        [A[6], A[7], A[8], A[11]],
        [0.0, 0.0, 0.0, 1.0],
    ]


def from_rows16(A):
    """A 12-tuple from 16 floats of a 4×4 matrix in row-major order."""
    return (A[0], A[1], A[2], A[4], A[5], A[6], A[8], A[9], A[10], A[3], A[7], A[11])


def to_array(A):
    """A 12-tuple as a 4×4 numpy array."""
    return np.array(
        (A[0], A[1], A[2], A[9], A[3], A[4], A[5], A[10], A[6], A[7], A[8], A[11],
         0.0, 0.0, 0.0, 1.0)
    ).reshape(4, 4)


def log_rotation(r00, r01, r02, r10, r11, r12, r20, r21, r22):
    """(k̂, θ) with R = e^{[k̂]θ}, θ ∈ [0, π]; k̂ = (0, 0, 0) when θ = 0.

    Near θ = 0 the axis comes from the skew part of R; for θ > π/2 from the
    symmetric part (R + Rᵀ = 2cosθ I + 2(1 − cosθ) k̂k̂ᵀ), with its sign taken
    from the skew part. θ is always atan2(sin θ, cos θ), never arccos.
    """
    sx = 0.5 * (r21 - r12)
    sy = 0.5 * (r02 - r20)
    sz = 0.5 * (r10 - r01)
    sin_t = sqrt(sx * sx + sy * sy + sz * sz)
    cos_t = 0.5 * (r00 + r11 + r22 - 1.0)
    theta = atan2(sin_t, cos_t)
    if theta < TINY_ANGLE:
        return (0.0, 0.0, 0.0), 0.0
    if cos_t > 0.0:
        inv = 1.0 / sin_t
        return (sx * inv, sy * inv, sz * inv), theta
    one_minus = 1.0 - cos_t
    # k̂k̂ᵀ = (R + Rᵀ − 2cosθ I) / (2(1 − cosθ)); take the largest diagonal's column.
    dxx = (r00 - cos_t) / one_minus
    dyy = (r11 - cos_t) / one_minus
    dzz = (r22 - cos_t) / one_minus
    if dxx >= dyy and dxx >= dzz:
        kx = sqrt(max(dxx, 0.0))
        ky = (r01 + r10) / (2.0 * one_minus * kx)
        kz = (r02 + r20) / (2.0 * one_minus * kx)
    elif dyy >= dzz:
        ky = sqrt(max(dyy, 0.0))
        kx = (r01 + r10) / (2.0 * one_minus * ky)
        kz = (r12 + r21) / (2.0 * one_minus * ky)
    else:
        kz = sqrt(max(dzz, 0.0))
        kx = (r02 + r20) / (2.0 * one_minus * kz)
        ky = (r12 + r21) / (2.0 * one_minus * kz)
    norm = sqrt(kx * kx + ky * ky + kz * kz)
    kx, ky, kz = kx / norm, ky / norm, kz / norm
    if kx * sx + ky * sy + kz * sz < 0.0:
        kx, ky, kz = -kx, -ky, -kz
    return (kx, ky, kz), theta


def log6(A):
    """(S, θ) with A = e^{[S]θ}: a 6-tuple unit screw and θ ≥ 0.

    For a pure translation S = (0, p/‖p‖) and θ = ‖p‖; for the identity S = 0, θ = 0.
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, px, py, pz = A
    (kx, ky, kz), theta = log_rotation(r00, r01, r02, r10, r11, r12, r20, r21, r22)
    if theta == 0.0:
        dist = sqrt(px * px + py * py + pz * pz)
        if dist == 0.0:
            return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.0
        return (0.0, 0.0, 0.0, px / dist, py / dist, pz / dist), dist
    # v = G⁻¹(θ) p,  G⁻¹ = I/θ − [k]/2 + (1/θ − cot(θ/2)/2) [k]²
    half = 0.5 * theta
    if theta < 1e-4:
        beta = theta / 12.0 + theta ** 3 / 720.0
    else:
        beta = 1.0 / theta - 0.5 * cos(half) / sin(half)
    cx = ky * pz - kz * py
    cy = kz * px - kx * pz
    cz = kx * py - ky * px
    d = kx * px + ky * py + kz * pz
    inv = 1.0 / theta
    return (
        kx, ky, kz,
        px * inv - 0.5 * cx + beta * (kx * d - px),
        py * inv - 0.5 * cy + beta * (ky * d - py),
        pz * inv - 0.5 * cz + beta * (kz * d - pz),
    ), theta


def twist_log6(A):
    """The twist V = Sθ (6-tuple) with A = e^{[V]}."""
    S, theta = log6(A)
    return tuple(x * theta for x in S)


def fk_space(screws, M, theta, sqrt=sqrt, sin=sin, cos=cos):
    """e^{[S1]θ1} ⋯ e^{[Sn]θn} M, as 16 floats of the 4×4 matrix (row-major).

    The rotation is accumulated as a unit quaternion (fewer operations than 3×3
    products) and converted once at the end; each joint's translation G(θ)v is
    rotated into place as it is met. Everything is inlined: this is the hot path.
    With w = ω/‖ω‖, u = v/‖ω‖ and the signed angle φ = ‖ω‖θ, a joint moves by
    e = φu + (1 − cos φ) w × u + (φ − sin φ)(w (w·u) − u) and turns by
    the quaternion (cos φ/2, sin φ/2 w).
    """
    qw, qx, qy, qz = 1.0, 0.0, 0.0, 0.0
    px = py = pz = 0.0
    first = True
    for (wx, wy, wz, vx, vy, vz), t in zip(screws, theta):
        n2 = wx * wx + wy * wy + wz * wz
        if n2 * t * t < TINY_ANGLE * TINY_ANGLE:
            ex, ey, ez = vx * t, vy * t, vz * t
            turn = False
        else:
            inv = 1.0 / sqrt(n2)
            wx *= inv
            wy *= inv
            wz *= inv
            vx *= inv
            vy *= inv
            vz *= inv
            phi = t / inv
            sh = sin(0.5 * phi)
            ch = cos(0.5 * phi)
            c1 = 2.0 * sh * sh
            g = phi - 2.0 * sh * ch
            d = g * (wx * vx + wy * vy + wz * vz)
            a = phi - g
            ex = a * vx + c1 * (wy * vz - wz * vy) + d * wx
            ey = a * vy + c1 * (wz * vx - wx * vz) + d * wy
            ez = a * vz + c1 * (wx * vy - wy * vx) + d * wz
            turn = True
        if first:  # the accumulated motion is still the identity
            px, py, pz = ex, ey, ez
            if turn:
                qw, qx, qy, qz = ch, sh * wx, sh * wy, sh * wz
            first = False
            continue
        # p += R(q) e   (t = 2 q×e, e' = e + w t + q×t)
        tx = 2.0 * (qy * ez - qz * ey)
        ty = 2.0 * (qz * ex - qx * ez)
        tz = 2.0 * (qx * ey - qy * ex)
        px += ex + qw * tx + qy * tz - qz * ty
        py += ey + qw * ty + qz * tx - qx * tz
        pz += ez + qw * tz + qx * ty - qy * tx
        if turn:
            bx, by, bz = sh * wx, sh * wy, sh * wz
            qw, qx, qy, qz = (
                qw * ch - qx * bx - qy * by - qz * bz,
                qw * bx + qx * ch + qy * bz - qz * by,
                qw * by - qx * bz + qy * ch + qz * bx,
                qw * bz + qx * by - qy * bx + qz * ch,
            )
    norm = 2.0 / (qw * qw + qx * qx + qy * qy + qz * qz)
    xx, yy, zz = qx * qx * norm, qy * qy * norm, qz * qz * norm
    xy, xz, yz = qx * qy * norm, qx * qz * norm, qy * qz * norm
    wx_, wy_, wz_ = qw * qx * norm, qw * qy * norm, qw * qz * norm
    a00, a01, a02 = 1.0 - yy - zz, xy - wz_, xz + wy_
    a10, a11, a12 = xy + wz_, 1.0 - xx - zz, yz - wx_
    a20, a21, a22 = xz - wy_, yz + wx_, 1.0 - xx - yy
    b00, b01, b02, b10, b11, b12, b20, b21, b22, bx, by, bz = M
    # 4×4 row-major, ready for numpy
    return (
        a00 * b00 + a01 * b10 + a02 * b20, a00 * b01 + a01 * b11 + a02 * b21,
        a00 * b02 + a01 * b12 + a02 * b22, a00 * bx + a01 * by + a02 * bz + px,
        a10 * b00 + a11 * b10 + a12 * b20, a10 * b01 + a11 * b11 + a12 * b21,
        a10 * b02 + a11 * b12 + a12 * b22, a10 * bx + a11 * by + a12 * bz + py,
        a20 * b00 + a21 * b10 + a22 * b20, a20 * b01 + a21 * b11 + a22 * b21,
        a20 * b02 + a21 * b12 + a22 * b22, a20 * bx + a21 * by + a22 * bz + pz,
        0.0, 0.0, 0.0, 1.0,
    )


def fk_body(screws, M, theta):
    """M e^{[B1]θ1} ⋯ e^{[Bn]θn}."""
    T = M
    for s, t in zip(screws, theta):
        T = mul(T, exp6(s[0], s[1], s[2], s[3], s[4], s[5], t))
    return T


def jacobian_space_columns(screws, theta):
    """Columns of J_s: J1 = S1, Ji = [Ad_{e^{[S1]θ1}⋯e^{[S_{i−1}]θ_{i−1}}}] Si (the columns only)."""
    cols = [tuple(screws[0])]
    T = None
    for i in range(1, len(screws)):
        s = screws[i - 1]
        E = exp6(s[0], s[1], s[2], s[3], s[4], s[5], theta[i - 1])
        T = E if T is None else mul(T, E)
        si = screws[i]
        cols.append(adjoint_apply(T, si[0], si[1], si[2], si[3], si[4], si[5]))
    return cols


def fk_jacobian_body(screws, M, theta):
    """(T_sb, columns of J_b) from body screws in one pass.

    J_bn = Bn, J_bi = [Ad_{e^{−[Bn]θn}⋯e^{−[B_{i+1}]θ_{i+1}}}] Bi.
    """
    n = len(screws)
    E = [exp6(s[0], s[1], s[2], s[3], s[4], s[5], t) for s, t in zip(screws, theta)]
    T = M
    for Ei in E:
        T = mul(T, Ei)
    cols = [None] * n
    cols[n - 1] = tuple(screws[n - 1])
    A = None
    for i in range(n - 2, -1, -1):
        Einv = inverse(E[i + 1])
        A = Einv if A is None else mul(A, Einv)
        s = screws[i]
        cols[i] = adjoint_apply(A, s[0], s[1], s[2], s[3], s[4], s[5])
    return T, cols
