"""The perfect-attitude RK4 step compiled with numba (the campaigns' hot path).

:func:`compiled_translational_step` returns a drop-in for :func:`rlvstab.missions.guidance.
translational_step` with :meth:`rlvstab.dynamics.translational.TranslationalDynamics.
derivatives` (Eq. 7 in ECEF with Eq. 26, Sec. V.A), or ``None`` when numba is not
installed or the models are not the standard ones (an :class:`~rlvstab.environment.
atmosphere.AtmosphereTable` atmosphere and :class:`~rlvstab.vehicle.aerodynamics.AeroTable`
coefficients).  As in :mod:`rlvstab.missions.booster_kernel`, nothing is written twice:
the step compiles the very functions of the Python path (``numba.extending.
register_jitable``; the Python callers keep the plain functions):

- :func:`rlvstab.sim.engine.rk4_step` (the RK4 formulas),
- :func:`rlvstab.dynamics.translational.translational_rates` with :func:`~rlvstab.
  dynamics.translational.aero_acceleration_point` (Eqs. 10-15), :func:`~rlvstab.dynamics.
  translational.altitude_fast`, :func:`rlvstab.environment.gravity.j2_acceleration_ecef`
  (Eq. 5), :func:`rlvstab.environment.atmosphere.grid_density_sound`, :func:`rlvstab.
  vehicle.angles.aero_angles` and :func:`rlvstab.vehicle.aerodynamics.bilinear_cell`,
- :func:`rlvstab.missions.guidance.floor_propellant` (a depleted tank stays at zero).

The compiled code does the same IEEE operations in the same order (no fast-math, the same
libm), so a flight is bit-identical to the Python path (tested on whole flights).  The
Python step costs about 60 us (four right-hand sides of about 15 us), the compiled one a
few: a perfect-attitude flight makes about 3 800 steps.  The step is used only once a
process has numba loaded or has flown :data:`COMPILE_AFTER_STEPS` Python steps (a campaign
worker's second flight), so ``rlvstab simulate`` does not pay numba's import (about 0.5 s)
for one flight.
"""

from __future__ import annotations

import functools
import math
import sys
import time

import numpy as np

from rlvstab.dynamics.translational import (TranslationalDynamics, aero_acceleration_point,
                                            altitude_fast, translational_rates)
from rlvstab.environment.atmosphere import AtmosphereTable, grid_density_sound, isothermal_top
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.missions.booster_kernel import jit_cached, numba_available, table_coefficients
from rlvstab.missions.guidance import floor_propellant, translational_step
from rlvstab.sim.engine import rk4_step
from rlvstab.vehicle.aerodynamics import AeroTable, bilinear_cell
from rlvstab.vehicle.angles import aero_angles
from rlvstab.vehicle.compiled import compile_once

__all__ = ["COMPILE_AFTER_STEPS", "compile_ahead", "compiled_translational_step",
           "count_python_steps", "use_compiled"]

#: Python steps a process flies before the compiled step is used (numba not yet loaded)
COMPILE_AFTER_STEPS = 3000
_python_steps = {"n": 0}

#: every function the compiled step calls, compiled from these same objects
_SHARED = (rk4_step, translational_rates, aero_acceleration_point, altitude_fast,
           j2_acceleration_ecef, grid_density_sound, isothermal_top, aero_angles,
           bilinear_cell, table_coefficients, floor_propellant)


def translational_rhs(t, x, up):
    """:func:`translational_rates` on plain floats: ``up = (u, p)``, the held inputs
    ``(thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz, m_struct)`` and ``p = (consts,
    density_args, coefficient_args)`` (the table arrays)."""
    u, p = up
    thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz, m_struct = u
    consts, dens_args, coef_args = p
    return translational_rates(x, thrust, xbx, xby, xbz, wx, wy, wz, grx, gry, grz, m_struct,
                               consts, grid_density_sound, dens_args, table_coefficients,
                               coef_args)


def translational_kernel_step(t, x, u, p, h):
    """One RK4 step (:func:`rk4_step`) of :func:`translational_rhs`, the propellant floored
    (:func:`floor_propellant`); the state as an array."""
    y = floor_propellant(rk4_step(translational_rhs, t, x, (u, p), h))
    out = np.empty(len(y))
    for i in range(len(y)):
        out[i] = y[i]
    return out


@functools.lru_cache(maxsize=1)
def _compiled():
    """The compiled :func:`translational_kernel_step` (machine code: built once a process)."""
    from numba.extending import register_jitable
    for fn in (*_SHARED, translational_rhs):
        register_jitable(fn)
    return jit_cached(translational_kernel_step, (*_SHARED, translational_rhs,
                                                  translational_kernel_step))


