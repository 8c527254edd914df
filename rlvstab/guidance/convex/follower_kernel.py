"""The convex follower's command compiled with numba (the campaigns' per-step guidance).

:func:`compiled_command` returns a drop-in for the Python :func:`~rlvstab.guidance.
convex.follower.follow_command` of a :class:`~rlvstab.guidance.convex.follower.
ConvexDescentGuidance` (what its ``command`` does between re-plans: the plan's reference,
the PD correction through the aerodynamic response of the body axis, Eq. 13, the damped
Gauss-Newton step, the cone about ``-v_air``, the tilt cap and the rate bounds), or
``None`` when numba is not installed or the models are not the standard ones (an
:class:`~rlvstab.environment.atmosphere.AtmosphereTable` atmosphere and
:class:`~rlvstab.vehicle.aerodynamics.AeroTable` coefficients).  As in
:mod:`rlvstab.missions.translational_kernel`, nothing is written twice: the kernel
compiles the Python path's own functions (``numba.extending.register_jitable``; the
Python callers keep the plain functions):

- :func:`~rlvstab.guidance.convex.follower.follow_command`,
  :func:`~rlvstab.guidance.convex.follower.follow_target` and their float 3-vector
  helpers (:func:`~rlvstab.guidance.convex.follower.plan_reference`, the great-circle
  turns, the Rodrigues rotation, the damped least squares),
- :func:`~rlvstab.guidance.convex.aero.response_pair` (Eq. 13 off the base-first axis),
- :func:`rlvstab.environment.atmosphere.grid_density_sound` and
  :func:`rlvstab.vehicle.compiled.table_coefficients` (:func:`~rlvstab.vehicle.
  aerodynamics.bilinear_cell`), the tables' formulas.

The compiled code does the same IEEE operations in the same order (no fast-math, the same
libm); its 3x3 products and LAPACK solve are numba's calls of the BLAS/LAPACK routines
numpy calls, which :func:`linalg_agrees` checks on a probe before the kernel is used.  A
flight is bit-identical to the Python path (tested on whole flights).  The Python
command costs about 100 us between re-plans, the compiled one a few: a severe DRL flight
gives about 900 (about 0.08 s of CPU per flight).  The kernel is used once a process has
given :data:`COMPILE_AFTER_COMMANDS` Python commands (from a campaign worker's second
flight on), whether numba is loaded or not, if numba's disk cache holds it: loading the
compiled command and the probe takes about 0.3-0.6 s, more than one flight saves, so a
single ``rlvstab simulate`` (the closed loop's too, which has numba loaded) stays in
Python.  Compiling them costs far more (about 17 s and 8 s of CPU, some 250 flights'
worth: 105 us a Python command against 10 us compiled, measured): a process compiles
them only after :data:`COMPILE_COLD_AFTER_COMMANDS` Python commands (about 50 flights),
more than a report's process gives (at most about a dozen convex flights), so the first
report after an install stays in Python; a campaign worker compiles them after its 50th
flight (about 5 s of CPU later than it did), one process at a time.
"""

from __future__ import annotations

import functools

import numpy as np

from rlvstab.environment.atmosphere import AtmosphereTable, grid_density_sound, isothermal_top
from rlvstab.guidance.convex import follower as _fol
from rlvstab.guidance.convex.aero import _direction_acceleration3, _tangent_pair, response_pair
from rlvstab.vehicle.aerodynamics import AeroTable, bilinear_cell
from rlvstab.vehicle.compiled import jit_cached, numba_available, on_disk, table_coefficients

__all__ = ["COMPILE_AFTER_COMMANDS", "COMPILE_COLD_AFTER_COMMANDS", "compiled_command",
           "linalg_agrees", "use_compiled"]

#: Python commands a process gives before the compiled command is used (one recovery
#: flight: about 900 in the DRL, 1 100 in the closed-loop DRL)
COMPILE_AFTER_COMMANDS = 500
#: Python commands a process gives before it compiles the command and the probe when
#: numba's disk cache does not hold them (about 50 flights; their compile, about 24 s of
#: CPU, is worth about 250 flights' commands at the 95 us a compiled command saves)
COMPILE_COLD_AFTER_COMMANDS = 50_000

#: every function the compiled command calls, compiled from these same objects
_SHARED = (_fol.follow_command, _fol.follow_target, _fol.blended_reference,
           _fol.plan_reference, _fol._lerp3, _fol._blend3, _fol._dot3, _fol._norm3,
           _fol._cross3, _fol._rotate_towards3, _fol._air_relative3, _fol._into_cone3,
           _fol._cap_tilt3, _fol._flare_bound, _fol._damped_lstsq, _fol._prior_lstsq,
           response_pair,
           _direction_acceleration3, _tangent_pair, grid_density_sound, isothermal_top,
           bilinear_cell, table_coefficients)


def searchsorted_right(ts, t_s):
    """``bisect_right(ts, t_s)`` on a sorted array (the node search of
    :func:`~rlvstab.guidance.convex.follower.plan_reference`)."""
    return np.searchsorted(ts, t_s, side="right")


def follower_kernel_command(t_s, r, v, wind, m_kg, g, plans, cmd, prm, density_args,
                            coefficient_args):
    """:func:`~rlvstab.guidance.convex.follower.follow_command` with the tables' formulas
    on their arrays (``density_args``: :meth:`AtmosphereTable.kernel_args`,
    ``coefficient_args``: :meth:`AeroTable.kernel_args`)."""
    return _fol.follow_command(t_s, r, v, wind, m_kg, g, plans, cmd, prm, grid_density_sound,
                               density_args, table_coefficients, coefficient_args, True,
                               searchsorted_right)


