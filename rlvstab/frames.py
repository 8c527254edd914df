"""Reference frames and rotations (paper Sec. II.A, Eqs. 1-4, 6, 9, 12, 14).

Conventions (see ``notes/CONTRACT.md``):

* ``C_b_i`` maps ECI coordinates to body coordinates, ``v_b = C_b_i @ v_i`` (the paper's
  :math:`C_{q_B^I}`); in general ``C_x_y`` maps frame-``y`` coordinates to frame ``x``.
* Quaternions are scalar-last ``[q1, q2, q3, q4]`` (``q4`` scalar), Eq. (9); the DCM of a
  quaternion is Shuster's attitude matrix, for which Eq. (9) is exactly the kinematics
  ``dC_b_i/dt = -[w_b x] C_b_i``.
* ECI is aligned with ECEF at ``t = 0`` (``C_e_i(0) = I``), Eq. (1).
* Pad frame L (or R): origin at the pad, ``k`` up along the ellipsoid normal, ``i``
  horizontal at azimuth ``chi`` from North, ``j = k x i`` (``chi = 0``: North, West, Up).
* Body attitude relative to the pad: ``C_b_l = R1(phi) @ R2(-theta) @ R3(psi)``.

Passive (coordinate) elementary rotations are used throughout, e.g.
``R3(a) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]``.

Functions come in two flavours: numpy versions (broadcasting over leading axes where it
is natural) for analysis, and ``*_scalar`` versions taking and returning plain Python
floats (``math`` only) for the simulation hot path.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "WGS84_A_M", "WGS84_F", "WGS84_B_M", "WGS84_E2", "WGS84_EP2", "OMEGA_EARTH_RADPS",
    "rot1", "rot2", "rot3", "skew",
    "geodetic_to_ecef", "ecef_to_geodetic", "geodetic_to_ecef_scalar",
    "ecef_to_geodetic_scalar", "geodetic_altitude_scalar",
    "C_e_i", "eci_to_ecef", "ecef_to_eci", "eci_to_ecef_state", "ecef_to_eci_state",
    "eci_to_ecef_scalar", "ecef_to_eci_scalar",
    "C_l_e", "C_ned_e", "pad_state", "pad_state_from_ecef",
    "C_b_l", "euler_from_C_b_l",
    "quat_to_dcm", "quat_to_dcm_scalar", "dcm_to_quat", "quat_multiply", "quat_conjugate",
    "quat_normalise",
    "quat_derivative", "quat_derivative_scalar", "quat_rotate_i_to_b_scalar",
    "quat_rotate_b_to_i_scalar",
    "quat_b_i_from_pad_euler", "pad_euler_from_quat",
    "C_v_b", "wind_ecef",
]

# --------------------------------------------------------------------------- constants
#: WGS-84 semi-major axis, m.
WGS84_A_M = 6378137.0
#: WGS-84 flattening.
WGS84_F = 1.0 / 298.257223563
#: WGS-84 semi-minor axis, m.
WGS84_B_M = WGS84_A_M * (1.0 - WGS84_F)
#: First eccentricity squared.
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
#: Second eccentricity squared.
WGS84_EP2 = WGS84_E2 / (1.0 - WGS84_E2)
#: Earth rotation rate (WGS-84), rad/s.
OMEGA_EARTH_RADPS = 7.292115e-5


# ------------------------------------------------------------------ elementary rotations
def rot1(a: float) -> np.ndarray:
    """Passive rotation about axis 1 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])


