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
successive convexification cycle); :func:`aero_acceleration_nodes` is the nonlinear
model (Eq. 13, the expressions of :func:`rlvstab.vehicle.aerodynamics.aero_force_body`
over the nodes) the plans are checked against.  The node loops are numpy expressions;
the table and the atmosphere are called once per node and point (they are the flight's
scalar functions).
"""

from __future__ import annotations

import functools
import hashlib
import math
import sys
from pathlib import Path

import numpy as np

from rlvstab.environment.atmosphere import AtmosphereTable
from rlvstab.vehicle import aerodynamics as _aerodynamics
from rlvstab.vehicle.aerodynamics import AeroTable, bilinear_cell

__all__ = ["thrust_axis", "alpha_eff_nodes", "aero_acceleration_nodes", "direction_jacobians",
           "air_nodes", "direction_response", "direction_response_pair", "response_pair",
           "tangent_basis"]

#: Smallest ``pi - alpha_eff`` used in the secant ``C_L / sin(alpha_eff)``, rad (the table
#: is linear between its last two rows, so the ratio is constant below it).
EPS_MIN_RAD = 1.0e-4


def air_nodes(r, atmosphere) -> tuple:
    """Density and speed of sound at the nodes' heights ``r[:, 2]`` (arrays)."""
    return air_at(np.asarray(r, dtype=float)[:, 2], atmosphere)


def air_at(heights_m, atmosphere) -> tuple:
    """Density and speed of sound at the heights ``heights_m`` (arrays).

    An :class:`~rlvstab.environment.atmosphere.AtmosphereTable`'s ``density_sound`` is
    evaluated on the arrays (:func:`_grid_air`, its values to the bit), any other
    callable point by point.
    """
    fn = getattr(atmosphere, "__func__", None)
    if fn is AtmosphereTable.density_sound:
        return _grid_air(np.asarray(heights_m, dtype=float), atmosphere.__self__)
    ds = np.array([atmosphere(float(h)) for h in np.asarray(heights_m)], dtype=float)
    return ds[:, 0], ds[:, 1]


def _grid_air(h, table) -> tuple:
    """:func:`~rlvstab.environment.atmosphere.grid_density_sound` over an array: compiled
    (:func:`compiled_kernels`) or the same expressions element by element (``math.exp`` of
    the interpolated log-density), the rows below and above the grid (and NaN) by the
    scalar function."""
    z_min, inv_step, n_last, ln_rho, d_ln_rho, sound, d_sound, _ = table.kernel_args()
    x = (h - z_min) * inv_step
    inside = (x > 0.0) & (x < n_last)
    kernels = _kernels_for(None)
    if kernels is not None:
        rho, a_snd = kernels[2](h, z_min, inv_step, n_last, ln_rho, d_ln_rho, sound, d_sound)
    else:
        i = np.where(inside, x, 0.0).astype(np.int64)
        f = x - i
        arg = ln_rho[i] + f * d_ln_rho[i]
        rho = np.array([math.exp(t) for t in arg.tolist()])
        a_snd = sound[i] + f * d_sound[i]
    if not inside.all():
        for k in np.flatnonzero(~inside).tolist():
            rho[k], a_snd[k] = table.density_sound(float(h[k]))
    return rho, a_snd


def _table(coefficients, alpha, mach, index) -> np.ndarray:
    """``coefficients(alpha[k], mach[k])[index]`` over the nodes (an
    :class:`~rlvstab.vehicle.aerodynamics.AeroTable`'s ``coefficients``: on the arrays,
    :func:`_bilinear_nodes`)."""
    if getattr(coefficients, "__func__", None) is AeroTable.coefficients:
        return _bilinear_nodes(coefficients.__self__.kernel_args(), np.asarray(alpha, float),
                               np.asarray(mach, float), index)
    return np.array([coefficients(float(a), float(m))[index] for a, m in zip(alpha, mach)])


