"""Gains studies: choose and fly the trajectory, then analyse it
(:func:`rlvstab.analysis.gain_study.analyse`), or iterate design and closed-loop flight
(Sec. IV.A).  Used by ``rlvstab gains``, ``rlvstab trim``, the report and validation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Union

from rlvstab.analysis.gain_study import GainsAnalysis, analyse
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


def iterate(vehicle: Vehicle, mission: str, wn: float = 4.0, zeta: float = 0.8,
            sigma_d: float = 0.2, tol: float | None = None, max_iter: int | None = None,
            gm_min_db: float = 6.0, pm_min_deg: float = 30.0, verify_points: int = 0,
            progress: Callable[[int, Any], None] | None = None, *,
            store: Store | None = None, disk: Disk = "env",
            guidance: str | None = None) -> GainsAnalysis:
    """Design -> closed-loop simulation -> redesign (Sec. IV.A) from the perfect-attitude
    schedule: the iteration the closed-loop flights of ``simulate``, ``report`` and
    ``montecarlo`` are flown with (:func:`rlvstab.studies.schedules.iterated_schedule`:
    the knot-slope C_N_alpha, the designed pair's stiffness error ``max |mu_flown -
    mu_design| / w_n^2`` as the test; ``tol`` and ``max_iter`` default to
    ``rlvstab/data/analysis/gain_design.toml``'s).

    The analysis returned is that of the closed-loop flight flown with the schedule the
    iteration ends on, designed again on it; ``iterations`` lists the stiffness error
    after each simulation.  The flight goes through :func:`rlvstab.studies.flights.fly`
    (memoised in ``store`` and on ``disk``).

    Raises
    ------
    ConfigError
        The closed-loop simulator is not available, or bad tolerances.
    """
    from rlvstab.analysis.gains import check_design
    from rlvstab.cache import DiskCache
    from rlvstab.missions import load_mission
    from rlvstab.studies.schedules import iterated_schedule
    from rlvstab.studies.store import Store

    check_design(wn, zeta, sigma_d)
    if not flights.closed_loop_available():
        raise ConfigError("--iterate needs the closed-loop simulator "
                          "(rlvstab.missions.closed_loop.simulate_closed_loop), which is not "
                          "available in this installation", source="--iterate")
    if disk == "env":
        disk = DiskCache.from_env()
    m = flights.with_guidance(load_mission(mission), guidance)
    store = store if store is not None else Store(disk=disk)
    schedule, it = iterated_schedule(vehicle, m, wn, zeta, sigma_d, tol, max_iter,
                                     store=store, progress=progress)
    last = flights.fly(vehicle, m, attitude="closed-loop", store=store, disk=disk,
                       options={"schedule": schedule, "wn": wn, "zeta": zeta,
                                "sigma_d_s": sigma_d})
    ga = analyse(vehicle, last, wn, zeta, sigma_d, gm_min_db, pm_min_deg, verify_points,
                 trajectory=f"{trajectory_text(m, 'closed-loop')}, after {it.n_iter} design "
                            f"iteration(s) from the perfect-attitude schedule, "
                            f"{outcome_text(last)}")
    ga.iterations = [{"iteration": i + 1, "stiffness_error_wn2": c}
                     for i, c in enumerate(it.changes)]
    ga.converged = bool(it.converged)
    return ga
