"""Gains studies: choose and fly the trajectory, then analyse it
(:func:`rlvstab.analysis.gain_study.analyse`), or iterate design and closed-loop flight
(Sec. IV.A).  Used by ``rlvstab gains``, ``rlvstab trim``, the report and validation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Union

from rlvstab.analysis.gain_study import GainsAnalysis, analyse, trajectory_columns
from rlvstab.errors import ConfigError
from rlvstab.studies import flights

if TYPE_CHECKING:
    from rlvstab.cache import DiskCache
    from rlvstab.config.schema import Vehicle
    from rlvstab.missions.results import MissionResult
    from rlvstab.studies.store import Store

#: The ``disk`` argument: a store, none, or ``"env"`` (the one of ``$RLVSTAB_CACHE``).
Disk = Union["DiskCache", None, str]

__all__ = ["trajectory_text", "load_result", "outcome_text", "iterate"]


def trajectory_text(mission, attitude: str) -> str:
    """``"drl mission, closed-loop attitude, ctv guidance"``: which trajectory an analysis
    uses (the first line of ``rlvstab gains`` and ``rlvstab trim``)."""
    rec = getattr(mission, "recovery", None)
    law = getattr(rec, "guidance", None) or getattr(rec, "terminal_law", None) or "?"
    return f"{mission.name} mission, {attitude} attitude, {law} guidance"


def load_result(vehicle: Vehicle, mission: str, attitude: str = "perfect", *,
                store: Store | None = None, disk: Disk = "env",
                guidance: str | None = None) -> tuple[MissionResult, str]:
    """The mission result to analyse (no wind), from the caches when possible.

    Parameters
    ----------
    vehicle : Vehicle
    mission : str
        ``'drl'``, ``'rtls'`` or a mission TOML path.
    attitude : str
        ``'perfect'`` or ``'closed-loop'``; the latter falls back to the perfect-attitude
        trajectory when the closed-loop simulator is not available.
    store : Store, optional
        In-process memo of the flights.
    disk : DiskCache or None or ``"env"``
        On-disk store (default: the one of ``$RLVSTAB_CACHE``; ``None``: none).
    guidance : str, optional
        Recovery guidance law overriding the mission file's (``--guidance``).

    Returns
    -------
    (MissionResult, str)
        The result and a one-line description of the trajectory used.

    Raises
    ------
    ConfigError
        The mission cannot be loaded, or has no usable trajectory.
    SimulationError
        The simulation failed.
    """
    from rlvstab.cache import DiskCache
    from rlvstab.missions import load_mission

    m = flights.with_guidance(load_mission(mission), guidance)
    note = ""
    used = attitude
    if attitude == "closed-loop" and not flights.closed_loop_available():
        used = "perfect"
        note = " (closed-loop simulator not available: perfect attitude used instead)"
    if disk == "env":
        disk = DiskCache.from_env()
    res = flights.fly(vehicle, m, attitude=used, store=store, disk=disk)
    tr = getattr(res, "trajectory", None)
    if tr is None or len(tr.time_s) < 2:
        raise ConfigError("the mission has no trajectory to schedule on", source="--mission",
                          value=mission)
    desc = (f"{trajectory_text(m, used)}, no wind, {tr.time_s[0]:.1f}-{tr.time_s[-1]:.1f} s, "
            f"{outcome_text(res)}{note}")
    return res, desc


def outcome_text(res: MissionResult) -> str:
    """``"outcome: touchdown, landed"`` (or NOT landed) of a mission result."""
    outcome = (getattr(res, "meta", None) or {}).get("outcome") or "?"
    try:
        landed = bool(res.landed)
    except (AttributeError, KeyError, TypeError):
        landed = False
    return f"outcome: {outcome}, {'landed' if landed else 'NOT landed'}"


class _ClosedLoopHistory:
    """What the ``simulate`` callback of :func:`iterate_schedule` returns."""

    def __init__(self, result, vehicle):
        from rlvstab.analysis.effectiveness import (
            c_n_alpha_history,
            effectiveness_history,
        )
        self.result = result
        cols = trajectory_columns(result.trajectory)
        h = effectiveness_history(cols, vehicle, c_n_alpha_history(cols, vehicle))
        self.t_s, self.mu_alpha_prime = h.t_s, h.mu_alpha_prime


def iterate(vehicle: Vehicle, mission: str, wn: float = 4.0, zeta: float = 0.8,
            sigma_d: float = 0.2, tol: float = 0.02, max_iter: int = 5,
            gm_min_db: float = 6.0, pm_min_deg: float = 30.0, verify_points: int = 0,
            progress: Callable[[int, Any], None] | None = None, *,
            store: Store | None = None, disk: Disk = "env",
            guidance: str | None = None) -> GainsAnalysis:
    """Design -> closed-loop simulation -> redesign (Sec. IV.A) from the perfect-attitude
    schedule, with :func:`rlvstab.analysis.gains.iterate_schedule`.

    The analysis returned is that of the last closed-loop trajectory with the schedule
    redesigned on it; ``iterations`` lists the relative change of mu_alpha' after each
    simulation.  Each closed-loop flight goes through :func:`rlvstab.studies.flights.fly`
    (memoised in ``store`` and on ``disk``, keyed on the schedule it flies).

    Raises
    ------
    ConfigError
        The closed-loop simulator is not available, or bad tolerances.
    """
    from rlvstab.analysis.gains import check_design, iterate_schedule
    from rlvstab.cache import DiskCache
    from rlvstab.missions import load_mission

    check_design(wn, zeta, sigma_d)
    if not flights.closed_loop_available():
        raise ConfigError("--iterate needs the closed-loop simulator "
                          "(rlvstab.missions.closed_loop.simulate_closed_loop), which is not "
                          "available in this installation", source="--iterate")
    if disk == "env":
        disk = DiskCache.from_env()
    base, _ = load_result(vehicle, mission, "perfect", store=store, disk=disk,
                          guidance=guidance)
    m = flights.with_guidance(load_mission(mission), guidance)
    h0 = _ClosedLoopHistory(base, vehicle)      # the perfect-attitude mu_alpha'
    count = [0]

    def simulate(schedule):
        count[0] += 1
        res = flights.fly(vehicle, m, attitude="closed-loop", store=store, disk=disk,
                          options={"schedule": schedule, "wn": wn, "zeta": zeta,
                                   "sigma_d_s": sigma_d})
        if progress:
            progress(count[0], res)
        return _ClosedLoopHistory(res, vehicle)

    it = iterate_schedule(simulate, h0.t_s, h0.mu_alpha_prime, tol=tol, max_iter=max_iter,
                          wn=wn, zeta=zeta, sigma_d=sigma_d, verify_points=0)
    last = it.last_output.result
    ga = analyse(vehicle, last, wn, zeta, sigma_d, gm_min_db, pm_min_deg, verify_points,
                 trajectory=f"{trajectory_text(m, 'closed-loop')}, after {it.n_iter} design "
                            f"iteration(s) from the perfect-attitude schedule, "
                            f"{outcome_text(last)}")
    ga.iterations = [{"iteration": i + 1, "relative_change_mu_alpha_prime": c}
                     for i, c in enumerate(it.changes)]
    ga.converged = bool(it.converged)
    return ga
