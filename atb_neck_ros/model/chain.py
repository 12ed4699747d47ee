"""The planar (sagittal x–z) three-segment chain, written once (docs/design.md §4).

Generalised coordinates q = (s, θ1, θ2): slip of C7–T1 along the torso −z (compression
positive), neck pitch at C7–T1, head pitch at the occipital condyle (OC). The torso (the driven
segment) carries the drive IMU: its specific force f_T and its pitch rate Ω, both in the
torso's own frame. In that frame every body feels the apparent gravity −f_T and, when the torso
rotates, the frame forces of a rotating frame, so

    M(q)·q̈ + h(q, q̇) = Σ_i J_iᵀ(−m_i·f_T) + Q_frame(q, q̇, Ω, Ω̇) + Q_joint.

With R(φ)(x, z) = (x cos φ + z sin φ, −x sin φ + z cos φ) and P(x, z) = (z, −x)
(so dR(φ)v/dφ = P·R(φ)v, and P·P = −1): p1 = (0, −s), neck CG r_N = p1 + u, OC = p1 + w, head
CG r_H = OC + v, u = R(θ1)r_N, w = R(θ1)r_12, v = R(θ1+θ2)r_H. The Jacobians are
J_N = [(0,−1), Pu, 0], J_H = [(0,−1), P(w+v), Pv], and J̇q̇ = −u·θ̇1² (neck), −w·θ̇1² − v·φ̇²
(head), φ = θ1+θ2. A point r of the torso frame accelerates, beyond r̈ and the frame origin's
acceleration, by Ω̇·P·r + 2Ω·P·ṙ − Ω²·r (Euler, Coriolis, centripetal), and each body's absolute
angular acceleration gains Ω̇; Q_frame is minus their virtual work. Ω = Ω̇ = 0 skips them, so a
non-rotating drive gives the non-rotating equations to the last bit.

Every function here is scalar code over a flat parameter vector ``P`` (layout below, filled by
``kernel.pack``): the Python path calls it with ``P`` a tuple, the compiled kernel compiles
these same functions (numba), so there is one definition of the equations of motion.
"""

from __future__ import annotations

import math

import numpy as np

# Layout of the parameter vector's chain block (the rest: kernel.py, the effects' laws)
(MN, IN_, MH, IH, UX, UZ, WX, WZ, VX, VZ, IX, IZ,   # segments (helmet mass folded in)
 FREE0, FREE1, FREE2) = range(15)                 # 1.0 = coordinate free


def pack_chain(seg, free) -> list:
    """The chain's block of the parameter vector (chain.MN .. chain.FREE2)."""
    P = [seg.neck_mass, seg.neck_inertia, seg.head_mass, seg.head_inertia,
         *seg.c7t1_to_neck_cg, *seg.c7t1_to_oc, *seg.oc_to_head_cg, *seg.oc_to_head_imu,
         0.0, 0.0, 0.0]
    for i in free:
        P[FREE0 + i] = 1.0
    return [float(v) for v in P]


def rotate(phi, x, z):
    """R(φ)·(x, z): rotation about +y (positive φ tips +z toward +x, flexion); scalars or
    arrays alike."""
    c, s = np.cos(phi), np.sin(phi)
    return x * c + z * s, -x * s + z * c


def pitch_quaternion(phi):
    """(x, y, z, w) of the rotation φ about +y (the orientation a pitch angle gives an IMU
    message): a scalar φ gives floats (math, for the node's per-sample path), an array of φ
    arrays, the constant components staying 0.0."""
    if isinstance(phi, np.ndarray):
        return 0.0, np.sin(0.5 * phi), 0.0, np.cos(0.5 * phi)
    return 0.0, math.sin(0.5 * phi), 0.0, math.cos(0.5 * phi)


def pitch_of_quaternion(quat) -> np.ndarray:
    """The pitch about y (rad) of quaternions (x, y, z, w) [n × 4] that rotate about y only:
    the inverse of :func:`pitch_quaternion`."""
    q = np.asarray(quat, float)
    return 2.0 * np.arctan2(q[:, 1], q[:, 3])


def to_body(phi, x, z):
    """Seat-frame vector expressed in a body frame pitched by φ: R(−φ)·(x, z); scalars or
    arrays alike."""
    c, s = np.cos(phi), np.sin(phi)
    return x * c - z * s, x * s + z * c


