"""Successive convexification of the powered descent with aerodynamics (trust regions).

Each iteration linearises the drag of the stage flown base first (optionally the table's
drag and lift off the axis with the body axis along the thrust,
:mod:`rlvstab.guidance.convex.aero`, then with a trust region on the thrust acceleration
too) and the optional dynamic-pressure ceiling about the last iterate (:func:`linearise`),
solves the convex subproblem of :class:`~rlvstab.guidance.convex.problem.DescentSOCP`
and takes its solution as the next reference.  A virtual control on the velocity
dynamics keeps every subproblem feasible; the iteration has converged when the plan obeys
the nonlinear aerodynamics to a velocity defect per node (:func:`dynamics_defect`) and
the iterate no longer moves (Mao, Szmuk & Açıkmeşe 2016; Malyuta et al. 2022).
:func:`plan_descent` runs it for one time of flight, :func:`plan_free_time` adds the 1-D
search on the time of flight.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from rlvstab.guidance.convex.aero import (aero_acceleration_nodes, air_at, air_nodes,
                                         direction_jacobians)
from rlvstab.guidance.convex.problem import DescentSOCP

__all__ = ["DescentPlan", "linearise", "dynamics_defect", "plan_descent", "plan_free_time",
           "initial_guess", "resample_plan"]

#: Scale of the dynamic-pressure rows of the subproblem, Pa.
Q_SCALE_PA = 1.0e4
_DH_M = 50.0
#: Weight of the thrust-acceleration trust region (scaled units) when the lift is modelled.
TRUST_U = 30.0


@dataclass
class DescentPlan:
    """A planned descent (pad frame, SI).

    Attributes
    ----------
    t_s : numpy.ndarray
        Node times from the plan's start, s.
    r_m, v_mps, u_mps2 : numpy.ndarray, shape (n, 3)
        Position, velocity and thrust acceleration at the nodes.
    m_kg, sigma_mps2 : numpy.ndarray, shape (n,)
        Mass and thrust-acceleration slack.
    converged : bool
        Virtual control below tolerance and iterate settled.
    status : str
        ``"converged"``, ``"max-iterations"`` (defect below 1 m/s but not settled),
        ``"infeasible (virtual control ...)"`` (the nonlinear problem has no solution
        near the iterate: the virtual control could not be driven out) or the solver's
        failure status.
    iterations : int
        Convex subproblems solved.
    max_virtual_mps : float
        Largest velocity defect of the last iterate against the nonlinear drag
        (:func:`dynamics_defect`), m/s.
    solve_times_s : list of float
        Solver time of each subproblem, s.
    """

    t_s: np.ndarray
    r_m: np.ndarray
    v_mps: np.ndarray
    u_mps2: np.ndarray
    m_kg: np.ndarray
    sigma_mps2: np.ndarray
    converged: bool
    status: str
    iterations: int
    max_virtual_mps: float
    solve_times_s: list = field(default_factory=list)
    wall_time_s: float = 0.0

    @property
    def thrust_n(self) -> np.ndarray:
        """Thrust magnitude at the nodes, N."""
        return self.m_kg * np.linalg.norm(self.u_mps2, axis=1)

    @property
    def propellant_kg(self) -> float:
        """Propellant the plan burns, kg."""
        return float(self.m_kg[0] - self.m_kg[-1])


def _drag_terms(r, v, m, spec, atmosphere, cd_of_mach, wind, cd_nodes=None):
    """Drag ``D = -(rho S C_D / 2 m)|v_a| v_a`` and its derivatives at nodes.

    ``C_D`` is ``cd_of_mach`` (base first) or, when given, ``cd_nodes[k]`` (the table's
    value at the reference's ``alpha_eff``).
    """
    r, v, m = (np.asarray(x, dtype=float) for x in (r, v, m))
    va = v - wind
    h = r[:, 2]
    rho, a_snd = air_nodes(r, atmosphere)
    rho_hi = air_at(h + _DH_M, atmosphere)[0]
    rho_lo = air_at(h - _DH_M, atmosphere)[0]
    drho = (rho_hi - rho_lo) / (2.0 * _DH_M)
    sp = np.linalg.norm(va, axis=1)
    q = 0.5 * rho * sp * sp
    q_v = rho[:, None] * va
    q_h = 0.5 * sp * sp * drho
    dlnrho = np.divide(drho, rho, out=np.zeros_like(rho), where=rho > 0.0)
    live = (rho > 0.0) & (sp > 0.0)
    if cd_nodes is None:
        cd = np.array([cd_of_mach(float(x)) if ok else 0.0
                       for x, ok in zip(sp / a_snd, live)])
    else:
        cd = np.asarray(cd_nodes, dtype=float)
    kk = np.where(live, 0.5 * rho * spec.s_ref_m2 * cd / m, 0.0)
    d = -(kk * sp)[:, None] * va
    sp_safe = np.where(live, sp, 1.0)
    d_v = -kk[:, None, None] * (sp[:, None, None] * np.eye(3)
                                + np.einsum("ki,kj->kij", va, va) / sp_safe[:, None, None])
    d_h = d * dlnrho[:, None]
    return d, d_v, d_h, q, q_v, q_h, dlnrho


def linearise(ref: dict, spec, atmosphere, cd_of_mach, wind_mps=(0.0, 0.0, 0.0),
              coefficients=None) -> dict:
    """Drag, lift, pointing and dynamic-pressure data of a reference trajectory.

    Parameters
    ----------
    ref : dict
        ``{"r", "v", "m"}`` at the nodes (SI; ``r[:, 2]`` the height above the pad), and
        ``"u"`` (thrust acceleration) for the lift.
    spec : DescentSpec
    atmosphere : callable
        ``altitude_m -> (density_kgpm3, speed_of_sound_mps)``.
    cd_of_mach : callable
        ``mach -> C_D`` of the stage flown base first.
    wind_mps : array_like, shape (3,)
        Wind assumed over the descent (pad frame), m/s.
    coefficients : callable, optional
        ``(alpha_eff_rad, mach) -> (C_D, C_L, ...)``, the stage's table off the axis: the
        drag takes ``C_D`` at the reference's ``alpha_eff`` (body axis along the thrust)
        and its dependence on the thrust direction, lift included, is linearised
        (:func:`rlvstab.guidance.convex.aero.direction_jacobians`).
        ``None``: base-first drag only (``cd_of_mach``).  A reference without ``"u"``
        (the first straight line) is linearised without lift.

    Returns
    -------
    dict
        ``d_const, d_v, d_z, d_h, l_u`` (the affine aerodynamic model ``D ~ d_const + d_v
        v + d_z z + d_h r_z + l_u u`` per node), ``axis, cos_k`` (pointing cone per
        node), ``q_v, q_h, q_rhs``
        (linearised dynamic-pressure ceiling, scaled by :data:`Q_SCALE_PA`).
    """
    r, v, m = ref["r"], ref["v"], ref["m"]
    wind = np.asarray(wind_mps, dtype=float)
    z = np.log(m)
    n = len(m)
    l_u, cd_nodes = np.zeros((n, 3, 3)), None
    lift = coefficients is not None and ref.get("u") is not None and spec.s_ref_m2 > 0.0
    if lift:
        l_u, cd_nodes = direction_jacobians(r, v, ref["u"], m, spec, atmosphere,
                                            coefficients, wind)
    d, d_v, d_h, q, q_v, q_h, dlnrho = _drag_terms(r, v, m, spec, atmosphere, cd_of_mach,
                                                   wind, cd_nodes)
    if lift:  # the whole aerodynamic acceleration at the reference; the lift ~ Q, rho, 1/m
        a_ref = aero_acceleration_nodes(r, v, ref["u"], m, spec.s_ref_m2, atmosphere,
                                        coefficients, wind)
        va = v - wind
        sp2 = np.maximum(np.einsum("ki,ki->k", va, va), 1e-12)
        d_v = d_v + np.einsum("ki,kj->kij", a_ref - d, 2.0 * va / sp2[:, None])
        d = a_ref
        d_h = d * dlnrho[:, None]
    d_z = -d
    d_const = (d - np.einsum("kij,kj->ki", d_v, v) - d_z * z[:, None]
               - d_h * r[:, 2:3])
    va = v - wind
    speed = np.linalg.norm(va, axis=1)
    active = speed > spec.pointing_speed_mps
    # the last nodes carry the tilt limit instead (the reference's speed there is small at
    # convergence, but a first straight-line guess would pit the two cones against each
    # other and make the subproblem infeasible)
    active[len(m) - spec.terminal_tilt_nodes:] = False
    axis = np.zeros_like(v)
    axis[:, 2] = 1.0
    axis[active] = -va[active] / speed[active, None]
    cos_k = np.where(active, math.cos(spec.pointing_half_angle_rad), -1.0)
    q_rhs = (spec.q_max_pa - q + np.einsum("ki,ki->k", q_v, v) + q_h * r[:, 2]) \
        if math.isfinite(spec.q_max_pa) else np.full(len(m), 1e9)
    return {"d_const": d_const, "d_v": d_v, "d_z": d_z, "d_h": d_h, "l_u": l_u,
            "trust_u": TRUST_U if np.any(l_u) else 0.0, "axis": axis,
            "cos_k": cos_k, "q_v": q_v / Q_SCALE_PA, "q_h": q_h / Q_SCALE_PA,
            "q_rhs": q_rhs / Q_SCALE_PA if math.isfinite(spec.q_max_pa) else q_rhs,
            "q_pa": q}


def dynamics_defect(plan_r, plan_v, plan_u, plan_m, t_flight_s, g_mps2, spec, atmosphere,
                    cd_of_mach, wind_mps=(0.0, 0.0, 0.0), coefficients=None) -> float:
    """Largest velocity defect of a trajectory against the nonlinear aerodynamics, m/s.

    The trapezoidal velocity update with the true aerodynamic acceleration at the nodes,
    ``v[k+1] - v[k] - dt/2 (u[k] + u[k+1] + 2 g + D[k] + D[k+1])``: how far a plan built
    on the linearised model is from obeying the nonlinear one.  ``t_flight_s`` is the time
    of flight (uniform nodes) or the array of node times.  ``D`` is the base-first
    drag (``cd_of_mach``) or, with ``coefficients``, Eq. (13)'s drag and lift with the body
    axis along the thrust (:func:`rlvstab.guidance.convex.aero.aero_acceleration_nodes`).
    """
    n = len(plan_m)
    t = np.asarray(t_flight_s, dtype=float)
    dt = (np.diff(t) if t.ndim else np.full(n - 1, float(t) / (n - 1)))[:, None]
    wind = np.asarray(wind_mps, dtype=float)
    if coefficients is not None and spec.s_ref_m2 > 0.0:
        d = aero_acceleration_nodes(plan_r, plan_v, plan_u, plan_m, spec.s_ref_m2,
                                    atmosphere, coefficients, wind)
    else:
        d = _drag_terms(plan_r, plan_v, plan_m, spec, atmosphere, cd_of_mach, wind)[0]
    acc = plan_u + np.asarray(g_mps2, dtype=float) + d
    res = plan_v[1:] - plan_v[:-1] - 0.5 * dt * (acc[:-1] + acc[1:])
    return float(np.max(np.abs(res)))


def initial_guess(r0_m, v0_mps, m0_kg, t_flight_s, n, spec, fractions=None) -> dict:
    """A straight-line first reference: position and velocity linear to zero in time.

    The mass falls linearly by the propellant of a mid-range thrust burn.  ``fractions``:
    the node times as fractions of the time of flight (default uniform).
    """
    s = (np.linspace(0.0, 1.0, n) if fractions is None
         else np.asarray(fractions, dtype=float))[:, None]
    r = (1.0 - s) * np.asarray(r0_m, float)
    v = (1.0 - s) * np.asarray(v0_mps, float)
    burn = 0.5 * (spec.thrust_min_n + spec.thrust_max_n) * spec.alpha_spm * t_flight_s
    m_end = max(m0_kg - 0.25 * burn, spec.dry_mass_kg)
    m = m0_kg + (m_end - m0_kg) * s[:, 0]
    return {"r": r, "v": v, "m": m}


#: Status prefix of a plan given up by the ``stall`` test of :func:`plan_descent`.
STALLED = "stalled"
#: The time-of-flight search's stall test ``(iterations, velocity defect m/s)``.  Measured
#: from the DRL re-ignition state (25 km, 1 400 m/s): at the times of flight that land
#: (100-120 s) the defect is below 10 m/s after 3-6 iterations and converges in 8-36; at
#: 40, 60, 80 and 90 s it stays at 1 200-3 000, 400-900, 240-400 and 100-160 m/s (no
#: landing in 80 iterations), and 95 s hangs at 32 m/s before its lift stage.  The
#: search had spent 7.3 of its 13.6 s on the first three.
SEARCH_STALL = (10, 50.0)


def plan_descent(socp: DescentSOCP, r0_m, v0_mps, m0_kg, t_flight_s, g_mps2, atmosphere,
                 cd_of_mach, *, wind_mps=(0.0, 0.0, 0.0), ref=None, max_iter: int = 40,
                 tol_defect_mps: float = 0.05, tol_propellant: float = 1e-3,
                 coefficients=None, start=None, stall=None) -> DescentPlan:
    """Fuel-optimal descent for a fixed time of flight by successive convexification.

    Parameters
    ----------
    socp : DescentSOCP
        The parametrised subproblem (built once, reused).
    r0_m, v0_mps : array_like, shape (3,)
        Initial position and velocity, pad frame.
    m0_kg : float
        Initial mass.
    t_flight_s : float
        Time of flight.
    g_mps2 : array_like, shape (3,)
        Uniform gravity in the pad frame.
    atmosphere, cd_of_mach : callable
        As for :func:`linearise`.
    wind_mps : array_like
        Wind assumed over the descent.
    ref : dict, optional
        First reference ``{"r", "v", "m"}`` and optionally ``"u"`` (default
        :func:`initial_guess`), e.g. the previous plan shifted in time (warm start).
    max_iter : int
        Most subproblems solved (with ``coefficients`` and no thrust in ``ref``: first
        up to ``max_iter`` for the drag-only plan that starts the lift's iteration, then
        up to ``max_iter`` more).
    tol_defect_mps : float
        Convergence: the iterate obeys the nonlinear drag model to this velocity defect
        per node (:func:`dynamics_defect`), m/s ...
    tol_propellant : float
        ... and its propellant changed by less than this fraction of the initial mass
        since the last iterate.
    coefficients : callable, optional
        The stage's ``(alpha_eff, mach) -> (C_D, C_L, ...)``: model the lift and the drag
        off the axis (:func:`linearise`); ``None``: base-first drag only.
    start : dict, optional
        Where the first node's thrust starts: ``{"direction", "angle_rad", "thrust_n"}``
        (:meth:`~rlvstab.guidance.convex.problem.DescentSOCP.coefficients`), e.g. the
        command in force at a re-plan, or the body axis at ignition.
    stall : (int, float), optional
        ``(iterations, defect_mps)``: give up when the velocity defect (the virtual
        control the iterate needs) is still above ``defect_mps`` after that many
        iterations of a stage: the time of flight is too short to land (the time-of-flight
        search, :func:`plan_free_time`).  A drag-only stage that gives up ends the plan
        (its lift stage would start from an infeasible reference).  Default: no test.

    Returns
    -------
    DescentPlan
    """
    wall0 = time.perf_counter()
    n = socp.n
    times, status, sol, it0 = [], "max-iterations", None, 0
    if coefficients is not None and (ref is None or ref.get("u") is None):
        # the lift's linearisation needs a thrust direction: start from the drag-only plan
        first = plan_descent(socp, r0_m, v0_mps, m0_kg, t_flight_s, g_mps2, atmosphere,
                             cd_of_mach, wind_mps=wind_mps, ref=ref, max_iter=max_iter,
                             tol_defect_mps=tol_defect_mps, tol_propellant=tol_propellant,
                             start=start, stall=stall)
        if first.status.startswith(STALLED):
            return first
        it0, times = first.iterations, list(first.solve_times_s)
        if len(first.t_s):
            ref = resample_plan(first, first.t_s)
    if ref is None:
        ref = initial_guess(r0_m, v0_mps, m0_kg, t_flight_s, n, socp.spec, socp.grid)
    converged, it = False, it0
    vc = math.inf
    for it in range(it0 + 1, it0 + max_iter + 1):
        lin = linearise(ref, socp.spec, atmosphere, cd_of_mach, wind_mps, coefficients)
        out = socp.solve(r0_m=r0_m, v0_mps=v0_mps, m0_kg=m0_kg, t_flight_s=t_flight_s,
                         g_mps2=g_mps2, ref=ref, lin=lin, start=start)
        if "r" not in out:
            status = str(out["status"])
            break
        times.append(float(out.get("solve_time_s") or 0.0))
        vc = dynamics_defect(out["r"], out["v"], out["u"], out["m"], out["t"], g_mps2,
                             socp.spec, atmosphere, cd_of_mach, wind_mps, coefficients)
        d_prop = abs(float(out["m"][-1] - ref["m"][-1])) / m0_kg
        sol = out
        ref = {"r": out["r"], "v": out["v"], "m": out["m"], "u": out["u"]}
        if vc < tol_defect_mps and d_prop < tol_propellant:
            converged, status = True, "converged"
            break
        if stall is not None and it - it0 >= stall[0] and vc > stall[1]:
            status = f"{STALLED} (virtual control {vc:.1f} m/s after {it} iterations)"
            break
    if not converged and sol is not None and vc > 1.0 and not status.startswith(STALLED):
        status = f"infeasible (virtual control {vc:.1f} m/s after {it} iterations)"
    if sol is None:
        empty = np.zeros((0, 3))
        return DescentPlan(np.zeros(0), empty, empty, empty, np.zeros(0), np.zeros(0),
                           False, status, it, math.inf, times,
                           time.perf_counter() - wall0)
    return DescentPlan(sol["t"], sol["r"], sol["v"], sol["u"], sol["m"], sol["sigma"],
                       converged, status, it, vc, times, time.perf_counter() - wall0)


def resample_plan(plan: DescentPlan, t_s) -> dict:
    """A plan's ``{"r", "v", "u", "m"}`` interpolated at the plan times ``t_s`` (a reference)."""
    t_s = np.asarray(t_s, dtype=float)

    def col(a):
        return np.column_stack([np.interp(t_s, plan.t_s, a[:, i]) for i in range(3)])

    return {"r": col(plan.r_m), "v": col(plan.v_mps), "u": col(plan.u_mps2),
            "m": np.interp(t_s, plan.t_s, plan.m_kg)}


def _scaled_ref(plan: DescentPlan, fractions) -> dict:
    """A converged plan resampled on the node fractions of another solve (a reference)."""
    return resample_plan(plan, plan.t_s[-1] * np.asarray(fractions, dtype=float))


def plan_free_time(socp: DescentSOCP, r0_m, v0_mps, m0_kg, g_mps2, atmosphere, cd_of_mach,
                   *, t_bounds_s=(30.0, 200.0), n_scan: int = 7, n_refine: int = 8,
                   wind_mps=(0.0, 0.0, 0.0), max_iter: int = 40,
                   coefficients=None, start=None, stall=SEARCH_STALL) -> tuple:
    """Minimum-propellant time of flight: a scan then a golden-section refinement.

    ``coefficients``, ``start`` and ``stall`` as for :func:`plan_descent` (default
    :data:`SEARCH_STALL`: a time of flight too short to land is given up after 10
    iterations instead of 80).

    Returns
    -------
    (DescentPlan, list)
        The best converged plan (``None`` when no time of flight converges: the start is
        infeasible) and the ``(t_flight_s, propellant_kg or inf)`` pairs tried.
    """
    tried: list = []
    best: list = [None]

    def fuel(tf: float) -> float:
        ref = _scaled_ref(best[0], socp.grid) if best[0] is not None else None
        p = plan_descent(socp, r0_m, v0_mps, m0_kg, tf, g_mps2, atmosphere, cd_of_mach,
                         wind_mps=wind_mps, ref=ref, max_iter=max_iter,
                         coefficients=coefficients, start=start, stall=stall)
        if not p.converged and ref is not None:  # retry from the straight line
            p = plan_descent(socp, r0_m, v0_mps, m0_kg, tf, g_mps2, atmosphere, cd_of_mach,
                             wind_mps=wind_mps, max_iter=max_iter,
                             coefficients=coefficients, start=start, stall=stall)
        f = p.propellant_kg if p.converged and p.m_kg[-1] >= socp.spec.dry_mass_kg \
            else math.inf
        tried.append((tf, f))
        if math.isfinite(f) and (best[0] is None or f < best[0].propellant_kg):
            best[0] = p
            best[0].t_flight_s = tf
        return f

    lo, hi = (float(x) for x in t_bounds_s)
    grid = np.linspace(lo, hi, n_scan)
    vals = [fuel(float(tf)) for tf in grid]
    i = int(np.argmin(vals))
    if not math.isfinite(vals[i]):
        return None, tried
    a = grid[max(i - 1, 0)]
    b = grid[min(i + 1, n_scan - 1)]
    gr = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - gr * (b - a), a + gr * (b - a)
    fc, fd = fuel(c), fuel(d)
    for _ in range(max(0, n_refine - 2)):
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - gr * (b - a)
            fc = fuel(c)
        else:
            a, c, fc = c, d, fd
            d = a + gr * (b - a)
            fd = fuel(d)
    return best[0], tried