def linalg_probe(gain, res, basis, diff, tb, damping):
    """The command's linear algebra on arrays: the full and the turn-only damped solves
    (:func:`~rlvstab.guidance.convex.follower._damped_lstsq`) and the response's product
    ``diff.T @ tb.T`` (:func:`~rlvstab.guidance.convex.aero.response_pair`)."""
    return (_fol._damped_lstsq(gain, res, damping),
            basis @ _fol._damped_lstsq(gain @ basis, res, damping), diff.T @ tb.T)


@functools.lru_cache(maxsize=1)
def _compiled():
    """The compiled ``(follower_kernel_command, linalg_probe)`` (machine code: built once
    a process, cached on disk)."""
    from numba.extending import register_jitable
    for fn in (*_SHARED, searchsorted_right):
        register_jitable(fn)
    functions = (*_SHARED, searchsorted_right, follower_kernel_command, linalg_probe)
    return jit_cached(follower_kernel_command, functions), jit_cached(linalg_probe, functions)


@functools.lru_cache(maxsize=1)
def linalg_agrees() -> bool:
    """Whether the compiled linear algebra (numba's BLAS and LAPACK calls) gives numpy's
    floats on a fixed probe of 300 gains of the command's shape (the identity plus an
    aerodynamic response of any size, a tangent basis, a response difference)."""
    probe = _compiled()[1]
    rng = np.random.default_rng(20261224)
    for _ in range(300):
        gain = np.eye(3) + rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-3.0, 2.0)
        res = rng.normal(size=3) * 10.0 ** rng.uniform(-2.0, 2.0)
        t1, t2 = _tangent_pair(tuple((lambda x: x / np.linalg.norm(x))(
            rng.normal(size=3)).tolist()))
        basis = np.array((t1[0], t2[0], t1[1], t2[1], t1[2], t2[2])).reshape(3, 2)
        diff = rng.normal(size=(2, 3)) * 10.0 ** rng.uniform(-2.0, 3.0)
        args = (gain, res, basis, diff, np.ascontiguousarray(basis), 0.25)
        if not all(np.array_equal(a, b) for a, b in zip(probe(*args), linalg_probe(*args))):
            return False
    return True


def use_compiled() -> bool:
    """Whether a new follower should use the compiled command: numba is installed, this
    process has given :data:`COMPILE_AFTER_COMMANDS` Python commands and the command and
    the probe are compiled or in numba's disk cache (:func:`~rlvstab.vehicle.compiled.
    on_disk`), or it has given :data:`COMPILE_COLD_AFTER_COMMANDS` (they compile)."""
    n = _fol._PYTHON_COMMANDS["n"]
    if n < COMPILE_AFTER_COMMANDS or not numba_available():
        return False
    if n >= COMPILE_COLD_AFTER_COMMANDS:
        return True
    return all(bool(d.signatures) or on_disk(d) for d in _compiled())


def _standard_models(guidance) -> tuple | None:
    """``(density_args, coefficient_args)`` of the follower's atmosphere and coefficients
    when they are an :class:`AtmosphereTable`'s and an :class:`AeroTable`'s bound
    methods, else ``None``."""
    atm, coef = guidance.atmosphere, guidance.coefficients
    table = getattr(atm, "__self__", None)
    aero = getattr(coef, "__self__", None)
    if not (isinstance(table, AtmosphereTable)
            and getattr(atm, "__func__", None) is AtmosphereTable.density_sound
            and isinstance(aero, AeroTable)
            and getattr(coef, "__func__", None) is AeroTable.coefficients):
        return None
    return table.kernel_args(), aero.kernel_args()


def compiled_command(guidance):
    """A compiled command for ``guidance``, or ``None``.

    Parameters
    ----------
    guidance : ConvexDescentGuidance
        The follower (its models, settings and, at each call, its plans and command in
        force).

    Returns
    -------
    callable or None
        ``command(guidance, t_s, r, v, wind, m_kg, g) -> (e, thrust_n, turn_limited,
        thrust_limited, cone_exceeded)`` (float 3-tuples in, as for
        :func:`~rlvstab.guidance.convex.follower.follow_command`), equal to the Python
        path's; ``None`` without numba, before :func:`use_compiled`, for other models or
        where :func:`linalg_agrees` fails.
    """
    models = _standard_models(guidance)
    if models is None or not use_compiled() or not linalg_agrees():
        return None
    kernel = _compiled()[0]
    dens_args, coef_args = models

    def command(gd, t_s, r, v, wind, m_kg, g):
        act, prev = gd.active, gd.previous
        nodes = act.node_arrays()
        plans = (nodes, act.t0_s, nodes if prev is None else prev.node_arrays(),
                 act.t0_s if prev is None else prev.t0_s, prev is not None,
                 float(gd.t_switch_s), float(gd.t_final_s))
        e, thrust = gd._e_cmd, gd._thrust_cmd
        cmd = ((0.0, 0.0, 0.0) if e is None else tuple(e.tolist()), e is not None,
               0.0 if thrust is None else float(thrust), thrust is not None,
               float(gd._t_cmd))
        return kernel(float(t_s), r, v, wind, float(m_kg), g, plans, cmd, gd._prm,
                      dens_args, coef_args)

    return command