def _bilinear_nodes(args, alpha, mach, index) -> np.ndarray:
    """:func:`~rlvstab.vehicle.aerodynamics.bilinear_cell` over arrays (the cell found by
    ``bisect_right - 1``, clamped at the edges), table ``index`` (0: C_D, 1: C_L): the
    same expressions element by element, so the scalar lookup's values to the bit."""
    a_grid, m_grid, a_inv, m_inv = args[:4]
    tab = args[4 + index]
    n_col = tab.shape[1]
    i = a_grid.searchsorted(alpha, side="right") - 1
    j = m_grid.searchsorted(mach, side="right") - 1
    last_a, last_m = len(a_grid) - 2, len(m_grid) - 2
    ic = np.minimum(np.maximum(i, 0), last_a)
    jc = np.minimum(np.maximum(j, 0), last_m)
    ta = (alpha - a_grid[ic]) * a_inv[ic]
    ta[i < 0] = 0.0
    ta[i > last_a] = 1.0
    tm = (mach - m_grid[jc]) * m_inv[jc]
    tm[j < 0] = 0.0
    tm[j > last_m] = 1.0
    ua = 1.0 - ta
    um = 1.0 - tm
    flat = tab.ravel()
    k = ic * n_col + jc
    return (flat[k] * (ua * um) + flat[k + 1] * (ua * tm) + flat[k + n_col] * (ta * um)
            + flat[k + n_col + 1] * (ta * tm))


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


def _axial_normal(va, axis) -> tuple:
    """``v_x = v_air . x_b``, the normal part ``v_air - v_x x_b``, its norm and ``alpha_eff``
    (Eq. 14 in the atan2 form of :func:`rlvstab.vehicle.angles.aero_angles`)."""
    vx = np.einsum("ki,ki->k", va, axis)
    perp = va - vx[:, None] * axis
    vp = np.linalg.norm(perp, axis=1)
    moving = np.linalg.norm(va, axis=1) > 0.0
    return vx, perp, vp, np.where(moving, np.arctan2(vp, vx), 0.0)