def rot2(a: float) -> np.ndarray:
    """Passive rotation about axis 2 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot3(a: float) -> np.ndarray:
    """Passive rotation about axis 3 by angle ``a`` (rad)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(v) -> np.ndarray:
    """Cross-product matrix ``[v x]`` such that ``skew(v) @ u == cross(v, u)``."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


# ------------------------------------------------------------------ geodetic <-> ECEF
def geodetic_to_ecef(latitude_rad, longitude_rad, altitude_m) -> np.ndarray:
    """Geodetic coordinates on the WGS-84 ellipsoid to ECEF position.

    Parameters
    ----------
    latitude_rad, longitude_rad, altitude_m : float or array_like
        Geodetic latitude, longitude (rad) and height above the ellipsoid (m); broadcast.

    Returns
    -------
    numpy.ndarray
        ECEF position, m, shape ``broadcast_shape + (3,)``.
    """
    lat = np.asarray(latitude_rad, dtype=float)
    lon = np.asarray(longitude_rad, dtype=float)
    h = np.asarray(altitude_m, dtype=float)
    sl, cl = np.sin(lat), np.cos(lat)
    n = WGS84_A_M / np.sqrt(1.0 - WGS84_E2 * sl * sl)
    x = (n + h) * cl * np.cos(lon)
    y = (n + h) * cl * np.sin(lon)
    z = (n * (1.0 - WGS84_E2) + h) * sl
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1)


def geodetic_to_ecef_scalar(latitude_rad: float, longitude_rad: float,
                            altitude_m: float) -> tuple[float, float, float]:
    """Scalar (``math``) version of :func:`geodetic_to_ecef`, returns ``(x, y, z)`` m."""
    sl = math.sin(latitude_rad)
    cl = math.cos(latitude_rad)
    n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * sl * sl)
    r = (n + altitude_m) * cl
    return (r * math.cos(longitude_rad), r * math.sin(longitude_rad),
            (n * (1.0 - WGS84_E2) + altitude_m) * sl)


_N_BOWRING = 3  # iterations; 2 already give < 0.1 mm for |h| < 1000 km (see tests)


def ecef_to_geodetic(r_ecef_m):
    """ECEF position to geodetic latitude, longitude and height (WGS-84).

    Bowring's iteration on the parametric latitude (three iterations, converged to
    machine precision for heights from -100 km to beyond geostationary orbit), with the
    height computed by the form ``h = p cos(lat) + z sin(lat) - a sqrt(1 - e^2 sin^2 lat)``
    which is well conditioned at the poles and the equator alike.

    Parameters
    ----------
    r_ecef_m : array_like, shape (..., 3)
        ECEF position, m.

    Returns
    -------
    latitude_rad, longitude_rad, altitude_m : numpy.ndarray or float
        Geodetic latitude in [-pi/2, pi/2], longitude in (-pi, pi], height, m.
    """
    r = np.asarray(r_ecef_m, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    a, b, e2, ep2 = WGS84_A_M, WGS84_B_M, WGS84_E2, WGS84_EP2
    beta = np.arctan2(a * z, b * p)
    for _ in range(_N_BOWRING):
        sb, cb = np.sin(beta), np.cos(beta)
        lat = np.arctan2(z + ep2 * b * sb ** 3, p - e2 * a * cb ** 3)
        beta = np.arctan2((1.0 - WGS84_F) * np.sin(lat), np.cos(lat))
    sl, cl = np.sin(lat), np.cos(lat)
    h = p * cl + z * sl - a * np.sqrt(1.0 - e2 * sl * sl)
    if np.ndim(h) == 0:
        return float(lat), float(lon), float(h)
    return lat, lon, h


def ecef_to_geodetic_scalar(x: float, y: float, z: float,
                            iterations: int = 2) -> tuple[float, float, float]:
    """Scalar (``math``) version of :func:`ecef_to_geodetic`.

    Parameters
    ----------
    x, y, z : float
        ECEF position, m.
    iterations : int
        Bowring iterations; 2 (default) give a height error < 0.1 mm for heights below
        1000 km, 3 reach machine precision.

    Returns
    -------
    tuple of float
        ``(latitude_rad, longitude_rad, altitude_m)``.
    """
    a, b, e2, ep2 = WGS84_A_M, WGS84_B_M, WGS84_E2, WGS84_EP2
    p = math.hypot(x, y)
    beta = math.atan2(a * z, b * p)
    lat = beta
    for _ in range(iterations):
        sb = math.sin(beta)
        cb = math.cos(beta)
        lat = math.atan2(z + ep2 * b * sb * sb * sb, p - e2 * a * cb * cb * cb)
        beta = math.atan2((1.0 - WGS84_F) * math.sin(lat), math.cos(lat))
    sl = math.sin(lat)
    h = p * math.cos(lat) + z * sl - a * math.sqrt(1.0 - e2 * sl * sl)
    return lat, math.atan2(y, x), h


def geodetic_altitude_scalar(x: float, y: float, z: float) -> float:
    """Height above the WGS-84 ellipsoid of an ECEF point, m (hot-path helper)."""
    return ecef_to_geodetic_scalar(x, y, z)[2]


# -------------------------------------------------------------------- ECI <-> ECEF
def C_e_i(t_s) -> np.ndarray:
    """DCM from ECI to ECEF, Eq. (1), with ``C_e_i(0) = I``.

    Parameters
    ----------
    t_s : float or array_like
        Time since the epoch at which ECI and ECEF coincide, s.

    Returns
    -------
    numpy.ndarray
        ``(3, 3)`` for a scalar time, ``shape(t) + (3, 3)`` otherwise.
    """
    ang = OMEGA_EARTH_RADPS * np.asarray(t_s, dtype=float)
    c, s = np.cos(ang), np.sin(ang)
    o, z = np.ones_like(c), np.zeros_like(c)
    return np.stack([np.stack([c, s, z], -1), np.stack([-s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def eci_to_ecef(r_i, t_s) -> np.ndarray:
    """Rotate ECI coordinates to ECEF, ``r_e = C_e_i(t) r_i`` (vectors ``(..., 3)``)."""
    r = np.asarray(r_i, dtype=float)
    ang = OMEGA_EARTH_RADPS * np.asarray(t_s, dtype=float)
    c, s = np.cos(ang), np.sin(ang)
    return np.stack(np.broadcast_arrays(c * r[..., 0] + s * r[..., 1],
                                        -s * r[..., 0] + c * r[..., 1], r[..., 2]), -1)


def ecef_to_eci(r_e, t_s) -> np.ndarray:
    """Rotate ECEF coordinates to ECI, ``r_i = C_e_i(t)^T r_e`` (vectors ``(..., 3)``)."""
    return eci_to_ecef(r_e, -np.asarray(t_s, dtype=float))


def eci_to_ecef_state(r_i, v_i, t_s):
    """ECI position/velocity to ECEF position and Earth-relative velocity.

    ``r_e = C_e_i r_i``, ``v_e = C_e_i (v_i - Omega x r_i)`` (the bracket of Eq. 2).

    Returns
    -------
    r_e, v_e : numpy.ndarray
        ECEF position (m) and Earth-relative velocity in ECEF coordinates (m/s).
    """
    r = np.asarray(r_i, dtype=float)
    v = np.asarray(v_i, dtype=float)
    w = OMEGA_EARTH_RADPS
    v_rel = np.stack([v[..., 0] + w * r[..., 1], v[..., 1] - w * r[..., 0], v[..., 2]], -1)
    return eci_to_ecef(r, t_s), eci_to_ecef(v_rel, t_s)


def ecef_to_eci_state(r_e, v_e, t_s):
    """Inverse of :func:`eci_to_ecef_state`: ``v_i = C_i_e v_e + Omega x r_i``."""
    r_i = ecef_to_eci(r_e, t_s)
    v = ecef_to_eci(v_e, t_s)
    w = OMEGA_EARTH_RADPS
    v_i = np.stack([v[..., 0] - w * r_i[..., 1], v[..., 1] + w * r_i[..., 0], v[..., 2]], -1)
    return r_i, v_i


def eci_to_ecef_scalar(t_s: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Scalar rotation ECI -> ECEF of Eq. (1), returns ``(x_e, y_e, z_e)``."""
    ang = OMEGA_EARTH_RADPS * t_s
    c = math.cos(ang)
    s = math.sin(ang)
    return c * x + s * y, -s * x + c * y, z