def chain(P, th1, th2, w1, wp, fx, fz):
    """Mass matrix, velocity terms and apparent-gravity forces at one state (θ̇1 = w1, φ̇ = wp,
    f_T = (fx, fz)): (M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2, wx, wz, vx, vz),
    with (wx, wz) C7–T1 → OC and (vx, vz) OC → head CG in the torso frame."""
    mN, iN, mH, iH = P[MN], P[IN_], P[MH], P[IH]
    # cos 0 = 1, sin 0 = 0 exactly: locked angles skip the trigonometry, same numbers
    c1, s1 = (1.0, 0.0) if th1 == 0.0 else (math.cos(th1), math.sin(th1))
    ux, uz = P[UX] * c1 + P[UZ] * s1, -P[UX] * s1 + P[UZ] * c1
    wx, wz = P[WX] * c1 + P[WZ] * s1, -P[WX] * s1 + P[WZ] * c1
    ph = th1 + th2
    cp, sp = (1.0, 0.0) if ph == 0.0 else (math.cos(ph), math.sin(ph))
    vx, vz = P[VX] * cp + P[VZ] * sp, -P[VX] * sp + P[VZ] * cp
    ax, az = wx + vx, wz + vz                      # C7-T1 -> head CG
    M00 = mN + mH
    M01 = mN * ux + mH * ax
    M02 = mH * vx
    M11 = mN * (ux * ux + uz * uz) + mH * (ax * ax + az * az) + iN + iH
    M12 = mH * (ax * vx + az * vz) + iH
    M22 = mH * (vx * vx + vz * vz) + iH
    c = wx * vz - wz * vx
    w1s, wps = w1 * w1, wp * wp
    h0 = mN * uz * w1s + mH * (wz * w1s + vz * wps)
    h1 = -mH * c * (w1s - wps)
    h2 = -mH * c * w1s
    g0 = (mN + mH) * fz
    g1 = -mN * (uz * fx - ux * fz) - mH * (az * fx - ax * fz)
    g2 = -mH * (vz * fx - vx * fz)
    return M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2, wx, wz, vx, vz


def frame_acceleration(rx, rz, vx, vz, om, omd):
    """Acceleration a point of the rotating torso frame gains (torso axes): Ω̇·P·r + 2Ω·P·ṙ −
    Ω²·r for position r and velocity ṙ relative to that frame."""
    o2 = om * om
    return (omd * rz + 2.0 * om * vz - o2 * rx,
            -omd * rx - 2.0 * om * vx - o2 * rz)


def frame_forces(P, s, th1, sd, w1, wp, wx, wz, vx, vz, om, omd):
    """Q_frame: the generalised forces of the rotating torso frame (Euler, Coriolis,
    centripetal and the bodies' Ω̇·I), for (wx, wz), (vx, vz) from :func:`chain`."""
    if om == 0.0 and omd == 0.0:
        return 0.0, 0.0, 0.0
    mN, mH = P[MN], P[MH]
    c1, s1 = (1.0, 0.0) if th1 == 0.0 else (math.cos(th1), math.sin(th1))
    ux, uz = P[UX] * c1 + P[UZ] * s1, -P[UX] * s1 + P[UZ] * c1
    ax, az = wx + vx, wz + vz
    # neck CG: r = (ux, uz − s), ṙ = (0, −ṡ) + P·u·θ̇1; head CG: r = (ax, az − s),
    # ṙ = (0, −ṡ) + P·w·θ̇1 + P·v·φ̇
    nx, nz = frame_acceleration(ux, uz - s, uz * w1, -sd - ux * w1, om, omd)
    hx, hz = frame_acceleration(ax, az - s, wz * w1 + vz * wp, -sd - wx * w1 - vx * wp,
                                om, omd)
    # −Σ m_i J_iᵀ e_i with the Jacobian columns (0,−1), P·u | P·(w+v), P·v
    q0 = mN * nz + mH * hz
    q1 = -mN * (uz * nx - ux * nz) - mH * (az * hx - ax * hz) - (P[IN_] + P[IH]) * omd
    q2 = -mH * (vz * hx - vx * hz) - P[IH] * omd
    return q0, q1, q2


def solve(P, M00, M01, M02, M11, M12, M22, b0, b1, b2):
    """The free block of M·a = b (P[FREE0..2] mark the free coordinates); locked ones get 0."""
    f0, f1, f2 = P[FREE0] > 0.0, P[FREE1] > 0.0, P[FREE2] > 0.0
    n = int(f0) + int(f1) + int(f2)
    if n == 0:
        return 0.0, 0.0, 0.0
    if n == 1:
        if f0:
            return b0 / M00, 0.0, 0.0
        if f1:
            return 0.0, b1 / M11, 0.0
        return 0.0, 0.0, b2 / M22
    if n == 2:
        if f0 and f1:
            a, d, bb, bi, bj = M00, M11, M01, b0, b1
        elif f0:
            a, d, bb, bi, bj = M00, M22, M02, b0, b2
        else:
            a, d, bb, bi, bj = M11, M22, M12, b1, b2
        det = a * d - bb * bb
        xi = (d * bi - bb * bj) / det
        xj = (a * bj - bb * bi) / det
        if f0 and f1:
            return xi, xj, 0.0
        if f0:
            return xi, 0.0, xj
        return 0.0, xi, xj
    # 3x3 symmetric, Cramer's rule via cofactors
    c00 = M11 * M22 - M12 * M12
    c01 = M02 * M12 - M01 * M22
    c02 = M01 * M12 - M02 * M11
    c11 = M00 * M22 - M02 * M02
    c12 = M01 * M02 - M00 * M12
    c22 = M00 * M11 - M01 * M01
    det = M00 * c00 + M01 * c01 + M02 * c02
    return ((c00 * b0 + c01 * b1 + c02 * b2) / det,
            (c01 * b0 + c11 * b1 + c12 * b2) / det,
            (c02 * b0 + c12 * b1 + c22 * b2) / det)


