"""The planner's aerodynamic model off the base-first axis: drag and lift (normal force).

Under perfect attitude the body axis follows the thrust, ``x_b = u / |u|``; the stage flies
``alpha_eff = angle(x_b, v_air)`` (Eq. 14, near pi: base first) and the table's
``C_D, C_L`` at ``(alpha_eff, M)`` give the force of Eq. (13),

    F = -Q S [C_D w + C_L n],   w = v_air / |v_air|,   n = -(I - w w^T) x_b / sin(alpha_eff)

(Eq. 13's body-frame ``[C_A, C_N]`` rotated into the drag/lift pair, Eq. 19): drag along
``-w`` and the lift along the body axis' component normal to the flow, ``F_L = Q S C_L
(I - w w^T) x_b / sin(alpha_eff)``.  The first stage's ``C_L < 0`` near ``alpha_eff = pi``:
flown base first, the lift opposes the thrust's component across the flow.

With ``x_b = u / |u|`` the lift is linear in the thrust acceleration for a given ``|u|``:

    a_L = K (I - w w^T) u,   K = Q S c_n / (m |u|),   c_n = C_L(alpha_eff) / sin(alpha_eff)

:func:`direction_jacobians` linearises the whole aerodynamic acceleration (drag with
``C_D(alpha_eff)`` and lift) in the thrust direction about a reference (a tangent
model: at the engine floor ``K`` reaches -20 to -100 at high Q, and ``C_L / sin(alpha)``
varies by a factor 3 within a 20 deg cone, so the secant ``K (I - w w^T)`` makes the
successive convexification cycle); :func:`aero_acceleration_nodes` is the nonlinear model (through
:func:`rlvstab.vehicle.aerodynamics.aero_force_body`, Eq. 13) the plans are checked against.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.vehicle.aerodynamics import aero_force_body
from rlvstab.vehicle.angles import aero_angles

__all__ = ["thrust_axis", "alpha_eff_nodes", "aero_acceleration_nodes", "direction_jacobians"]

#: Smallest ``pi - alpha_eff`` used in the secant ``C_L / sin(alpha_eff)``, rad (the table
#: is linear between its last two rows, so the ratio is constant below it).
EPS_MIN_RAD = 1.0e-4


def thrust_axis(u, va) -> np.ndarray:
    """Body axis of the stage under perfect attitude at the nodes: ``u / |u|``.

    A zero thrust acceleration (a first reference without thrust) keeps the base-first
    axis ``-v_air / |v_air|`` (or the vertical at zero speed).
    """
    u = np.asarray(u, dtype=float)
    va = np.asarray(va, dtype=float)
    nu = np.linalg.norm(u, axis=1)
    nv = np.linalg.norm(va, axis=1)
    axis = np.zeros_like(u)
    axis[:, 2] = 1.0
    base = nv > 0.0
    axis[base] = -va[base] / nv[base, None]
    thr = nu > 0.0
    axis[thr] = u[thr] / nu[thr, None]
    return axis


def alpha_eff_nodes(axis, va) -> np.ndarray:
    """``alpha_eff`` (Eq. 14, :func:`~rlvstab.vehicle.angles.aero_angles`) per node, rad."""
    out = np.zeros(len(axis))
    for k in range(len(axis)):
        vx = float(np.dot(va[k], axis[k]))
        vp = float(np.linalg.norm(va[k] - vx * axis[k]))
        out[k] = aero_angles(vx, vp, 0.0)[2]
    return out


def aero_acceleration_nodes(r, v, u, m, s_ref_m2, atmosphere, coefficients,
                            wind) -> np.ndarray:
    """Nonlinear aerodynamic acceleration (Eq. 13) at the nodes, body axis along ``u``.

    Parameters
    ----------
    r, v, u : numpy.ndarray, shape (n, 3)
        Position (``r[:, 2]`` the height), velocity and thrust acceleration.
    m : numpy.ndarray, shape (n,)
        Mass, kg.
    s_ref_m2 : float
    atmosphere : callable
        ``altitude_m -> (density, speed_of_sound)``.
    coefficients : callable
        ``(alpha_eff_rad, mach) -> (C_D, C_L, ...)``.
    wind : numpy.ndarray, shape (3,)

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        m/s^2.
    """
    va = np.asarray(v, dtype=float) - wind
    axis = thrust_axis(u, va)
    acc = np.zeros_like(va)
    for k in range(len(m)):
        rho, a_snd = atmosphere(float(r[k, 2]))
        sp = float(np.linalg.norm(va[k]))
        if rho <= 0.0 or sp == 0.0:
            continue
        vx = float(np.dot(va[k], axis[k]))
        perp = va[k] - vx * axis[k]
        vp = float(np.linalg.norm(perp))
        alpha = aero_angles(vx, vp, 0.0)[2]
        cd, cl = coefficients(alpha, sp / a_snd)[:2]
        fx, fy, _ = aero_force_body(0.5 * rho * sp * sp, s_ref_m2, cd, cl, alpha, vx, vp, 0.0)
        f = fx * axis[k] + (fy * perp / vp if vp > 0.0 else 0.0)
        acc[k] = f / m[k]
    return acc


def _direction_acceleration(e, w, qs_m, mach, coefficients) -> np.ndarray:
    """``(Q S / m) [-C_D(alpha) w + (C_L(alpha) / sin(alpha)) (I - w w^T) e]`` (Eq. 13).

    The aerodynamic acceleration for the body axis ``e`` (any length: only its direction
    counts) in the flow direction ``w``; ``C_L / sin(alpha)`` stays finite base first.
    """
    e = e / np.linalg.norm(e)
    vx = float(np.dot(w, e))
    e_perp = e - float(np.dot(e, w)) * w
    alpha = aero_angles(vx, float(np.linalg.norm(w - vx * e)), 0.0)[2]
    a_s = min(alpha, math.pi - EPS_MIN_RAD) if alpha > 0.5 * math.pi \
        else max(alpha, EPS_MIN_RAD)
    cd = coefficients(alpha, mach)[0]
    c_n = coefficients(a_s, mach)[1] / math.sin(a_s)
    return qs_m * (-cd * w + c_n * e_perp)


def direction_jacobians(r, v, u, m, spec, atmosphere, coefficients, wind) -> tuple:
    """Aerodynamic acceleration's dependence on the thrust direction, at a reference.

    With the body axis along ``u`` the aerodynamic acceleration depends on ``u``'s
    direction only (not on ``|u|``), so its linearisation about ``u_ref`` is ``a(u_ref) +
    J (u - u_ref) = a(u_ref) + J u`` (``J u_ref = 0``).  ``J`` by central differences.

    Parameters
    ----------
    r, v, u, m, atmosphere, coefficients, wind
        The reference trajectory and models, as for :func:`aero_acceleration_nodes`.
    spec : DescentSpec
        Reference area and engine floor (``|u_ref|`` is taken at least ``T_min / m``: at
        the floor the body axis is still the thrust's direction).

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        ``J`` shape (n, 3, 3), per unit thrust acceleration (1: zero where ``u_ref = 0``
        or outside the air), and ``cd`` shape (n,), the table's drag coefficient at the
        reference's ``alpha_eff``.
    """
    va = np.asarray(v, dtype=float) - wind
    n = len(m)
    axis = thrust_axis(u, va)
    alpha = alpha_eff_nodes(axis, va)
    jac = np.zeros((n, 3, 3))
    cd = np.zeros(n)
    for k in range(n):
        rho, a_snd = atmosphere(float(r[k, 2]))
        sp = float(np.linalg.norm(va[k]))
        mach = sp / a_snd
        cd[k] = coefficients(alpha[k] if sp > 0.0 else math.pi, mach)[0]
        u_abs = max(float(np.linalg.norm(u[k])), spec.thrust_min_n / float(m[k]))
        if rho <= 0.0 or sp == 0.0 or not np.any(u[k]):
            continue
        w = va[k] / sp
        qs_m = 0.5 * rho * sp * sp * spec.s_ref_m2 / float(m[k])
        e0 = axis[k] * u_abs
        step = 1.0e-4 * u_abs
        for j in range(3):
            de = np.zeros(3)
            de[j] = step
            jac[k][:, j] = (_direction_acceleration(e0 + de, w, qs_m, mach, coefficients)
                            - _direction_acceleration(e0 - de, w, qs_m, mach, coefficients)
                            ) / (2.0 * step)
    return jac, cd
