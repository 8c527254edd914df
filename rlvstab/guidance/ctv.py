"""Constrained terminal velocity (CTV) guidance, Sec. III.B, Eqs. (47)-(49).

ZEM/ZEV feedback in the recovery-pad frame.  With the paper's simplifications (uniform,
well-known gravity; no mass variation, aerodynamics or frame rotation), the commanded
acceleration is

    a = k_r ZEM / t_go**2 + k_v ZEV / t_go,                       Eq. (47) / m_hat
    ZEM = r_f - (r + t_go v + t_go**2 g / 2),                      Eq. (48)
    ZEV = v_f - (v + t_go g),                                      Eq. (49)

with ``t_go = t_f - t``.  For ``k_r = 6, k_v = -2`` this is the energy-optimal
(minimum integral of |a|^2) control that meets r_f and v_f in uniform gravity.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.errors import ConfigError

__all__ = ["ctv_acceleration", "ctv_acceleration_from_zem_zev", "ctv_acceleration_xyz",
           "thrust_direction_angles"]


def ctv_acceleration(r, v, g, t_go, r_f=0.0, v_f=0.0, k_r=6.0, k_v=-2.0):
    """Commanded control acceleration of CTV guidance, Eqs. (47)-(49).

    Parameters
    ----------
    r, v : array_like, shape (3,) or (N, 3)
        Position (m) and velocity (m/s) estimates in the recovery-pad frame.
    g : array_like, shape (3,) or (N, 3)
        Gravity estimate in the same frame, m/s^2.
    t_go : float or array_like
        Time to go ``t_f - t``, s; must be positive.
    r_f, v_f : array_like, optional
        Target position and velocity (default zero: soft landing on the pad).
    k_r, k_v : float, optional
        Guidance gains (default 6 and -2, the energy-optimal pair).

    Returns
    -------
    numpy.ndarray
        Commanded acceleration, m/s^2, gravity excluded (the thrust acceleration), in the
        same frame as the inputs.
    """
    r = np.asarray(r, dtype=float)
    v = np.asarray(v, dtype=float)
    g = np.asarray(g, dtype=float)
    t_go = np.asarray(t_go, dtype=float)
    if np.any(~(t_go > 0.0)):
        raise ConfigError("time to go must be positive (guidance is switched off before t_f)",
                          key="t_go", value=float(np.min(t_go)))
    tg = t_go[..., None] if t_go.ndim and r.ndim > 1 else t_go
    zem = np.asarray(r_f, dtype=float) - (r + tg * v + 0.5 * tg * tg * g)
    zev = np.asarray(v_f, dtype=float) - (v + tg * g)
    return k_r * zem / (tg * tg) + k_v * zev / tg


def ctv_acceleration_from_zem_zev(zem, zev, t_go, k_r=6.0, k_v=-2.0):
    """Eq. (47) (per unit mass): ``a = k_r ZEM / t_go^2 + k_v ZEV / t_go``, plain floats.

    The one owner of Eq. (47) on the hot path: the ZEM/ZEV may come from Eqs. (48)-(49)
    (:func:`ctv_acceleration_xyz`) or from a propagated zero-effort trajectory (the
    drag-aware law of :mod:`rlvstab.missions.flight`).

    Parameters
    ----------
    zem, zev : sequence of 3 float
        Zero-effort miss (m) and zero-effort velocity error (m/s).
    t_go : float
        Time to go, s (positive).
    k_r, k_v : float
        Guidance gains.

    Returns
    -------
    tuple of float
        Commanded acceleration (ax, ay, az), m/s^2.
    """
    t2 = t_go * t_go
    return (k_r * zem[0] / t2 + k_v * zev[0] / t_go,
            k_r * zem[1] / t2 + k_v * zev[1] / t_go,
            k_r * zem[2] / t2 + k_v * zev[2] / t_go)


def ctv_acceleration_xyz(rx, ry, rz, vx, vy, vz, gx, gy, gz, t_go, k_r=6.0, k_v=-2.0):
    """Scalar fast path of :func:`ctv_acceleration` for ``r_f = v_f = 0``.

    ZEM and ZEV of Eqs. (48)-(49), then :func:`ctv_acceleration_from_zem_zev` (Eq. 47).

    Returns
    -------
    tuple of float
        Commanded acceleration (ax, ay, az), m/s^2.
    """
    h = 0.5 * t_go * t_go
    zem = (-(rx + t_go * vx + h * gx), -(ry + t_go * vy + h * gy), -(rz + t_go * vz + h * gz))
    zev = (-(vx + t_go * gx), -(vy + t_go * gy), -(vz + t_go * gz))
    return ctv_acceleration_from_zem_zev(zem, zev, t_go, k_r, k_v)


def thrust_direction_angles(ux, uy, uz):
    """Pitch and yaw references that point the body x axis along a launch-pad-frame vector.

    With ``x_b = [cos(theta) cos(psi), cos(theta) sin(psi), sin(theta)]`` in the launch-pad
    frame (the attitude convention of :mod:`rlvstab.frames`), the thrust direction ``u``
    gives ``theta = asin(u_z)``, ``psi = atan2(u_y, u_x)`` when ``u_x >= 0``.  For
    ``u_x < 0`` the equivalent pair with ``theta`` in (90, 180] deg and
    ``psi`` near zero is returned, which is the base-first / boostback branch the paper
    uses (theta_ref = 180 deg, psi_ref = 0 deg for the boostback burn, theta -> 90 deg at
    touchdown).

    Parameters
    ----------
    ux, uy, uz : float
        Components of the (not necessarily unit) direction in the launch-pad frame.

    Returns
    -------
    tuple of float
        ``(theta_rad, psi_rad)``.
    """
    n = math.sqrt(ux * ux + uy * uy + uz * uz)
    if n == 0.0:
        return math.pi / 2.0, 0.0
    ux, uy, uz = ux / n, uy / n, uz / n
    horiz = math.hypot(ux, uy)
    if ux >= 0.0:
        # abs(): ux = -0.0 is the nose-first branch too (atan2(0, -0) would give pi)
        return math.atan2(uz, horiz), math.atan2(uy, abs(ux))
    # theta' = pi - theta, psi' = psi + pi  (same pointing direction)
    return math.pi - math.atan2(uz, horiz), math.atan2(-uy, -ux)
