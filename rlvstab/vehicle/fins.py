"""Aerodynamic fins: forces, moment, effectiveness and the fin term, Eqs. (27)-(32): the owner.

Two pitch fins (1, 2; force in the x-z plane, angle of attack ``beta_fin - alpha``, Eq. 28)
and two yaw fins (3, 4; force in the x-y plane, angle of attack ``-beta_fin - beta``,
Eq. 29), all at the station x_fin.  As in the paper (Eq. 31 and Fig. 4) each fin's force is
applied on the axis at x_fin: the radial offset of the fins is neglected, so the fins produce
no roll moment and the differential deflection of Eq. (53) has no effect on roll in the
paper's model.  :func:`fins_force_moment_body` accepts an optional ``roll_arm_m`` (default
0 = paper) placing fin 1 at +y, fin 2 at -y, fin 3 at -z and fin 4 at +z so that Eq. (53)
with k_phi > 0 damps the roll rate in nose-first flight.

The **fin term** ``2 S_fin (x_fin - x_CG) C_fin`` is the moment arm times the normal-force
capacity of one pair; it appears in the fin effectiveness mu_f (Eq. 32, ``mu_f = 2 (x_fin -
x_CG) Q S_fin C_fin_alpha / J_N``) and in the trim balance (Eq. 56, ``F sin(beta_fin - alpha)
cos(beta_fin)`` with ``F = 2 S_fin (x_fin - x_CG) C_fin_max``).  :func:`fin_moment_per_pair`
is its one expression; :func:`fin_term_m3` (F, m^3), :func:`mu_f` (plain floats, for the hot
path) and :func:`mu_f_array` (numpy) evaluate it.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from rlvstab.vehicle.axis import Vec3

__all__ = [
    "fin_moment_per_pair", "fin_term_m3", "mu_f", "mu_f_array", "fin_normal_coefficient",
    "fin_normal_force_n",
    "pitch_fin_force_body", "yaw_fin_force_body", "fin_forces_body",
    "fins_force_moment_body", "yaw_fin_pair",
]

_sin, _cos = math.sin, math.cos


def fin_moment_per_pair(x_fin_m, x_cg_m, q_pa, area_m2, c_fin_alpha):
    """``2 (x_fin - x_CG) Q S_fin C_fin_alpha``, the one expression of the fin term (Eq. 32).

    The pitch (or yaw) moment of a pair of fins per radian of equal deflection, N m/rad,
    with ``C_fin_alpha`` the fin's normal-force gradient; :func:`fin_term_m3` (``Q = 1``,
    ``C_fin_alpha = C_fin_max``), :func:`mu_f` and :func:`mu_f_array` all evaluate this
    expression.  Plain arithmetic: floats give a float, numpy arrays an array.

    Parameters
    ----------
    x_fin_m, x_cg_m : float or ndarray
        Fin and CG stations from the first-stage base, m.
    q_pa : float or ndarray
        Dynamic pressure Q, Pa.
    area_m2 : float or ndarray
        Area of one fin S_fin, m^2.
    c_fin_alpha : float or ndarray
        Normal-force gradient of one fin, 1/rad (``C_fin_max cos(alpha_fin)``, Eq. 32).

    Returns
    -------
    float or ndarray
        N m per radian (positive when the fins are ahead of the CG).
    """
    return 2.0 * (x_fin_m - x_cg_m) * q_pa * area_m2 * c_fin_alpha


def fin_term_m3(area_m2, c_fin_max, x_fin_m, x_cg_m):
    """The fin term ``2 S_fin (x_fin - x_CG) C_fin_max`` of Eqs. (28)-(32) and (56), m^3.

    :func:`fin_moment_per_pair` at ``Q = 1`` and ``C_fin_alpha = C_fin_max``: the moment arm
    times the normal-force capacity of one pair of fins per unit dynamic pressure.

    Parameters
    ----------
    area_m2 : float or ndarray
        Area of one fin S_fin, m^2.
    c_fin_max : float or ndarray
        Maximum fin normal-force coefficient (Eq. 27).
    x_fin_m, x_cg_m : float or ndarray
        Fin and CG stations from the first-stage base, m.

    Returns
    -------
    float or ndarray
        F, m^3.
    """
    return fin_moment_per_pair(x_fin_m, x_cg_m, 1.0, area_m2, c_fin_max)


def mu_f(x_fin_m: float, x_cg_m: float, q_pa: float, area_m2: float, c_fin_max: float,
         alpha_fin_rad: float, j_lateral_kgm2: float) -> float:
    """Fin effectiveness for equal deflections of a pair, Eq. (32) (scalar, plain floats).

    ``mu_f = 2 (x_fin - x_CG) Q S_fin C_fin_alpha / J_N`` with ``C_fin_alpha = C_fin_max
    cos(alpha_fin)`` (:func:`fin_moment_per_pair` divided by J_N).  At ``alpha_fin = 0`` its
    magnitude is the fins' authority (a function of Q only).

    Parameters
    ----------
    x_fin_m, x_cg_m : float
        Fin and CG stations, m.
    q_pa : float
        Dynamic pressure, Pa.
    area_m2, c_fin_max : float
        Fin area and maximum coefficient.
    alpha_fin_rad : float
        Fin angle of attack from Eq. (28) (pitch) or Eq. (29) (yaw), rad.
    j_lateral_kgm2 : float
        Lateral moment of inertia, kg m^2.

    Returns
    -------
    float
        1/s^2 per radian.
    """
    return (fin_moment_per_pair(x_fin_m, x_cg_m, q_pa, area_m2, c_fin_max * _cos(alpha_fin_rad))
            / j_lateral_kgm2)


def mu_f_array(x_fin_m, x_cg_m, q_pa, area_m2, c_fin_max, alpha_fin_rad, j_lateral_kgm2):
    """Vectorised :func:`mu_f`, Eq. (32): the same expression on array_like inputs.

    Returns
    -------
    numpy.ndarray
        mu_f, 1/s^2 per radian, broadcast over the inputs.
    """
    return (fin_moment_per_pair(np.asarray(x_fin_m, float), x_cg_m, q_pa, area_m2,
                                c_fin_max * np.cos(alpha_fin_rad)) / j_lateral_kgm2)


def fin_normal_coefficient(alpha_fin_rad: float, c_fin_max: float) -> float:
    """Fin normal-force coefficient, Eq. (27): C_fin = C_fin_max sin(alpha_fin).

    Parameters
    ----------
    alpha_fin_rad : float
        Local fin angle of attack, rad.
    c_fin_max : float
        Maximum normal-force coefficient.

    Returns
    -------
    float
        C_fin.
    """
    return c_fin_max * _sin(alpha_fin_rad)


def fin_normal_force_n(q_pa: float, area_m2: float, c_fin_max: float,
                       alpha_fin_rad: float) -> float:
    """Normal force of one fin, ``Q S_fin C_fin_max sin(alpha_fin)`` (Eqs. 27-29), N.

    Parameters
    ----------
    q_pa : float
        Dynamic pressure, Pa.
    area_m2 : float
        Area of one fin, m^2.
    c_fin_max : float
        Maximum normal-force coefficient.
    alpha_fin_rad : float
        Fin angle of attack, rad.

    Returns
    -------
    float
        Signed normal force, N.
    """
    return q_pa * area_m2 * c_fin_max * _sin(alpha_fin_rad)


def pitch_fin_force_body(q_pa: float, area_m2: float, c_fin_max: float, beta_fin_rad: float,
                         alpha_rad: float) -> Vec3:
    """Force of one pitch-plane fin (i = 1, 2), Eq. (28), N in body axes.

    ``alpha_fin = beta_fin - alpha``;  ``F = N(alpha_fin) [-sin beta_fin, 0, cos beta_fin]``
    with ``N`` of :func:`fin_normal_force_n` (same first three parameters); ``beta_fin_rad``
    is the fin deflection and ``alpha_rad`` the vehicle angle of attack (Eq. 12), rad.
    """
    n = fin_normal_force_n(q_pa, area_m2, c_fin_max, beta_fin_rad - alpha_rad)
    return (-n * _sin(beta_fin_rad), 0.0, n * _cos(beta_fin_rad))


def yaw_fin_force_body(q_pa: float, area_m2: float, c_fin_max: float, beta_fin_rad: float,
                       beta_rad: float) -> Vec3:
    """Force of one yaw-plane fin (i = 3, 4), Eq. (29), N in body axes.

    ``alpha_fin = -beta_fin - beta``;  ``F = N(alpha_fin) [sin beta_fin, cos beta_fin, 0]``
    with ``N`` of :func:`fin_normal_force_n` (same first three parameters); ``beta_fin_rad``
    is the fin deflection and ``beta_rad`` the vehicle sideslip (Eq. 12), rad.
    """
    n = fin_normal_force_n(q_pa, area_m2, c_fin_max, -beta_fin_rad - beta_rad)
    return (n * _sin(beta_fin_rad), n * _cos(beta_fin_rad), 0.0)


def fin_forces_body(q_pa: float, alpha_rad: float, beta_rad: float,
                    fin_deflections_rad: Sequence[float], area_m2: float,
                    c_fin_max: float) -> list[Vec3]:
    """Forces of the four fins, Eqs. (28)-(29): fins 1, 2 pitch pair, fins 3, 4 yaw pair.

    Parameters
    ----------
    q_pa : float
        Dynamic pressure, Pa.
    alpha_rad, beta_rad : float
        Angle of attack and sideslip (Eq. 12), rad.
    fin_deflections_rad : sequence of 4 floats
        beta_fin,1..4, rad.
    area_m2, c_fin_max : float
        Fin area and maximum coefficient.

    Returns
    -------
    list of 4 tuples
        Body-frame force of each fin, N.
    """
    b1, b2, b3, b4 = fin_deflections_rad
    return [pitch_fin_force_body(q_pa, area_m2, c_fin_max, b1, alpha_rad),
            pitch_fin_force_body(q_pa, area_m2, c_fin_max, b2, alpha_rad),
            yaw_fin_force_body(q_pa, area_m2, c_fin_max, b3, beta_rad),
            yaw_fin_force_body(q_pa, area_m2, c_fin_max, b4, beta_rad)]


#: Unit radial direction of fins 1..4 used with ``roll_arm_m`` (extension, see module doc).
_FIN_RADIAL = ((0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0), (0.0, 0.0, 1.0))


def fins_force_moment_body(q_pa: float, alpha_rad: float, beta_rad: float,
                           fin_deflections_rad: Sequence[float], fins, x_cg_m: float,
                           roll_arm_m: float = 0.0) -> tuple[Vec3, Vec3]:
    """Total fin force and moment about the CG in the body frame, Eqs. (30)-(31).

    Parameters
    ----------
    q_pa : float
        Dynamic pressure, Pa.
    alpha_rad, beta_rad : float
        Angle of attack and sideslip, rad.
    fin_deflections_rad : sequence of 4 floats
        beta_fin,1..4, rad (not saturated here).
    fins : rlvstab.config.schema.Fins
        Fin data (area, C_fin_max, x_fin).
    x_cg_m : float
        CG station, m.
    roll_arm_m : float
        Radial distance of each fin's centre of pressure from the axis, m.  0 (default) is
        the paper's model (forces on the axis, no roll moment); > 0 is an extension that
        gives the differential deflection of Eq. (53) a roll moment.

    Returns
    -------
    (force_b, moment_b) : tuple of two 3-tuples
        Sum of the four fin forces (body frame of Eq. 30, before the rotation to ECI), N, and
        their moment about the CG, Eq. (31), N m.
    """
    forces = fin_forces_body(q_pa, alpha_rad, beta_rad, fin_deflections_rad, fins.area_m2,
                             fins.c_fin_max)
    fx = sum(f[0] for f in forces)
    fy = sum(f[1] for f in forces)
    fz = sum(f[2] for f in forces)
    d = fins.x_fin_m - x_cg_m
    if roll_arm_m == 0.0:
        return (fx, fy, fz), (0.0, -d * fz, d * fy)
    mx = my = mz = 0.0
    for (ux, uy, uz), (gx, gy, gz) in zip(_FIN_RADIAL, forces):
        rx, ry, rz = d, roll_arm_m * uy, roll_arm_m * uz
        mx += ry * gz - rz * gy
        my += rz * gx - rx * gz
        mz += rx * gy - ry * gx
    return (fx, fy, fz), (mx, my, mz)


def yaw_fin_pair(beta_fin_z_rad: float, k_phi_s: float, roll_rate_rps: float
                 ) -> tuple[float, float]:
    """Yaw-fin deflections with the differential roll-rate term, Eq. (53).

    Parameters
    ----------
    beta_fin_z_rad : float
        Common yaw-fin deflection from the allocation, rad.
    k_phi_s : float
        Roll-rate gain k_phi, s (paper: 0.1 s).
    roll_rate_rps : float
        Roll rate phi_dot, rad/s.

    Returns
    -------
    (beta_fin_3, beta_fin_4) : tuple of floats
        beta_fin_z + k_phi phi_dot and beta_fin_z - k_phi phi_dot, rad.
    """
    delta = k_phi_s * roll_rate_rps
    return beta_fin_z_rad + delta, beta_fin_z_rad - delta
