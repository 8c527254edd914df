"""Gain-schedule design for the closed-loop flight, and the closed loop run by name.

Design-time analysis (Sec. IV.A) that the flight itself must not depend on: the pole
placement of :mod:`rlvstab.analysis.gains` on a trajectory's ``mu_alpha'`` history
(:mod:`rlvstab.analysis.effectiveness`), designed once on the perfect-attitude flight
(:func:`default_schedule`) or iterated on the closed loop (:func:`iterated_schedule`:
design, fly, redesign on the closed-loop history, ... until the designed stiffness holds
on the flight to 3 %: 5 flights for the DRL, 3 for the RTLS; settings in
``rlvstab/data/analysis/gain_design.toml``).  :func:`simulate_closed_loop` takes the arguments of
:func:`rlvstab.missions.closed_loop.simulate_closed_loop` with ``schedule='iterated'``
(default) or ``'perfect'`` and designs the schedule before flying.

Every memo is a :class:`~rlvstab.studies.store.Store` passed in by the caller (keys: the
content of the vehicle, the mission and the design parameters); without one, a function
computes everything it needs afresh (a call of :func:`simulate_closed_loop` without a
store still shares the pads between the flights of its own iteration).
"""

from __future__ import annotations

import numpy as np

from rlvstab.analysis.effectiveness import effectiveness_history
from rlvstab.analysis.gains import (
    check_design,
    gain_schedule,
    iterate_schedule,
    iteration_settings,
)
from rlvstab.config.closed_loop import closed_loop_defaults
from rlvstab.errors import ConfigError
from rlvstab.missions import closed_loop as _closed_loop
from rlvstab.missions.closed_loop_attitude import recovery_law_name
from rlvstab.missions.config import MissionConfig, load_mission
from rlvstab.studies.store import Store

__all__ = [
    "default_schedule",
    "iterated_schedule",
    "mu_alpha_history",
    "resolve_schedule",
    "simulate_closed_loop",
]

#: The closed-loop flight's reference-rate filter time constant, s (Eq. 52's ``sigma_d``;
#: ``rlvstab/data/control/closed_loop.toml``), passed on to the flight.
_SIGMA_D_S = closed_loop_defaults()["sigma_d_s"]


def _inputs(vehicle, mission):
    if vehicle is None:
        from rlvstab.config.loader import load_vehicle
        vehicle = load_vehicle()
    if not isinstance(mission, MissionConfig):
        mission = load_mission(mission)
    return vehicle, mission


def mu_alpha_history(vehicle, result, c_n_alpha: str = "difference"):
    """mu_alpha' (Eq. 33) along a mission result (perfect or closed loop), fins undeflected.

    Parameters
    ----------
    vehicle : Vehicle
    result : MissionResult
    c_n_alpha : {'difference', 'knots'}
        dC_N/dalpha of Eq. (17): the flight's +-0.25 deg difference
        (:meth:`~rlvstab.vehicle.aerodynamics.AeroTable.c_n_alpha`) or the continuous knot
        slopes (:meth:`~rlvstab.vehicle.aerodynamics.AeroTable.c_n_alpha_knots`, the
        closed-loop iteration's; ``rlvstab/data/analysis/gain_design.toml``).

    Returns
    -------
    EffectivenessHistory
    """
    tr = result.trajectory
    cols = {k: tr[k] for k in tr.names}
    cols["t_s"] = tr.time_s
    stage = tr["configuration"] > 0.5
    ae, ma = tr["alpha_eff_rad"], tr["mach"]
    if c_n_alpha == "knots":
        fs, fv = vehicle.aero.first_stage.c_n_alpha_knots, vehicle.aero.full_vehicle.c_n_alpha_knots
    elif c_n_alpha == "difference":
        fs, fv = vehicle.aero.first_stage.c_n_alpha, vehicle.aero.full_vehicle.c_n_alpha
    else:
        raise ConfigError("c_n_alpha must be 'difference' or 'knots'", key="c_n_alpha",
                          value=c_n_alpha)
    cna = np.where(stage, fs(ae, ma), fv(ae, ma))
    return effectiveness_history(cols, vehicle, cna)