def count_python_steps(n: int) -> None:
    """Add ``n`` Python steps to the process's count (:data:`COMPILE_AFTER_STEPS`)."""
    _python_steps["n"] += int(n)


def use_compiled() -> bool:
    """Whether a new flight should use the compiled step: numba is installed and either
    already loaded in this process or :data:`COMPILE_AFTER_STEPS` Python steps were flown."""
    if "numba" not in sys.modules and _python_steps["n"] < COMPILE_AFTER_STEPS:
        return False
    return numba_available()


def compiled_translational_step(dynamics: TranslationalDynamics):
    """A compiled perfect-attitude step for ``dynamics``, or ``None``.

    Parameters
    ----------
    dynamics : TranslationalDynamics
        The perfect-attitude right-hand side of the flight.

    Returns
    -------
    callable or None
        ``step(t, x, dt, u) -> list of float`` with ``u`` a :class:`~rlvstab.dynamics.
        translational.TranslationalInput`; equal to ``translational_step(dynamics.
        derivatives, t, x, dt, u)``, which it calls when ``aero_coefficients`` is not an
        :class:`AeroTable`'s bound ``coefficients``.  ``None`` without numba or for
        another atmosphere.
    """
    env = dynamics.env
    atmosphere = getattr(env.density_sound, "__self__", None)
    if not (isinstance(atmosphere, AtmosphereTable)
            and getattr(env.density_sound, "__func__", None) is AtmosphereTable.density_sound
            and numba_available()):
        return None
    kernel = _compiled()
    consts, dens_args = env.kernel_consts(), atmosphere.kernel_args()
    last = [None, None]          # the last coefficients callable and its p

    def params(coefficients):
        if coefficients is last[0]:
            return last[1]
        table = getattr(coefficients, "__self__", None)
        ok = isinstance(table, AeroTable) \
            and getattr(coefficients, "__func__", None) is AeroTable.coefficients
        last[0], last[1] = coefficients, (consts, dens_args, table.kernel_args()) if ok else None
        return last[1]

    python_rhs = dynamics.derivatives

    def step(t, x, dt, u):
        p = params(u[5])
        if p is None:        # other coefficient models: the Python step
            return translational_step(python_rhs, t, x, dt, u)
        xb, w, g = u[1], u[2], u[3]
        ui = (float(u[0]), float(xb[0]), float(xb[1]), float(xb[2]), float(w[0]),
              float(w[1]), float(w[2]), float(g[0]), float(g[1]), float(g[2]), float(u[4]))
        args = (float(t), tuple(x), ui, p, float(dt))
        if not _ready["ok"] and not _ready_now(kernel, args):
            return translational_step(python_rhs, t, x, dt, u)   # compiled elsewhere
        return kernel(*args).tolist()

    return step


#: whether this process has the compiled step, and when to ask again while another
#: process compiles it (monotonic time, s)
_ready = {"ok": False, "retry_s": -math.inf}
#: seconds between two looks at another process's compile (the Python step meanwhile)
RETRY_S = 0.25


def _ready_now(kernel, args) -> bool:
    """Whether ``kernel`` is callable now (:func:`~rlvstab.vehicle.compiled.compile_once`,
    not waiting): the first process that needs it compiles it, the others fly the
    bit-identical Python step and look again every :data:`RETRY_S` until they load it."""
    now = time.monotonic()
    if now < _ready["retry_s"]:
        return False
    if compile_once(kernel, args, wait=False):
        _ready["ok"] = True
        return True
    _ready["retry_s"] = now + RETRY_S
    return False


def compile_ahead(setup) -> bool:
    """Compile (or load from numba's disk cache) the perfect-attitude step of
    ``setup.env`` before a flight needs it: one step at rest on the pad, through the
    flights' own argument path (the same numba types, one signature), not waiting for
    another process's compile.  The report's worker does it as its first task; the
    processes that need the step meanwhile fly the Python step.  ``False`` without numba
    or for other models."""
    from rlvstab.dynamics.translational import TranslationalInput
    step = compiled_translational_step(TranslationalDynamics(setup.env))
    if step is None:
        return False
    r = [float(v) for v in setup.r_pad_e]
    w = float(setup.env.omega)
    up = tuple(v / math.sqrt(sum(c * c for c in r)) for v in r)
    x = [*r, -w * r[1], w * r[0], 0.0, 1000.0]
    step(0.0, x, 0.01, TranslationalInput(0.0, up, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                          1000.0, setup.full_coefficients))
    return _ready["ok"]