def accelerations(P, q0, q1, q2, v0, v1, v2, fTx, fTz, om, omd, Q0, Q1, Q2):
    """q̈ at one state under the torso drive (f_T, Ω, Ω̇) and joint forces Q, with the chain
    terms: (a0, a1, a2, M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2, wx, wz, vx, vz),
    g including Q_frame."""
    wp = v1 + v2
    (M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2, wx, wz, vx,
     vz) = chain(P, q1, q2, v1, wp, fTx, fTz)
    r0, r1, r2 = frame_forces(P, q0, q1, v0, v1, wp, wx, wz, vx, vz, om, omd)
    g0, g1, g2 = g0 + r0, g1 + r1, g2 + r2
    a0, a1, a2 = solve(P, M00, M01, M02, M11, M12, M22, g0 + Q0 - h0, g1 + Q1 - h1,
                       g2 + Q2 - h2)
    return (a0, a1, a2, M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2,
            wx, wz, vx, vz)


def output_row(P, t, q0, q1, q2, v0, v1, v2, fTx, fTz, om, omd, beta, Q0, Q1, Q2,
               torso_dz, act, row):
    """One output row (``simulator.OUTPUT_FIELDS`` order) into ``row``: joint loads, the head
    IMU's specific force and the upper-neck load in the head frame, displacements, the head's
    pitch and rate in the seat frame (β + φ, Ω + φ̇)."""
    (a0, a1, a2, M00, M01, M02, M11, M12, M22, h0, h1, h2, g0, g1, g2,
     wx, wz, vx, vz) = accelerations(P, q0, q1, q2, v0, v1, v2, fTx, fTz, om, omd, Q0, Q1, Q2)
    wp = v1 + v2
    # generalised force each joint transmits (the law, or the constraint when locked)
    j0 = M00 * a0 + M01 * a1 + M02 * a2 + h0 - g0
    j1 = M01 * a0 + M11 * a1 + M12 * a2 + h1 - g1
    j2 = M02 * a0 + M12 * a1 + M22 * a2 + h2 - g2
    phi, phi_dd = q1 + q2, a1 + a2
    w1s, wps = v1 * v1, wp * wp
    c, s = (1.0, 0.0) if phi == 0.0 else (math.cos(phi), math.sin(phi))
    ix, iz = P[IX] * c + P[IZ] * s, -P[IX] * s + P[IZ] * c
    # acceleration relative to the torso of the points OC + (ix, iz), OC + (vx, vz)
    ax = wz * a1 + iz * phi_dd - wx * w1s - ix * wps
    az = -a0 - wx * a1 - ix * phi_dd - wz * w1s - iz * wps
    cx = wz * a1 + vz * phi_dd - wx * w1s - vx * wps
    cz = -a0 - wx * a1 - vx * phi_dd - wz * w1s - vz * wps
    if om != 0.0 or omd != 0.0:
        ex, ez = frame_acceleration(wx + ix, wz + iz - q0, wz * v1 + iz * wp,
                                    -v0 - wx * v1 - ix * wp, om, omd)
        ax, az = ax + ex, az + ez
        ex, ez = frame_acceleration(wx + vx, wz + vz - q0, wz * v1 + vz * wp,
                                    -v0 - wx * v1 - vx * wp, om, omd)
        cx, cz = cx + ex, cz + ez
    mH = P[MH]
    Fx, Fz = mH * (fTx + cx), mH * (fTz + cz)          # neck on head, torso frame
    M_nh = P[IH] * (phi_dd + omd) + (vz * Fx - vx * Fz)
    hx, hz = fTx + ax, fTz + az
    nx, nz = -Fx, -Fz
    row[0], row[1], row[2], row[3] = t, q0, v0, -j0
    row[4], row[5], row[6], row[7], row[8], row[9] = q1, v1, j1, q2, v2, j2
    row[10], row[11] = beta + phi, om + wp
    row[12], row[13] = hx * c - hz * s, hx * s + hz * c
    row[14], row[15] = nx * c - nz * s, nx * s + nz * c
    row[16], row[17], row[18] = -M_nh, fTx, fTz
    row[19] = wx + ix - P[WX] - P[IX]
    row[20] = -q0 + wz + iz - P[WZ] - P[IZ]
    row[21], row[22], row[23] = torso_dz, act, beta


def mask_target_z(head_dz, head_pitch, offset=None):
    """Vertical displacement (m, torso frame) of the mask fiducial from model outputs: the head
    IMU point's plus the pitch of the mask offset (flexion moves a forward point down)."""
    from .segments import IMU_TO_MASK_TARGET
    mx, mz = offset or IMU_TO_MASK_TARGET
    return head_dz + (-mx * np.sin(head_pitch) + mz * np.cos(head_pitch) - mz)
