"""The velocity (air-relative) frame, Eq. (4), and the wind in ECEF, Eq. (6): the one owner.

The aerodynamic angles (Eqs. 12, 14) are :mod:`rlvstab.vehicle.angles`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["C_v_b", "wind_basis_ecef", "wind_ecef", "wind_ecef_scalar"]


# ------------------------------------------------------------- velocity frame, wind
def C_v_b(alpha_rad: float, beta_rad: float) -> np.ndarray:
    """DCM from body to velocity reference frame, Eq. (4): ``v_v = C_v_b @ v_b``.

    Its first row is the unit air-relative velocity in body axes,
    ``[cos(a)cos(b), sin(b), sin(a)cos(b)]``.  Eq. (15) uses the transpose.
    """
    ca, sa = math.cos(alpha_rad), math.sin(alpha_rad)
    cb, sb = math.cos(beta_rad), math.sin(beta_rad)
    return np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0.0, ca]])


def wind_basis_ecef(C_e_l_mat, azimuth_rad: float) -> tuple[tuple, tuple]:
    """ECEF directions of a unit wind towards North and towards East, Eq. (6).

    The columns of ``C_e_l [[cos chi, sin chi], [sin chi, -cos chi], [0, 0]]``: with them
    Eq. (6) is ``w_e = w_N n_e + w_E e_e`` (:func:`wind_ecef`, :func:`wind_ecef_scalar`).
    Computed once per flight; plain floats for the hot path.

    Parameters
    ----------
    C_e_l_mat : array_like, shape (3, 3)
        DCM from the pad frame to ECEF (``C_l_e(...).T``).
    azimuth_rad : float
        Pad azimuth ``chi`` used to build the pad frame, rad.

    Returns
    -------
    (n_e, e_e) : tuple of two 3-tuples of float
        ECEF vectors of 1 m/s towards North and 1 m/s towards East.
    """
    cc, sc = math.cos(azimuth_rad), math.sin(azimuth_rad)
    C = np.asarray(C_e_l_mat, dtype=float)
    n_e = tuple(float(v) for v in C @ np.array([cc, sc, 0.0]))
    e_e = tuple(float(v) for v in C @ np.array([sc, -cc, 0.0]))
    return n_e, e_e


def wind_ecef_scalar(w_north: float, w_east: float, basis) -> tuple[float, float, float]:
    """Eq. (6) on plain floats: ``w_N n_e + w_E e_e`` with ``basis`` of :func:`wind_basis_ecef`.

    Returns
    -------
    tuple of 3 floats
        Wind velocity in ECEF, m/s.
    """
    (nx, ny, nz), (ex, ey, ez) = basis
    return (w_north * nx + w_east * ex, w_north * ny + w_east * ey, w_north * nz + w_east * ez)


def wind_ecef(w_north, w_east, C_e_l_mat, azimuth_rad: float) -> np.ndarray:
    """Wind (air-mass velocity) in ECEF from its North/East components, Eq. (6).

    ``w_l = [[cos chi, sin chi], [sin chi, -cos chi], [0, 0]] @ [w_N, w_E]`` and
    ``w_e = C_e_l @ w_l``, evaluated as ``w_N n_e + w_E e_e`` with the directions of
    :func:`wind_basis_ecef` (the same numbers as :func:`wind_ecef_scalar`).  The components
    are the velocity the air moves *towards* (a wind "from the west" has ``w_east > 0``).

    Parameters
    ----------
    w_north, w_east : float or array_like
        Wind velocity components towards North and East, m/s.
    C_e_l_mat, azimuth_rad
        Pad frame to ECEF DCM and pad azimuth, as in :func:`wind_basis_ecef`.

    Returns
    -------
    numpy.ndarray
        Wind velocity in ECEF, m/s, shape ``broadcast_shape + (3,)``.
    """
    n_e, e_e = wind_basis_ecef(C_e_l_mat, azimuth_rad)
    wn, we = np.broadcast_arrays(np.asarray(w_north, dtype=float),
                                 np.asarray(w_east, dtype=float))
    return wn[..., None] * np.asarray(n_e) + we[..., None] * np.asarray(e_e)
