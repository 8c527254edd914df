"""The booster's RK4 step compiled with numba (the closed loop's hot path).

:func:`compiled_booster_step` returns a drop-in for ``unrolled_rk4_step(14)(system.
derivatives, t, x, u, h)`` of :func:`rlvstab.dynamics.booster.booster_6dof`, or ``None``
when numba is not installed or the system is not the standard booster (J2 gravity, an
:class:`~rlvstab.environment.atmosphere.AtmosphereTable` atmosphere, :class:`~rlvstab.
vehicle.aerodynamics.AeroTable` coefficients).  Nothing is written twice: the step
compiles the very function objects of the Python path (``numba.extending.
register_jitable`` on each; the Python callers keep the plain functions):

- :func:`rlvstab.sim.engine.rk4_step` (the RK4 formulas),
- :func:`rlvstab.dynamics.booster.booster_mass_forces_moments` (Eq. 11, force to ECI),
  with :func:`rlvstab.vehicle.mass.mass_point` (Eqs. 37-46), :func:`rlvstab.vehicle.
  actuators.booster_body_point` (Eqs. 13-36), :func:`rlvstab.vehicle.aerodynamics.
  bilinear_cell`, :func:`rlvstab.environment.atmosphere.grid_density_sound`,
  :func:`rlvstab.vehicle.angles.aero_angles`, :func:`rlvstab.frames.quat_to_dcm_scalar`
  and :func:`rlvstab.dynamics.translational.altitude_fast`,
- :func:`rlvstab.dynamics.rigid_body.eci_acceleration` with :func:`rlvstab.environment.
  gravity.j2_acceleration_ecef` (Eq. 5), :func:`~rlvstab.dynamics.rigid_body.
  euler_rates_diagonal` (Eq. 8), :func:`~rlvstab.dynamics.rigid_body.rigid_body_rates`
  (Eqs. 7, 9) and :func:`rlvstab.dynamics.booster.propellant_rate` (Eq. 26).

The compiled code does the same IEEE operations in the same order (no fast-math, the
same libm), so the closed-loop trajectory is bit-identical to the Python path (tested).
numba is imported when the first closed-loop flight builds its step (not by ``rlvstab
--help`` or the perfect-attitude missions); ``cache=True`` keeps the machine code on
disk, so the compile (about 5 s of CPU) happens once per machine and source, in one
process at a time (:func:`~rlvstab.vehicle.compiled.compile_once`; the report's worker
compiles it ahead, :func:`compile_ahead`): the cache directory is named after a hash of
the source files of all the functions above (numba itself would only notice an edit of
this module).
"""

from __future__ import annotations

import functools

import numpy as np

from rlvstab.dynamics.booster import BoosterBody, booster_mass_forces_moments, propellant_rate
from rlvstab.dynamics.rigid_body import (EciGravity, eci_acceleration, euler_rates_diagonal,
                                         rigid_body_rates)
from rlvstab.dynamics.translational import altitude_fast
from rlvstab.environment.atmosphere import AtmosphereTable, grid_density_sound, isothermal_top
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.frames import quat_to_dcm_scalar
from rlvstab.sim.engine import rk4_step
from rlvstab.vehicle.actuators import booster_body_point
from rlvstab.vehicle.aerodynamics import AeroTable, bilinear_cell
from rlvstab.vehicle.angles import aero_angles
from rlvstab.vehicle.compiled import jit_cached as _jit_cached
from rlvstab.vehicle.compiled import compile_once, numba_available, table_coefficients
from rlvstab.vehicle.mass import mass_point

__all__ = ["compile_ahead", "compiled_booster_step", "jit_cached", "numba_available",
           "table_coefficients"]

#: every function the compiled step calls, compiled from these same objects
_SHARED = (rk4_step, booster_mass_forces_moments, propellant_rate, eci_acceleration,
           euler_rates_diagonal, rigid_body_rates, altitude_fast, grid_density_sound,
           isothermal_top, j2_acceleration_ecef, quat_to_dcm_scalar, booster_body_point,
           bilinear_cell, aero_angles, mass_point)


def booster_rhs(t, x, up):
    """Right-hand side of :func:`rlvstab.dynamics.booster.booster_6dof` (diagonal inertia)
    on plain floats: ``up = (u, p)``, the held inputs and the model constants."""
    u, p = up
    (thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, wex, wey, wez, grx, gry,
     grz, payload) = u
    (omega, a_m, b_m, h_max, dens_args, coef_args, mass_args, body_args, grav_args,
     inv_isp_g0) = p
    m, J, F, M = booster_mass_forces_moments(
        t, x, thrust, tvc_y, tvc_z, fin1, fin2, fin3, fin4, thr_y, thr_z, wex, wey, wez, grx,
        gry, grz, payload, omega, a_m, b_m, h_max, grid_density_sound, dens_args,
        table_coefficients, coef_args, mass_point, mass_args, booster_body_point, body_args)
    wx, wy, wz = x[10], x[11], x[12]
    gx, gy, gz = eci_acceleration(j2_acceleration_ecef, grav_args, t, x[0], x[1], x[2], omega)
    dwx, dwy, dwz = euler_rates_diagonal(M[0], M[1], M[2], J[0], J[1], J[2], wx, wy, wz)
    d = rigid_body_rates(x[3], x[4], x[5], x[6], x[7], x[8], x[9], wx, wy, wz, gx, gy, gz,
                         F[0], F[1], F[2], 1.0 / m, dwx, dwy, dwz)
    d.append(propellant_rate(thrust, inv_isp_g0))
    return d


