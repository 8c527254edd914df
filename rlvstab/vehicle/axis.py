"""Forces on the booster axis: moment about the CG and symmetric limits (Secs. II.C-II.F).

Conventions (team contract): body frame x_b along the axis towards the nose; stations x are
measured from the first-stage base, positive towards the nose; forces act at a station x on
the axis, so their moment about the CG is ``(x - x_cg) e_x  x  F`` = (0, -d F_z, d F_y) with
d = x - x_cg (:func:`axis_moment`).  Plain floats in and out (tuples for vectors).
"""

from __future__ import annotations

from typing import Sequence

__all__ = ["Vec3", "saturate", "axis_moment"]

Vec3 = tuple[float, float, float]


def saturate(x: float, limit: float) -> float:
    """Symmetric saturation: clip ``x`` to [-limit, limit].

    Parameters
    ----------
    x : float
        Command (deflection in rad, or normalised thruster command).
    limit : float
        Non-negative limit.

    Returns
    -------
    float
        ``max(-limit, min(limit, x))``.
    """
    if x > limit:
        return limit
    if x < -limit:
        return -limit
    return x


def axis_moment(x_m: float, x_cg_m: float, force_b: Sequence[float]) -> Vec3:
    """Moment about the CG of a force applied on the body axis at station ``x_m``.

    M = [(x - x_cg) e_x] x F = (0, -(x - x_cg) F_z, (x - x_cg) F_y)  (form of Eqs. 16, 23, 31, 35).

    Parameters
    ----------
    x_m, x_cg_m : float
        Application station and CG station, m.
    force_b : sequence of 3 floats
        Body-frame force, N.

    Returns
    -------
    tuple of 3 floats
        Body-frame moment, N m.
    """
    d = x_m - x_cg_m
    return (0.0, -d * force_b[2], d * force_b[1])