def ecef_to_eci_scalar(t_s: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Scalar rotation ECEF -> ECI (transpose of Eq. 1), returns ``(x_i, y_i, z_i)``."""
    ang = OMEGA_EARTH_RADPS * t_s
    c = math.cos(ang)
    s = math.sin(ang)
    return c * x - s * y, s * x + c * y, z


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


# ---------------------------------------------------------------------- quaternions
def quat_to_dcm(q) -> np.ndarray:
    """DCM ``C_b_i`` of a scalar-last unit quaternion ``q_b_i`` (Shuster attitude matrix).

    ``C = (q4^2 - e.e) I + 2 e e^T - 2 q4 [e x]`` with ``e = q[:3]``; consistent with the
    kinematics of Eq. (9).  Broadcasts over leading axes (``(..., 4) -> (..., 3, 3)``).
    The input is not normalised.
    """
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2 * (q1 * q2 + q3 * q4),
                  2 * (q1 * q3 - q2 * q4)], -1),
        np.stack([2 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4,
                  2 * (q2 * q3 + q1 * q4)], -1),
        np.stack([2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4),
                  -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4], -1),
    ], -2)


def quat_to_dcm_scalar(q1: float, q2: float, q3: float, q4: float) -> tuple:
    """Plain-float :func:`quat_to_dcm`: the nine elements of ``C_b_i``, row by row.

    Returns
    -------
    tuple of float
        ``(c00, c01, c02, c10, c11, c12, c20, c21, c22)``.
    """
    return (q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4, 2.0 * (q1 * q2 + q3 * q4),
            2.0 * (q1 * q3 - q2 * q4),
            2.0 * (q1 * q2 - q3 * q4), -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4,
            2.0 * (q2 * q3 + q1 * q4),
            2.0 * (q1 * q3 + q2 * q4), 2.0 * (q2 * q3 - q1 * q4),
            -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4)


def dcm_to_quat(C) -> np.ndarray:
    """Scalar-last quaternion of a DCM (Shepperd's method, robust for any rotation).

    Picks the largest of ``q4^2, q1^2, q2^2, q3^2`` (from the trace and diagonal) to
    divide by, so no branch loses precision.  Returns the representative with ``q4 >= 0``.
    Broadcasts over leading axes (``(..., 3, 3) -> (..., 4)``).
    """
    C = np.asarray(C, dtype=float)
    c00, c11, c22 = C[..., 0, 0], C[..., 1, 1], C[..., 2, 2]
    tr = c00 + c11 + c22
    d12, d20, d01 = C[..., 1, 2] - C[..., 2, 1], C[..., 2, 0] - C[..., 0, 2], \
        C[..., 0, 1] - C[..., 1, 0]
    s01, s02, s12 = C[..., 0, 1] + C[..., 1, 0], C[..., 0, 2] + C[..., 2, 0], \
        C[..., 1, 2] + C[..., 2, 1]
    cand = np.stack([1 + 2 * c00 - tr, 1 + 2 * c11 - tr, 1 + 2 * c22 - tr, 1 + tr], -1)
    k = np.argmax(cand, axis=-1)
    big = 0.5 * np.sqrt(np.maximum(np.take_along_axis(cand, k[..., None], -1)[..., 0], 0.0))
    f = 0.25 / big
    q_k0 = np.stack([big, s01 * f, s02 * f, d12 * f], -1)
    q_k1 = np.stack([s01 * f, big, s12 * f, d20 * f], -1)
    q_k2 = np.stack([s02 * f, s12 * f, big, d01 * f], -1)
    q_k3 = np.stack([d12 * f, d20 * f, d01 * f, big], -1)
    kk = k[..., None]
    q = np.where(kk == 0, q_k0, np.where(kk == 1, q_k1, np.where(kk == 2, q_k2, q_k3)))
    q = np.where(q[..., 3:4] < 0.0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_multiply(q, p) -> np.ndarray:
    """Quaternion product ``q (x) p`` such that ``quat_to_dcm(q (x) p) = C(q) @ C(p)``.

    So for ``q = q_c_b`` and ``p = q_b_a`` the product is ``q_c_a`` (successive frame
    rotations compose like the DCMs).  ``q (x) p = [q4 p_v + p4 q_v - q_v x p_v,
    q4 p4 - q_v . p_v]``.  Broadcasts over leading axes.
    """
    q = np.asarray(q, dtype=float)
    p = np.asarray(p, dtype=float)
    qv, q4 = q[..., :3], q[..., 3:4]
    pv, p4 = p[..., :3], p[..., 3:4]
    vec = q4 * pv + p4 * qv - np.cross(qv, pv)
    sc = q4 * p4 - np.sum(qv * pv, axis=-1, keepdims=True)
    return np.concatenate([vec, sc], axis=-1)


def quat_conjugate(q) -> np.ndarray:
    """Conjugate (inverse of a unit quaternion): ``C(q*) = C(q)^T``."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def quat_normalise(q) -> np.ndarray:
    """Unit quaternion in the direction of ``q`` (broadcasts over leading axes)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_derivative(q, w_b) -> np.ndarray:
    """Quaternion kinematics, Eq. (9): ``dq/dt = 1/2 Xi(q) w_b``.

    ``Xi(q) = [[q4, -q3, q2], [q3, q4, -q1], [-q2, q1, q4], [-q1, -q2, -q3]]``.

    Parameters
    ----------
    q : array_like, shape (4,)
        ``q_b_i``, scalar last.
    w_b : array_like, shape (3,)
        Body angular velocity relative to ECI, in body axes, rad/s.

    Returns
    -------
    numpy.ndarray
        ``dq/dt``, shape (4,).
    """
    q1, q2, q3, q4 = (float(v) for v in q)
    return np.array(quat_derivative_scalar(q1, q2, q3, q4, float(w_b[0]), float(w_b[1]),
                                           float(w_b[2])))


def quat_derivative_scalar(q1: float, q2: float, q3: float, q4: float,
                           wx: float, wy: float, wz: float
                           ) -> tuple[float, float, float, float]:
    """Scalar version of :func:`quat_derivative` (Eq. 9), returns ``(dq1, .., dq4)``."""
    return (0.5 * (q4 * wx - q3 * wy + q2 * wz),
            0.5 * (q3 * wx + q4 * wy - q1 * wz),
            0.5 * (-q2 * wx + q1 * wy + q4 * wz),
            0.5 * (-q1 * wx - q2 * wy - q3 * wz))


def quat_rotate_i_to_b_scalar(q1: float, q2: float, q3: float, q4: float,
                              x: float, y: float, z: float) -> tuple[float, float, float]:
    """``C_b_i(q) @ [x, y, z]`` with floats (unit ``q`` assumed)."""
    return ((q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4) * x + 2 * (q1 * q2 + q3 * q4) * y
            + 2 * (q1 * q3 - q2 * q4) * z,
            2 * (q1 * q2 - q3 * q4) * x + (-q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4) * y
            + 2 * (q2 * q3 + q1 * q4) * z,
            2 * (q1 * q3 + q2 * q4) * x + 2 * (q2 * q3 - q1 * q4) * y
            + (-q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4) * z)


def quat_rotate_b_to_i_scalar(q1: float, q2: float, q3: float, q4: float,
                              x: float, y: float, z: float) -> tuple[float, float, float]:
    """``C_b_i(q)^T @ [x, y, z]`` with floats (unit ``q`` assumed)."""
    return quat_rotate_i_to_b_scalar(-q1, -q2, -q3, q4, x, y, z)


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


# ------------------------------------------------------------- velocity frame, wind
def C_v_b(alpha_rad: float, beta_rad: float) -> np.ndarray:
    """DCM from body to velocity reference frame, Eq. (4): ``v_v = C_v_b @ v_b``.

    Its first row is the unit air-relative velocity in body axes,
    ``[cos(a)cos(b), sin(b), sin(a)cos(b)]``.  Eq. (15) uses the transpose.
    """
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    cb, sb = math.cos(beta_rad), math.sin(beta_rad)
    return np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0.0, ca]])


def wind_ecef(w_north, w_east, C_e_l_mat, azimuth_rad: float) -> np.ndarray:
    """Wind (air-mass velocity) in ECEF from its North/East components, Eq. (6).

    ``w_l = [[cos chi, sin chi], [sin chi, -cos chi], [0, 0]] @ [w_N, w_E]`` and
    ``w_e = C_e_l @ w_l``.  The components are the velocity the air moves *towards*
    (a wind "from the west" has ``w_east > 0``).

    Parameters
    ----------
    w_north, w_east : float or array_like
        Wind velocity components towards North and East, m/s.
    C_e_l_mat : array_like, shape (3, 3)
        DCM from the pad frame to ECEF (``C_l_e(...).T``).
    azimuth_rad : float
        Pad azimuth ``chi`` used to build the pad frame, rad.

    Returns
    -------
    numpy.ndarray
        Wind velocity in ECEF, m/s, shape ``broadcast_shape + (3,)``.
    """
    cc, sc = math.cos(azimuth_rad), math.sin(azimuth_rad)
    wn = np.asarray(w_north, dtype=float)
    we = np.asarray(w_east, dtype=float)
    wn, we = np.broadcast_arrays(wn, we)
    w_l = np.stack([cc * wn + sc * we, sc * wn - cc * we, np.zeros_like(wn)], -1)
    return w_l @ np.asarray(C_e_l_mat, dtype=float).T