def _knots(result, mu):
    """Strictly increasing times (a time repeats at the touchdown row) and their mu."""
    t = result.trajectory.time_s
    keep = np.concatenate([[True], np.diff(t) > 0])
    return t[keep], mu[keep]


def _pad_from_design(mission) -> bool:
    """Whether the closed-loop pad is placed with :func:`default_schedule` (the schedule
    designed on the perfect-attitude flight) rather than with the schedule flown.

    True for the convex law: its un-propelled descent is held base first, so the pad
    (``short_of_impact_m`` back along that ground track) hardly depends on the gains
    (measured on the DRL: the re-ignition states of the two placements are 50 m apart in
    the pad frame), and one pad per design means one time-of-flight search for the first
    plan; every flight of a gain iteration re-plans from it in 4 SCvx iterations
    (0.09 s) instead of searching again (8-14 s each: the cold closed-loop DRL took
    129 s, 50 s with one pad).  False for the CTV laws: their pad is the impact site of
    an un-propelled glide that is not held base first, 3.3 km apart between the two
    schedules (DRL), and the ``ctv-drag`` flight lands only on its own schedule's pad;
    placing it costs one flight without a plan search (0.4 s).
    """
    return recovery_law_name(mission.recovery) == "convex"


def _design_on_perfect(vehicle, mission, wn, zeta, sigma_d, store):
    # the flight of rlvstab.studies.flights.fly (the store's memo and disk cache): the
    # report's mission stage has flown it already
    from rlvstab.studies.flights import fly
    res = fly(vehicle, mission, store=store, disk=None if store is None else store.disk)
    t, mu = _knots(res, mu_alpha_history(vehicle, res).mu_alpha_prime)
    return gain_schedule(t, mu, wn, zeta, sigma_d, verify_points=8)


def default_schedule(vehicle, mission, wn: float = 4.0, zeta: float = 0.8,
                     sigma_d: float = 0.2, *, store: Store | None = None):
    """Gain schedule from the perfect-attitude trajectory's mu_alpha' (Sec. IV.A, Fig. 8b).

    Parameters
    ----------
    vehicle : Vehicle or None
        Default: the embedded reference booster.
    mission : str or MissionConfig
        Mission.
    wn, zeta, sigma_d : float
        Pole-placement design (Eq. 52).
    store : Store, optional
        Memo (the schedule and the recovery pad).

    Returns
    -------
    GainSchedule
    """
    vehicle, mission = _inputs(vehicle, mission)
    args = (vehicle, mission, float(wn), float(zeta), float(sigma_d))
    if store is None:
        return _design_on_perfect(*args, None)
    return store.get("schedule-perfect", args, lambda: _design_on_perfect(*args, store))


def _iterate(vehicle, mission, wn, zeta, sigma_d, tol, max_iter, settings, store,
             progress=None):
    s0 = default_schedule(vehicle, mission, wn, zeta, sigma_d, store=store)

    pad_schedule = s0 if _pad_from_design(mission) else None
    count = [0]

    def simulate(sched):
        res = _closed_loop.simulate_closed_loop(vehicle, mission, schedule=sched,
                                                sigma_d_s=sigma_d, store=store,
                                                pad_schedule=pad_schedule)
        count[0] += 1
        if progress is not None:
            progress(count[0], res)
        return _knots(res, mu_alpha_history(vehicle, res, settings.c_n_alpha).mu_alpha_prime)

    it = iterate_schedule(simulate, s0.t_s, s0.mu_alpha_prime, tol=tol, max_iter=max_iter,
                          wn=wn, zeta=zeta, sigma_d=sigma_d, criterion="stiffness",
                          relaxation=settings.relaxation)
    return it.schedule, it


