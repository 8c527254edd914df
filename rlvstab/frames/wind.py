"""The velocity (air-relative) frame, Eq. (4), and the wind in ECEF, Eq. (6): the one owner.

The aerodynamic angles (Eqs. 12, 14) are :mod:`rlvstab.vehicle.angles`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "C_v_b", "wind_ecef"
]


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
