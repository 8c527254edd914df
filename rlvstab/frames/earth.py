"""The Earth: WGS-84 constants, geodetic <-> ECEF and ECI <-> ECEF, Eq. (1) (Sec. II.A).

ECI is aligned with ECEF at ``t = 0`` (``C_e_i(0) = I``) and ECEF turns about the polar
axis at :data:`OMEGA_EARTH_RADPS`, Eq. (1).  numpy versions for analysis, ``*_scalar``
versions on plain floats for the hot path.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "WGS84_A_M", "WGS84_F", "WGS84_B_M", "WGS84_E2", "WGS84_EP2", "OMEGA_EARTH_RADPS",
    "geodetic_to_ecef", "geodetic_to_ecef_scalar", "ecef_to_geodetic",
    "ecef_to_geodetic_scalar", "geodetic_altitude_scalar", "C_e_i", "eci_to_ecef",
    "ecef_to_eci", "eci_to_ecef_state", "ecef_to_eci_state", "eci_to_ecef_scalar",
    "ecef_to_eci_scalar"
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