def iterated_schedule(vehicle, mission, wn: float = 4.0, zeta: float = 0.8,
                      sigma_d: float = 0.2, tol: float | None = None,
                      max_iter: int | None = None, *, store: Store | None = None,
                      progress=None):
    """Gain schedule iterated on the closed loop (Sec. IV.A: "obtained in an iterative
    manner"), starting from :func:`default_schedule`.

    Each iteration designs the schedule (Eq. 52) from the last closed-loop ``mu_alpha'``
    history (:func:`mu_alpha_history`, undeflected fins, with the continuous
    ``C_N_alpha`` of the knot slopes) and flies the closed loop with it
    (:func:`rlvstab.analysis.gains.iterate_schedule`), until the mu_alpha' the flown
    schedule was designed for is within ``tol w_n^2`` of the flight's everywhere
    (:func:`rlvstab.analysis.gains.schedule_change`, ``'stiffness'``: the designed pair's
    stiffness within ``tol``).  Settings: ``rlvstab/data/analysis/gain_design.toml``.

    Parameters
    ----------
    tol, max_iter : float, int, optional
        Default: the data file's.
    progress : callable, optional
        ``progress(k, result)`` after the k-th closed-loop flight (not called when the
        schedule comes from the store).

    Returns
    -------
    (GainSchedule, ScheduleIteration)
    """
    vehicle, mission = _inputs(vehicle, mission)
    store = store if store is not None else Store()
    st = iteration_settings()
    args = (vehicle, mission, float(wn), float(zeta), float(sigma_d),
            float(st.tol if tol is None else tol),
            int(st.max_iter if max_iter is None else max_iter), st)
    return store.get("schedule-iterated", args,
                     lambda: _iterate(*args, store, progress=progress))


def resolve_schedule(vehicle, mission, schedule=None, wn: float = 4.0, zeta: float = 0.8,
                     sigma_d: float = 0.2, *, store: Store | None = None):
    """A gain schedule object for ``schedule``: itself, or designed for a name.

    Parameters
    ----------
    schedule : GainSchedule or {'iterated', 'perfect'} or None
        ``None``/``'iterated'``: :func:`iterated_schedule`; ``'perfect'``:
        :func:`default_schedule`.  The perfect-attitude trajectory is nose-first in the
        recovery (mu_alpha' up to ~180 1/s^2) while the closed loop flies base-first
        (~3-20 1/s^2): with that schedule the 10 Hz loop limit-cycles (body rates ~150
        deg/s, fins and TVC bang-bang) although it still lands.
    """
    if schedule is None:
        schedule = "iterated"
    if not isinstance(schedule, str):
        return schedule
    if schedule == "perfect":
        return default_schedule(vehicle, mission, wn, zeta, sigma_d, store=store)
    if schedule != "iterated":
        raise ConfigError("schedule must be a GainSchedule, 'perfect' or 'iterated'",
                          key="schedule", value=schedule)
    return iterated_schedule(vehicle, mission, wn, zeta, sigma_d, store=store)[0]


def simulate_closed_loop(vehicle=None, mission="drl", wind="none", seed=None, schedule=None,
                         *, wn: float = 4.0, zeta: float = 0.8,
                         sigma_d_s: float = _SIGMA_D_S, store: Store | None = None,
                         **options):
    """Closed-loop flight with a schedule given or designed by name (``'iterated'``).

    Parameters
    ----------
    vehicle, mission, wind, seed
        As :func:`rlvstab.missions.closed_loop.simulate_closed_loop`.
    schedule : GainSchedule or {'iterated', 'perfect'} or None
        See :func:`resolve_schedule`.
    wn, zeta, sigma_d_s : float
        Design of the schedule (Eq. 52) and the reference-rate filter time constant
        (default ``sigma_d_s``: the flight's, ``rlvstab/data/control/closed_loop.toml``).
    store : Store, optional
        Memo of the schedules and pads; pass one to share them between flights (a
        campaign, the wind levels of a validation).
    **options
        Passed on to :func:`rlvstab.missions.closed_loop.simulate_closed_loop`; see
        :func:`_pad_from_design` for the schedule that places the pad.

    Returns
    -------
    MissionResult
    """
    check_design(wn, zeta, sigma_d_s)
    vehicle, mission = _inputs(vehicle, mission)
    store = store if store is not None else Store()
    sched = resolve_schedule(vehicle, mission, schedule, wn, zeta, sigma_d_s, store=store)
    if _pad_from_design(mission) and "pad" not in options and "pad_schedule" not in options:
        options["pad_schedule"] = default_schedule(vehicle, mission, wn, zeta, sigma_d_s,
                                                   store=store)
    return _closed_loop.simulate_closed_loop(vehicle, mission, wind, seed, sched, wn=wn,
                                             zeta=zeta, sigma_d_s=sigma_d_s, store=store,
                                             **options)
