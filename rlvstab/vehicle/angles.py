"""Aerodynamic angles from the body-axis air velocity, Eqs. (12) and (14): the one owner.

With the body-frame air-relative velocity ``v_air = (v_x, v_y, v_z)`` (Eq. 11)::

    alpha     = atan2(v_z, v_x)                  in (-pi, pi]      (Eq. 12)
    beta      = asin(v_y / |v_air|)              in [-pi/2, pi/2]  (Eq. 12)
    alpha_eff = arccos(cos(alpha) cos(beta))     in [0, pi]        (Eq. 14)
              = atan2(sqrt(v_y^2 + v_z^2), v_x)

``alpha_eff`` is always evaluated in the ``atan2`` form: ``arccos`` loses about half the
digits near 0 and near pi (base-first flight, ``alpha_eff = pi - eps``), ``atan2`` keeps
them.  All angles are zero at zero air speed.

:func:`aero_angles` is the scalar form for the hot path (plain floats in and out);
:func:`aero_angles_array` is the same expression on numpy arrays (``(..., 3)``);
:func:`alpha_eff_from_angles` is Eq. (14) for callers that hold (alpha, beta) rather than
the velocity (the direction ``(cos a cos b, sin b, sin a cos b)`` put through the same
``atan2`` form).  :func:`alpha_first_quadrant` reduces alpha_eff to the first quadrant for
the load indicator Q alpha (Sec. II.C).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["aero_angles", "aero_angles_array", "alpha_eff_from_angles", "alpha_first_quadrant"]


def aero_angles(vx: float, vy: float, vz: float) -> tuple[float, float, float]:
    """Angle of attack, sideslip and effective angle of attack, Eqs. (12) and (14) (scalar).

    Parameters
    ----------
    vx, vy, vz : float
        Body-frame air-relative velocity v_air (Eq. 11), m/s.

    Returns
    -------
    alpha_rad, beta_rad, alpha_eff_rad : float
        ``alpha = atan2(v_z, v_x)``, ``beta = asin(v_y/|v|)`` and
        ``alpha_eff = atan2(sqrt(v_y^2 + v_z^2), v_x)`` (Eq. 14 in the form that stays
        precise near 0 and pi).  All zero at zero speed.
    """
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed == 0.0:
        return 0.0, 0.0, 0.0
    s = vy / speed
    if s > 1.0:
        s = 1.0
    elif s < -1.0:
        s = -1.0
    return (math.atan2(vz, vx), math.asin(s),
            math.atan2(math.sqrt(vy * vy + vz * vz), vx))


def aero_angles_array(v_air_b) -> tuple:
    """Vectorised :func:`aero_angles`: the same expressions over ``v_air_b[..., 0:3]``.

    Parameters
    ----------
    v_air_b : array_like, shape (..., 3)
        Body-frame air-relative velocities, m/s.

    Returns
    -------
    alpha_rad, beta_rad, alpha_eff_rad : numpy.ndarray (or float for a single vector)
        Eqs. (12) and (14); zeros where the speed is zero.
    """
    v = np.asarray(v_air_b, dtype=float)
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    speed = np.sqrt(vx * vx + vy * vy + vz * vz)
    moving = speed > 0.0
    s = np.clip(vy / np.where(moving, speed, 1.0), -1.0, 1.0)
    alpha = np.where(moving, np.arctan2(vz, vx), 0.0)
    beta = np.where(moving, np.arcsin(s), 0.0)
    alpha_eff = np.where(moving, np.arctan2(np.sqrt(vy * vy + vz * vz), vx), 0.0)
    if np.ndim(alpha) == 0:
        return float(alpha), float(beta), float(alpha_eff)
    return alpha, beta, alpha_eff


def alpha_eff_from_angles(alpha_rad, beta_rad):
    """Effective angle of attack from (alpha, beta), Eq. (14), in ``[0, pi]``.

    ``arccos(cos(alpha) cos(beta))`` evaluated as ``atan2(sqrt(sin(b)^2 + (sin(a) cos(b))^2),
    cos(a) cos(b))``: the angle of the unit air velocity ``(cos a cos b, sin b, sin a cos b)``
    (Eq. 4, first row of ``C_v_b``) from the body axis, precise near 0 and pi.

    Parameters
    ----------
    alpha_rad, beta_rad : float or array_like
        Angle of attack and sideslip (Eq. 12), rad.

    Returns
    -------
    float or numpy.ndarray
        alpha_eff, rad.
    """
    a = np.asarray(alpha_rad, dtype=float)
    b = np.asarray(beta_rad, dtype=float)
    cb = np.cos(b)
    sb = np.sin(b)
    sz = np.sin(a) * cb
    out = np.arctan2(np.sqrt(sb * sb + sz * sz), np.cos(a) * cb)
    return float(out) if np.ndim(out) == 0 else out


def alpha_first_quadrant(alpha_eff_rad):
    """Effective angle of attack reduced to the first quadrant (Sec. II.C, after Eq. 19).

    ``min(alpha_eff, pi - alpha_eff)`` for ``alpha_eff`` in ``[0, pi]`` (Eq. 14's range), so
    that base-first flight near 180 deg counts as a small angle; any other real value is
    first taken modulo 2 pi and folded (``a -> |a|``).

    Parameters
    ----------
    alpha_eff_rad : float or array_like
        Effective angle of attack, rad.

    Returns
    -------
    float or numpy.ndarray
        Values in ``[0, pi/2]``, rad.
    """
    a = np.asarray(alpha_eff_rad, dtype=float)
    inside = (a >= 0.0) & (a <= math.pi)
    if not np.all(inside):
        a = np.where(inside, a, np.abs(np.mod(a + math.pi, 2.0 * math.pi) - math.pi))
    out = np.minimum(a, math.pi - a)
    return float(out) if out.ndim == 0 else out
