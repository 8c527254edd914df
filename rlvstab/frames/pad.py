"""Launch and recovery pad frames and the body's Euler angles, Eqs. (2)-(3) (Sec. II.A).

Pad frame L (or R): origin at the pad, ``k`` up along the ellipsoid normal, ``i``
horizontal at azimuth ``chi`` from North, ``j = k x i`` (``chi = 0``: North, West, Up).
Body attitude relative to the pad: ``C_b_l = R1(phi) @ R2(-theta) @ R3(psi)``.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.frames.earth import C_e_i, eci_to_ecef_state
from rlvstab.frames.rotations import dcm_to_quat, quat_to_dcm

__all__ = [
    "C_l_e", "C_ned_e", "pad_state", "pad_state_from_ecef", "C_b_l", "euler_from_C_b_l",
    "quat_b_i_from_pad_euler", "pad_euler_from_quat"
]


# ---------------------------------------------------------------------- pad frames
def C_l_e(latitude_rad: float, longitude_rad: float, azimuth_rad: float) -> np.ndarray:
    """DCM from ECEF to a launch- or recovery-pad frame (Sec. II.A, time-invariant).

    Rows are the pad axes in ECEF: ``i`` horizontal at azimuth ``chi`` from North
    (towards East), ``k`` up along the geodetic (ellipsoid) normal, ``j = k x i``;
    i.e. ``i = cos(chi) N + sin(chi) E``, ``j = sin(chi) N - cos(chi) E``, ``k = U``.

    Parameters
    ----------
    latitude_rad, longitude_rad : float
        Geodetic latitude and longitude of the pad, rad.
    azimuth_rad : float
        Azimuth ``chi`` of ``i`` from North, rad.

    Returns
    -------
    numpy.ndarray
        ``(3, 3)``; ``v_l = C_l_e @ v_e``.
    """
    sl, cl = math.sin(latitude_rad), math.cos(latitude_rad)
    so, co = math.sin(longitude_rad), math.cos(longitude_rad)
    sc, cc = math.sin(azimuth_rad), math.cos(azimuth_rad)
    north = np.array([-sl * co, -sl * so, cl])
    east = np.array([-so, co, 0.0])
    up = np.array([cl * co, cl * so, sl])
    return np.array([cc * north + sc * east, sc * north - cc * east, up])


def C_ned_e(latitude_rad, longitude_rad) -> np.ndarray:
    """DCM from ECEF to the local North-East-Down frame at a geodetic position.

    Equal to ``diag(1, -1, -1) @ C_l_e(lat, lon, 0)``.  Broadcasts over array inputs
    (``shape + (3, 3)``).
    """
    lat = np.asarray(latitude_rad, dtype=float)
    lon = np.asarray(longitude_rad, dtype=float)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    sl, cl, so, co = np.broadcast_arrays(sl, cl, so, co)
    z = np.zeros_like(sl)
    return np.stack([np.stack([-sl * co, -sl * so, cl], -1),
                     np.stack([-so, co, z], -1),
                     np.stack([-cl * co, -cl * so, -sl], -1)], -2)


def pad_state(r_i, v_i, t_s, C_l_e_mat, r_pad_e):
    """Position and velocity relative to an Earth-fixed pad frame, Eq. (2).

    ``r_l = C_l_e (C_e_i(t) r_i - r_pad_e)`` and ``v_l = C_l_e C_e_i(t) (v_i - Omega x
    r_i)``.  Eq. (2) as printed subtracts ``r_I(0)`` in ECI, which would make the pad
    frame drift with the Earth's rotation; the pad's ECEF position is used instead so
    that the frame is Earth-fixed (the two coincide at ``t = 0``).

    Parameters
    ----------
    r_i, v_i : array_like, shape (..., 3)
        ECI position (m) and velocity (m/s).
    t_s : float or array_like
        Time, s (broadcast against the leading axes).
    C_l_e_mat : numpy.ndarray, shape (3, 3)
        Pad DCM from :func:`C_l_e`.
    r_pad_e : array_like, shape (3,)
        Pad origin in ECEF, m.

    Returns
    -------
    r_l, v_l : numpy.ndarray
        Position (m) and Earth-relative velocity (m/s) in pad coordinates.
    """
    r_e, v_e = eci_to_ecef_state(r_i, v_i, t_s)
    return pad_state_from_ecef(r_e, v_e, C_l_e_mat, r_pad_e)


def pad_state_from_ecef(r_e, v_e, C_l_e_mat, r_pad_e):
    """Pad-frame position and velocity from ECEF position and Earth-relative velocity."""
    C = np.asarray(C_l_e_mat, dtype=float)
    d = np.asarray(r_e, dtype=float) - np.asarray(r_pad_e, dtype=float)
    return d @ C.T, np.asarray(v_e, dtype=float) @ C.T


# ------------------------------------------------------------------ Euler angles (pad)
def C_b_l(phi_rad, theta_rad, psi_rad) -> np.ndarray:
    """DCM from the pad frame to the body, ``R1(phi) @ R2(-theta) @ R3(psi)``.

    The body x axis expressed in L is ``[cos(theta)cos(psi), cos(theta)sin(psi),
    sin(theta)]``; at lift-off ``(phi, theta, psi) = (pi, pi/2, 0)`` gives the matrix of
    Eq. (3), ``[[0, 0, 1], [0, -1, 0], [1, 0, 0]]``.

    Parameters
    ----------
    phi_rad, theta_rad, psi_rad : float or array_like
        Roll, pitch and yaw of the body relative to the pad frame, rad (broadcast).

    Returns
    -------
    numpy.ndarray
        ``(3, 3)`` for scalars, ``broadcast_shape + (3, 3)`` for arrays.
    """
    if np.ndim(phi_rad) == 0 and np.ndim(theta_rad) == 0 and np.ndim(psi_rad) == 0:
        cf, sf = math.cos(phi_rad), math.sin(phi_rad)
        ct, st = math.cos(theta_rad), math.sin(theta_rad)
        cp, sp = math.cos(psi_rad), math.sin(psi_rad)
    else:
        phi, theta, psi = np.broadcast_arrays(np.asarray(phi_rad, dtype=float),
                                              np.asarray(theta_rad, dtype=float),
                                              np.asarray(psi_rad, dtype=float))
        cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
        cp, sp = np.cos(psi), np.sin(psi)
    # rows of R2(-theta) @ R3(psi), then R1(phi) mixes rows 1 and 2
    m0 = (ct * cp, ct * sp, st)
    m1 = (-sp, cp, 0.0 * cp)
    m2 = (-st * cp, -st * sp, ct)
    rows = (m0, tuple(cf * a + sf * b for a, b in zip(m1, m2)),
            tuple(-sf * a + cf * b for a, b in zip(m1, m2)))
    if np.ndim(cf) == 0:
        return np.array(rows, dtype=float)
    return np.stack([np.stack(r, -1) for r in rows], -2)


_GIMBAL_EPS = 1e-9


def euler_from_C_b_l(C):
    """Roll, pitch, yaw ``(phi, theta, psi)`` from ``C_b_l`` (inverse of :func:`C_b_l`).

    Branch: ``|psi| <= pi/2`` (the yaw is the small out-of-plane angle of the pitch plane
    ``i_L``-``k_L``), hence ``theta`` in ``(-pi, pi]`` so that the boost-back attitude
    ``theta = pi`` and base-first re-entry ``theta`` in ``(pi/2, pi)`` are represented as in
    the paper, and ``phi`` in ``(-pi, pi]``.  At gimbal lock (``cos(theta) = 0``, nose along
    ``k_L`` as at lift-off) roll and yaw are degenerate: ``psi = 0`` is returned and the
    whole rotation about the longitudinal axis is put in ``phi``.  Near the lock (nose
    within ~1e-4 rad of vertical) roll and yaw are individually ill-conditioned; only their
    combination is meaningful.

    Parameters
    ----------
    C : array_like, shape (3, 3) or (..., 3, 3)
        DCM from the pad frame to the body.

    Returns
    -------
    tuple
        ``(phi_rad, theta_rad, psi_rad)``, floats for one matrix, arrays otherwise.
    """
    C = np.asarray(C, dtype=float)
    if C.ndim == 2:
        c00, c01, c02 = float(C[0, 0]), float(C[0, 1]), float(C[0, 2])
        ct_abs = math.hypot(c00, c01)
        if ct_abs < _GIMBAL_EPS:
            theta = math.copysign(math.pi / 2, c02)
            # psi = 0: C[1] = [-sf st, cf, sf ct], C[2] = [-cf st, -sf, cf ct]
            phi = math.atan2(-float(C[2, 1]), float(C[1, 1]))
            return phi, theta, 0.0
        sgn = 1.0 if c00 >= 0.0 else -1.0
        theta = math.atan2(c02, sgn * ct_abs)
        psi = math.atan2(sgn * c01, sgn * c00)
        phi = math.atan2(sgn * float(C[1, 2]), sgn * float(C[2, 2]))
        return phi, theta, psi
    c00, c01, c02 = C[..., 0, 0], C[..., 0, 1], C[..., 0, 2]
    ct_abs = np.hypot(c00, c01)
    lock = ct_abs < _GIMBAL_EPS
    sgn = np.where(c00 >= 0.0, 1.0, -1.0)
    theta = np.where(lock, np.copysign(np.pi / 2, c02), np.arctan2(c02, sgn * ct_abs))
    psi = np.where(lock, 0.0, np.arctan2(sgn * c01, sgn * c00))
    phi = np.where(lock, np.arctan2(-C[..., 2, 1], C[..., 1, 1]),
                   np.arctan2(sgn * C[..., 1, 2], sgn * C[..., 2, 2]))
    return phi, theta, psi


def quat_b_i_from_pad_euler(phi_rad: float, theta_rad: float, psi_rad: float,
                            C_l_e_mat, t_s: float = 0.0) -> np.ndarray:
    """``q_b_i`` from roll/pitch/yaw relative to a pad: ``C_b_i = C_b_l C_l_e C_e_i(t)``.

    At lift-off ``(pi, pi/2, 0)`` and ``t = 0`` this is Eq. (3).
    """
    C = C_b_l(phi_rad, theta_rad, psi_rad) @ np.asarray(C_l_e_mat) @ C_e_i(t_s)
    return dcm_to_quat(C)


def pad_euler_from_quat(q_b_i, C_l_e_mat, t_s):
    """Roll/pitch/yaw ``(phi, theta, psi)`` relative to a pad from ``q_b_i`` at time ``t``.

    ``C_b_l = C_b_i C_e_i(t)^T C_l_e^T``; branch as :func:`euler_from_C_b_l`.  Accepts one
    quaternion ``(4,)`` and a scalar time, or ``(n, 4)`` quaternions and ``n`` times (then
    returns arrays).
    """
    q = np.asarray(q_b_i, dtype=float)
    Cle = np.asarray(C_l_e_mat, dtype=float)
    if q.ndim == 1:
        return euler_from_C_b_l(quat_to_dcm(q) @ C_e_i(t_s).T @ Cle.T)
    C = np.einsum("nij,nkj,lk->nil", quat_to_dcm(q),
                  C_e_i(np.broadcast_to(np.asarray(t_s, dtype=float), q.shape[:1])), Cle)
    return euler_from_C_b_l(C)