def booster_step(t, x, u, p, h):
    """One RK4 step (:func:`rk4_step`) of :func:`booster_rhs`; the state as an array."""
    y = rk4_step(booster_rhs, t, x, (u, p), h)
    out = np.empty(len(y))
    for i in range(len(y)):
        out[i] = y[i]
    return out


def jit_cached(fn, functions=None):
    """:func:`rlvstab.vehicle.compiled.jit_cached` of ``fn`` keyed on ``functions``
    (default: every function of the booster step)."""
    return _jit_cached(fn, (*_SHARED, booster_step) if functions is None else functions)


@functools.lru_cache(maxsize=1)
def _compiled():
    """The compiled :func:`booster_step` (machine code, no data: built once a process)."""
    from numba.extending import register_jitable
    for fn in (*_SHARED, table_coefficients, booster_rhs):
        register_jitable(fn)
    return jit_cached(booster_step)


def _compiled_rhs():
    """:func:`booster_rhs` compiled on its own (for the tests)."""
    _compiled()
    return jit_cached(booster_rhs)


def compiled_booster_step(system):
    """A compiled RK4 step for the booster's 6-DOF ``system``, or ``None``.

    Parameters
    ----------
    system : RigidBody6DOF
        From :func:`rlvstab.dynamics.booster.booster_6dof`.

    Returns
    -------
    callable or None
        ``step(t, x, u, h) -> list of float`` with ``u`` a
        :class:`~rlvstab.dynamics.booster.BoosterInput` whose ``aero_coefficients`` is
        an :class:`AeroTable`'s bound ``coefficients``; equal to ``unrolled_rk4_step(14)
        (system.derivatives, t, x, u, h)``.  ``None`` without numba or for another model.
    """
    body, grav = system.model, system.gravity
    env = getattr(body, "env", None)
    atmosphere = getattr(getattr(env, "density_sound", None), "__self__", None)
    if not (isinstance(body, BoosterBody) and isinstance(grav, EciGravity)
            and grav.field is j2_acceleration_ecef and isinstance(atmosphere, AtmosphereTable)
            and system.n_extra == 1 and numba_available()):
        return None
    kernel = _compiled()
    p = (float(env.omega), float(env.a_m), float(env.b_m), float(env.h_aero_max_m),
         atmosphere.kernel_args(), None, body._mm.kernel_args, body._booster.kernel_args,
         tuple(float(v) for v in grav.field_args), float(env.inv_isp_g0))
    tables = []                  # (AeroTable, p with its arrays): one per configuration
    last = [None, None]          # the last coefficients callable and its p

    def params(coefficients):
        if coefficients is last[0]:
            return last[1]
        table = getattr(coefficients, "__self__", None)
        if not isinstance(table, AeroTable) or coefficients.__func__ is not AeroTable.coefficients:
            raise TypeError("the compiled booster step needs AeroTable.coefficients")
        for known, pk in tables:
            if known is table:
                break
        else:
            pk = p[:5] + (table.kernel_args(),) + p[6:]
            tables.append((table, pk))
        last[0], last[1] = coefficients, pk
        return pk

    ready = [False]

    def step(t, x, u, h):
        # floats, numpy floats and the bool flag as they come: the same numba types
        wind_e, g_res = u[9], u[10]
        ui = (u[0], u[1], u[2], u[3], u[4], u[5], u[6], u[7], u[8], wind_e[0], wind_e[1],
              wind_e[2], g_res[0], g_res[1], g_res[2], u[11])
        xt, pk = tuple(x), params(u[12])
        if not ready[0]:
            # compiled (or loaded) by one process at a time: another one waits for the
            # first's cache (the Python 6-DOF step would cost more than the wait)
            compile_once(kernel, (t, xt, ui, pk, h), wait=True)
            ready[0] = True
        return kernel(t, xt, ui, pk, h).tolist()

    return step


def compile_ahead(vehicle, setup) -> bool:
    """Compile (or load from numba's disk cache) the step of ``booster_6dof(vehicle,
    setup.env)`` before a flight needs it: one step at rest on the pad, through the
    flights' own argument path (the same numba types, one signature).  The report's
    worker does it while the main process flies the perfect-attitude mission, so the
    closed loop loads it (:func:`~rlvstab.vehicle.compiled.compile_once`).  ``False``
    without numba or for other models."""
    from rlvstab.dynamics.booster import BoosterInput, booster_6dof
    step = compiled_booster_step(booster_6dof(vehicle, setup.env))
    if step is None:
        return False
    r = [float(v) for v in setup.r_pad_e]
    w = float(setup.env.omega)
    x = [*r, -w * r[1], w * r[0], 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1000.0]
    u = BoosterInput(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, 0.0),
                     (0.0, 0.0, 0.0), True, vehicle.aero.full_vehicle.coefficients)
    step(0.0, x, u, 0.01)
    return True
