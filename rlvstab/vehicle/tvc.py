"""Thrust-vector control: nozzle force, moment and effectiveness, Eqs. (21), (23), (24).

Nozzle deflections beta_y (about j_b, produces -z force) and beta_z (about k_b, produces +y
force) at the pivot x_PVP; plain floats in and out.
"""

from __future__ import annotations

import math
from typing import Sequence

from rlvstab.vehicle.axis import Vec3, axis_moment

__all__ = ["tvc_force_body", "tvc_moment_body", "mu_c"]

_sin, _cos = math.sin, math.cos


def tvc_force_body(thrust_n: float, beta_y_rad: float, beta_z_rad: float) -> Vec3:
    """TVC force in the body frame, Eq. (21).

    F = T [cos(b_y) cos(b_z), cos(b_y) sin(b_z), -sin(b_y)].

    Parameters
    ----------
    thrust_n : float
        Thrust magnitude T_ref, N.
    beta_y_rad, beta_z_rad : float
        Nozzle deflections about j_b and k_b, rad.

    Returns
    -------
    tuple of 3 floats
        Force, N.
    """
    cy = _cos(beta_y_rad)
    return (thrust_n * cy * _cos(beta_z_rad), thrust_n * cy * _sin(beta_z_rad),
            -thrust_n * _sin(beta_y_rad))


def tvc_moment_body(force_b: Sequence[float], x_pvp_m: float, x_cg_m: float) -> Vec3:
    """TVC moment about the CG, Eq. (23): (x_PVP - x_CG) x F_TVC with both on the axis.

    Parameters
    ----------
    force_b : sequence of 3 floats
        TVC force from :func:`tvc_force_body`, N.
    x_pvp_m, x_cg_m : float
        Pivot and CG stations, m.

    Returns
    -------
    tuple of 3 floats
        Moment, N m.  For x_PVP < x_CG a positive beta_y gives a negative pitch moment
        -(x_CG - x_PVP) T sin(beta_y), consistent with m_ctr = -mu_c beta (Eqs. 24, 51).
    """
    return axis_moment(x_pvp_m, x_cg_m, force_b)


def mu_c(x_cg_m: float, x_pvp_m: float, thrust_n: float, j_lateral_kgm2: float) -> float:
    """TVC effectiveness, Eq. (24): ``mu_c = (x_CG - x_PVP) T_ref / J_N``, 1/s^2 per radian.

    The one owner (``rlvstab.analysis.effectiveness.mu_c`` is this function): CG and pivot
    stations in m, thrust T_ref in N, lateral inertia J_N in kg m^2; plain floats or numpy
    arrays (element-wise).
    """
    return (x_cg_m - x_pvp_m) * thrust_n / j_lateral_kgm2