def alpha_eff_nodes(axis, va) -> np.ndarray:
    """``alpha_eff`` (Eq. 14, :func:`~rlvstab.vehicle.angles.aero_angles`) per node, rad."""
    return _axial_normal(np.asarray(va, dtype=float), np.asarray(axis, dtype=float))[3]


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
    wind : numpy.ndarray, shape (3,) or (n, 3)

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        m/s^2.
    """
    va = np.asarray(v, dtype=float) - wind
    rho, a_snd = air_nodes(r, atmosphere)
    kernels = _kernels_for(coefficients)
    if kernels is not None:
        return kernels[1](np.ascontiguousarray(va), np.ascontiguousarray(u, dtype=float),
                          rho, a_snd, np.ascontiguousarray(m, dtype=float), float(s_ref_m2),
                          *coefficients.__self__.kernel_args())
    axis = thrust_axis(u, va)
    sp = np.linalg.norm(va, axis=1)
    vx, perp, vp, alpha = _axial_normal(va, axis)
    mach = sp / a_snd
    cd, cl = _table(coefficients, alpha, mach, 0), _table(coefficients, alpha, mach, 1)
    qs = 0.5 * rho * sp * sp * s_ref_m2
    ca, sa = np.cos(alpha), np.sin(alpha)
    # F_b = -Q S [C_A, C_N] (aero_force_body): axial along x_b, normal along the normal part
    fx = -qs * (cd * ca - cl * sa)
    fn = -qs * (cl * ca + cd * sa)
    unit = np.divide(perp, vp[:, None], out=np.zeros_like(perp), where=vp[:, None] > 0.0)
    acc = (fx[:, None] * axis + fn[:, None] * unit) / np.asarray(m, dtype=float)[:, None]
    acc[(rho <= 0.0) | (sp == 0.0)] = 0.0
    return acc


def _direction_acceleration(e, w, qs_m, mach, coefficients) -> np.ndarray:
    """``(Q S / m) [-C_D(alpha) w + (C_L(alpha) / sin(alpha)) (I - w w^T) e]`` (Eq. 13).

    The aerodynamic acceleration for the body axes ``e`` (rows, any length: only their
    direction counts) in the flow directions ``w``; ``C_L / sin(alpha)`` stays finite
    base first.
    """
    e = e / np.linalg.norm(e, axis=1)[:, None]
    vx = np.einsum("ki,ki->k", w, e)
    alpha = np.arctan2(np.linalg.norm(w - vx[:, None] * e, axis=1), vx)
    a_s = np.where(alpha > 0.5 * math.pi, np.minimum(alpha, math.pi - EPS_MIN_RAD),
                   np.maximum(alpha, EPS_MIN_RAD))
    cd = _table(coefficients, alpha, mach, 0)
    c_n = _table(coefficients, a_s, mach, 1) / np.sin(a_s)
    e_perp = e - vx[:, None] * w
    return qs_m[:, None] * (-cd[:, None] * w + c_n[:, None] * e_perp)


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
    u = np.asarray(u, dtype=float)
    m = np.asarray(m, dtype=float)
    n = len(m)
    axis = thrust_axis(u, va)
    rho, a_snd = air_nodes(r, atmosphere)
    sp = np.linalg.norm(va, axis=1)
    mach = sp / a_snd
    alpha = alpha_eff_nodes(axis, va)
    cd = _table(coefficients, np.where(sp > 0.0, alpha, math.pi), mach, 0)
    jac = np.zeros((n, 3, 3))
    live = (rho > 0.0) & (sp > 0.0) & np.any(u != 0.0, axis=1)
    if not np.any(live):
        return jac, cd
    u_abs = np.maximum(np.linalg.norm(u[live], axis=1), spec.thrust_min_n / m[live])
    w = va[live] / sp[live, None]
    qs_m = 0.5 * rho[live] * sp[live] ** 2 * spec.s_ref_m2 / m[live]
    e0 = axis[live] * u_abs[:, None]
    step = 1.0e-4 * u_abs
    k = len(e0)
    # the six perturbed axes of every node in one evaluation: rows (+x, +y, +z, -x, -y, -z)
    de = np.einsum("k,ij->kij", step, np.eye(3))
    e = np.concatenate([e0[:, None, :] + de, e0[:, None, :] - de], axis=1).reshape(6 * k, 3)
    kernels = _kernels_for(coefficients)
    if kernels is not None:
        acc = kernels[0](e, w, qs_m, mach[live], 6,
                         *coefficients.__self__.kernel_args()).reshape(k, 6, 3)
    else:
        rep = np.repeat
        acc = _direction_acceleration(e, rep(w, 6, axis=0), rep(qs_m, 6),
                                      rep(mach[live], 6), coefficients).reshape(k, 6, 3)
    sub = np.transpose(acc[:, :3] - acc[:, 3:], (0, 2, 1)) / (2.0 * step[:, None, None])
    jac[live] = sub
    return jac, cd


def tangent_basis(e) -> np.ndarray:
    """Two unit vectors normal to the unit vector ``e`` and to each other, shape (3, 2)."""
    t1, t2 = _tangent_pair((float(e[0]), float(e[1]), float(e[2])))
    return np.array([[t1[0], t2[0]], [t1[1], t2[1]], [t1[2], t2[2]]])


def _tangent_pair(e) -> tuple:
    """The columns of :func:`tangent_basis` as float 3-tuples."""
    x, y, z = e[0], e[1], e[2]
    if abs(x) < 0.9:   # e x (1, 0, 0)
        t1 = (0.0, z, -y)
    else:              # e x (0, 1, 0)
        t1 = (-z, 0.0, x)
    n = math.sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2])
    a, b, c = t1[0] / n, t1[1] / n, t1[2] / n
    return (a, b, c), (y * c - z * b, z * a - x * c, x * b - y * a)


def direction_response(height_m: float, v_air_mps, mass_kg: float, axes, s_ref_m2: float,
                       atmosphere, coefficients, step: float = 1.0e-4) -> tuple:
    """Aerodynamic acceleration at one state for body axes ``axes``, and its derivative in
    the first one (Eq. 13, body axis along the thrust).

    Parameters
    ----------
    height_m : float
        Height of the state (the atmosphere's argument).
    v_air_mps : array_like, shape (3,)
        Air-relative velocity.
    mass_kg : float
    axes : array_like, shape (k, 3)
        Body-axis directions (unit vectors).
    s_ref_m2 : float
    atmosphere, coefficients : callable
        As for :func:`aero_acceleration_nodes`.
    step : float
        Forward-difference step of the direction along the two tangents of ``axes[0]``
        (:func:`tangent_basis`), rad.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray)
        The accelerations, shape (k, 3), m/s^2, and ``D = d a / d e`` at ``axes[0]``,
        shape (3, 3) (per unit turn of the unit direction, ``D e = 0``); zeros outside
        the air or at rest.
    """
    axes = np.atleast_2d(np.asarray(axes, dtype=float))
    va = np.asarray(v_air_mps, dtype=float)
    k = len(axes)
    sp = float(np.linalg.norm(va))
    rho, a_snd = atmosphere(float(height_m))
    if not (rho > 0.0 and sp > 0.0 and s_ref_m2 > 0.0):
        return np.zeros((k, 3)), np.zeros((3, 3))
    tb = tangent_basis(axes[0])
    rows = np.concatenate([axes, axes[0] + step * tb.T])
    n = len(rows)
    w = np.broadcast_to(va / sp, (n, 3))
    qs_m = np.full(n, 0.5 * rho * sp * sp * s_ref_m2 / mass_kg)
    acc = _direction_acceleration(rows, w, qs_m, np.full(n, sp / a_snd), coefficients)
    jac = ((acc[k:] - acc[0]) / step).T @ tb.T
    return acc[:k], jac


def _direction_acceleration3(e, w, qs_m: float, mach: float, coefficients,
                             coefficient_args) -> tuple:
    """:func:`_direction_acceleration` for one body axis ``e`` and flow direction ``w``
    (float 3-tuples), evaluated in numpy's order (``np.linalg.norm`` sums ``x0^2 + x1^2``
    then ``+ x2^2``, the row-wise ``einsum`` ``x0 y0 + x2 y2`` then ``+ x1 y1``), so it
    gives the vectorised formula's values to the bit; ``coefficients(alpha, mach,
    *coefficient_args)``."""
    n = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    e0, e1, e2 = e[0] / n, e[1] / n, e[2] / n
    w0, w1, w2 = w
    vx = (w0 * e0 + w2 * e2) + w1 * e1
    d0, d1, d2 = w0 - vx * e0, w1 - vx * e1, w2 - vx * e2
    alpha = math.atan2(math.sqrt(d0 * d0 + d1 * d1 + d2 * d2), vx)
    a_s = min(alpha, math.pi - EPS_MIN_RAD) if alpha > 0.5 * math.pi \
        else max(alpha, EPS_MIN_RAD)
    cd = -coefficients(alpha, mach, *coefficient_args)[0]
    c_n = coefficients(a_s, mach, *coefficient_args)[1] / math.sin(a_s)
    return (qs_m * (cd * w0 + c_n * (e0 - vx * w0)), qs_m * (cd * w1 + c_n * (e1 - vx * w1)),
            qs_m * (cd * w2 + c_n * (e2 - vx * w2)))


def direction_response_pair(height_m: float, v_air_mps, mass_kg: float, e_cmd, e_plan,
                            s_ref_m2: float, atmosphere, coefficients,
                            step: float = 1.0e-4) -> tuple:
    """:func:`direction_response` for the two axes ``(e_cmd, e_plan)`` on floats (the
    follower's per-step call, :func:`~rlvstab.guidance.convex.follower.follow_target`).

    The same expressions (Eq. 13) evaluated on float 3-tuples in numpy's order: the
    results equal :func:`direction_response`'s to the bit at a tenth of its cost
    (``tests/unit/test_convex_fast_paths.py``); :func:`response_pair` with the bound models.

    Returns
    -------
    (tuple, tuple, numpy.ndarray)
        The accelerations of ``e_cmd`` and ``e_plan`` (m/s^2) and ``D = d a / d e`` at
        ``e_cmd``, shape (3, 3).
    """
    return response_pair(float(height_m), tuple(float(x) for x in v_air_mps), mass_kg,
                         tuple(float(x) for x in e_cmd), tuple(float(x) for x in e_plan),
                         s_ref_m2, atmosphere, (), coefficients, (), step)


def response_pair(height_m: float, v_air, mass_kg: float, e_cmd, e_plan, s_ref_m2: float,
                  density_sound, density_args, coefficients, coefficient_args,
                  step: float) -> tuple:
    """:func:`direction_response_pair` on float 3-tuples and model functions, called as
    ``density_sound(h, *density_args)`` and ``coefficients(alpha, mach,
    *coefficient_args)`` (the Python path: the bound models, empty ``*_args``; the
    compiled follower command: their compiled forms with the table arrays)."""
    va0, va1, va2 = v_air
    sp = math.sqrt(va0 * va0 + va1 * va1 + va2 * va2)
    rho, a_snd = density_sound(height_m, *density_args)
    if not (rho > 0.0 and sp > 0.0 and s_ref_m2 > 0.0):
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), np.zeros((3, 3))
    (t00, t10, t20), (t01, t11, t21) = _tangent_pair(e_cmd)
    c0, c1, c2 = e_cmd
    w = (va0 / sp, va1 / sp, va2 / sp)
    qs_m = 0.5 * rho * sp * sp * s_ref_m2 / mass_kg
    mach = sp / a_snd
    e_1 = (c0 + step * t00, c1 + step * t10, c2 + step * t20)
    e_2 = (c0 + step * t01, c1 + step * t11, c2 + step * t21)
    a_c = _direction_acceleration3(e_cmd, w, qs_m, mach, coefficients, coefficient_args)
    a_p = _direction_acceleration3(e_plan, w, qs_m, mach, coefficients, coefficient_args)
    a_1 = _direction_acceleration3(e_1, w, qs_m, mach, coefficients, coefficient_args)
    a_2 = _direction_acceleration3(e_2, w, qs_m, mach, coefficients, coefficient_args)
    diff = np.array(((a_1[0] - a_c[0]) / step, (a_1[1] - a_c[1]) / step,
                     (a_1[2] - a_c[2]) / step, (a_2[0] - a_c[0]) / step,
                     (a_2[1] - a_c[1]) / step, (a_2[2] - a_c[2]) / step)).reshape(2, 3)
    tb = np.array((t00, t01, t10, t11, t20, t21)).reshape(3, 2)
    return a_c, a_p, diff.T @ tb.T


# ---- compiled node loops (numba) -----------------------------------------------------
# The loops of _direction_acceleration and aero_acceleration_nodes over rows, with the
# table looked up by bilinear_cell (the flight's formula) on the table's arrays: the same
# expressions in the same order as the numpy ones (no fast-math), so the same values to
# the bit (tests/unit/test_convex_fast_paths.py); used for AeroTable.coefficients.
_nb_bilinear = None


def _lookup(alpha, mach, a_grid, m_grid, a_inv, m_inv, cd_t, cl_t, xcp_t):
    return _nb_bilinear(np.searchsorted(a_grid, alpha, side="right") - 1,
                        np.searchsorted(m_grid, mach, side="right") - 1, alpha, mach,
                        a_grid, m_grid, a_inv, m_inv, cd_t, cl_t, xcp_t)


def _direction_rows(e, w, qs_m, mach, per, a_grid, m_grid, a_inv, m_inv, cd_t, cl_t,
                    xcp_t):
    """:func:`_direction_acceleration` of the rows ``e``; row ``i`` in the flow ``w[i //
    per]`` with ``qs_m[i // per]``, ``mach[i // per]``."""
    out = np.empty((e.shape[0], 3))
    for i in range(e.shape[0]):
        k = i // per
        x0, x1, x2 = e[i, 0], e[i, 1], e[i, 2]
        n = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        e0, e1, e2 = x0 / n, x1 / n, x2 / n
        w0, w1, w2 = w[k, 0], w[k, 1], w[k, 2]
        vx = (w0 * e0 + w2 * e2) + w1 * e1
        d0, d1, d2 = w0 - vx * e0, w1 - vx * e1, w2 - vx * e2
        alpha = math.atan2(math.sqrt(d0 * d0 + d1 * d1 + d2 * d2), vx)
        if alpha > 0.5 * math.pi:
            a_s = min(alpha, math.pi - EPS_MIN_RAD)
        else:
            a_s = max(alpha, EPS_MIN_RAD)
        mk = mach[k]
        cd = -_lookup(alpha, mk, a_grid, m_grid, a_inv, m_inv, cd_t, cl_t, xcp_t)[0]
        c_n = _lookup(a_s, mk, a_grid, m_grid, a_inv, m_inv, cd_t, cl_t, xcp_t)[1] \
            / math.sin(a_s)
        q = qs_m[k]
        out[i, 0] = q * (cd * w0 + c_n * (e0 - vx * w0))
        out[i, 1] = q * (cd * w1 + c_n * (e1 - vx * w1))
        out[i, 2] = q * (cd * w2 + c_n * (e2 - vx * w2))
    return out


def _aero_nodes(va, u, rho, a_snd, m, s_ref_m2, a_grid, m_grid, a_inv, m_inv, cd_t, cl_t,
                xcp_t):
    """:func:`aero_acceleration_nodes` after the air data (body axis :func:`thrust_axis`)."""
    out = np.empty((va.shape[0], 3))
    for k in range(va.shape[0]):
        v0, v1, v2 = va[k, 0], va[k, 1], va[k, 2]
        u0, u1, u2 = u[k, 0], u[k, 1], u[k, 2]
        nv = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        nu = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        if nu > 0.0:
            a0, a1, a2 = u0 / nu, u1 / nu, u2 / nu
        elif nv > 0.0:
            a0, a1, a2 = -v0 / nv, -v1 / nv, -v2 / nv
        else:
            a0, a1, a2 = 0.0, 0.0, 1.0
        vx = (v0 * a0 + v2 * a2) + v1 * a1
        p0, p1, p2 = v0 - vx * a0, v1 - vx * a1, v2 - vx * a2
        vp = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
        alpha = math.atan2(vp, vx) if nv > 0.0 else 0.0
        cd, cl, _ = _lookup(alpha, nv / a_snd[k], a_grid, m_grid, a_inv, m_inv, cd_t, cl_t,
                            xcp_t)
        qs = 0.5 * rho[k] * nv * nv * s_ref_m2
        ca, sa = math.cos(alpha), math.sin(alpha)
        fx = -qs * (cd * ca - cl * sa)
        fn = -qs * (cl * ca + cd * sa)
        if vp > 0.0:
            n0, n1, n2 = p0 / vp, p1 / vp, p2 / vp
        else:
            n0, n1, n2 = 0.0, 0.0, 0.0
        if rho[k] <= 0.0 or nv == 0.0:
            out[k, 0] = out[k, 1] = out[k, 2] = 0.0
        else:
            out[k, 0] = (fx * a0 + fn * n0) / m[k]
            out[k, 1] = (fx * a1 + fn * n1) / m[k]
            out[k, 2] = (fx * a2 + fn * n2) / m[k]
    return out


def _air_nodes(h, z_min, inv_step, n_last, ln_rho, d_ln_rho, sound, d_sound):
    """:func:`_grid_air`'s expressions (those of
    :func:`~rlvstab.environment.atmosphere.grid_density_sound` inside the grid) at the
    heights ``h``; NaN outside the grid (left to the scalar function)."""
    rho = np.empty(h.shape[0])
    a_snd = np.empty(h.shape[0])
    for k in range(h.shape[0]):
        x = (h[k] - z_min) * inv_step
        if x > 0.0 and x < n_last:
            i = int(x)
            f = x - i
            rho[k] = math.exp(ln_rho[i] + f * d_ln_rho[i])
            a_snd[k] = sound[i] + f * d_sound[i]
        else:
            rho[k] = a_snd[k] = math.nan
    return rho, a_snd


#: Calls of the node loops a process makes on the numpy and float paths before it takes
#: the compiled ones (unless numba is imported already): numba's import and cache load
#: (about 1 s) pay off over a campaign worker's flights, not over one flight (about 1 100
#: calls).  The two paths give the same values (:func:`libm_agrees`), so the switch
#: changes no result.
COMPILE_AFTER_CALLS = 3000
_calls = {"n": 0}


def _kernels_for(coefficients):
    """The compiled ``(_direction_rows, _aero_nodes, _air_nodes)`` when they are in use
    (:data:`COMPILE_AFTER_CALLS`, :func:`libm_agrees`, numba there) and ``coefficients``
    is an :class:`~rlvstab.vehicle.aerodynamics.AeroTable`'s (``None``: the atmosphere's
    loop only), else ``None``."""
    if coefficients is not None \
            and getattr(coefficients, "__func__", None) is not AeroTable.coefficients:
        return None
    if _calls["n"] < COMPILE_AFTER_CALLS:
        _calls["n"] += 1
        if "numba" not in sys.modules:
            return None
    return compiled_kernels() if libm_agrees() else None


@functools.lru_cache(maxsize=1)
def libm_agrees() -> bool:
    """Whether numpy's ``sin, cos, arctan2, exp`` give the C library's values (those of
    ``math`` and of compiled code) on a fixed probe of 4 000 arguments: then the numpy
    expressions and their float and compiled transcriptions here are the same numbers
    (numpy's SIMD versions on some processors differ in the last bits; there the numpy
    path is kept, whatever the process's history)."""
    x = np.linspace(-4.0, 4.0, 4001)
    y = np.cos(7.0 * x) * 3.0
    fns = ((np.sin, math.sin, x), (np.cos, math.cos, x), (np.exp, math.exp, x))
    if any(not np.array_equal(f(a), [g(t) for t in a.tolist()]) for f, g, a in fns):
        return False
    return bool(np.array_equal(np.arctan2(y, x),
                               [math.atan2(b, a) for a, b in zip(x.tolist(), y.tolist())]))


@functools.lru_cache(maxsize=1)
def compiled_kernels():
    """``(_direction_rows, _aero_nodes, _air_nodes)`` compiled by numba (``None`` without
    numba), cached on disk in a folder named after the source of this module and of the
    table's formula they call (:func:`~rlvstab.vehicle.aerodynamics.bilinear_cell`: numba
    checks only a compiled function's own file); compiled by one process at a time
    (:func:`~rlvstab.vehicle.compiled.one_compile_at_a_time`: the report's processes need
    them within seconds of each other)."""
    try:
        import numba
        from numba.core import config
    except ImportError:
        return None
    from rlvstab.vehicle.compiled import one_compile_at_a_time
    global _nb_bilinear
    digest = hashlib.sha256()
    for path in (__file__, _aerodynamics.__file__):
        digest.update(Path(path).read_bytes())
    saved = config.CACHE_DIR
    config.CACHE_DIR = str(Path(__file__).resolve().parent / "__pycache__"
                           / f"numba-{digest.hexdigest()[:16]}")
    try:
        def jit(fn):  # compiled by one process at a time, the others load it
            return one_compile_at_a_time(numba.njit(cache=True, error_model="numpy")(fn))
        _nb_bilinear = jit(bilinear_cell)
        globals()["_lookup"] = jit(_lookup)
        return jit(_direction_rows), jit(_aero_nodes), jit(_air_nodes)
    finally:
        config.CACHE_DIR = saved
