"""Flights: the one place that chooses perfect-attitude or closed-loop and flies a mission.

Every caller that needs a flown mission (the CLI commands, validation, the report) asks
:func:`fly`.  It picks the simulator for the attitude mode
(:func:`rlvstab.missions.simulate_mission` for ``'perfect'``,
:func:`rlvstab.studies.schedules.simulate_closed_loop` for ``'closed-loop'``), memoises
the result in the caller's :class:`~rlvstab.studies.store.Store` and, when given one,
reads and writes the :class:`~rlvstab.cache.DiskCache`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from rlvstab.errors import ConfigError
from rlvstab.missions.laws import GUIDANCES, guidance_of, with_guidance

if TYPE_CHECKING:
    from rlvstab.cache import DiskCache
    from rlvstab.config.schema import Vehicle
    from rlvstab.missions.config import MissionConfig
    from rlvstab.missions.results import MissionResult
    from rlvstab.studies.store import Store

__all__ = ["ATTITUDES", "GUIDANCES", "fly", "flight_key", "canonical_options",
           "closed_loop_available", "guidance_of", "resolve_inputs", "with_guidance"]

#: Attitude modes a mission can be flown in.
ATTITUDES = ("perfect", "closed-loop")


def closed_loop_available() -> bool:
    """True when :func:`rlvstab.missions.closed_loop.simulate_closed_loop` can be imported."""
    try:
        from rlvstab.missions import closed_loop
    except ImportError:
        return False
    return hasattr(closed_loop, "simulate_closed_loop")


def resolve_inputs(vehicle: Vehicle | None = None,
                   mission: str | MissionConfig = "drl") -> tuple[Vehicle, MissionConfig]:
    """``(Vehicle, MissionConfig)``: the embedded booster / a named or TOML mission loaded."""
    if vehicle is None:
        from rlvstab.config.loader import load_vehicle
        vehicle = load_vehicle()
    if isinstance(mission, str):
        from rlvstab.missions import load_mission
        mission = load_mission(mission)
    return vehicle, mission


def _simulate(vehicle, mission, attitude: str, wind, seed, options: Mapping, store=None):
    """Run the simulator of ``attitude`` (no disk; ``store`` memoises schedules and pads)."""
    if attitude == "closed-loop":
        from rlvstab.studies.schedules import simulate_closed_loop
        return simulate_closed_loop(vehicle=vehicle, mission=mission, wind=wind, seed=seed,
                                    store=store, **options)
    from rlvstab.missions import simulate_mission
    return simulate_mission(vehicle, mission, attitude=attitude, wind=wind, seed=seed,
                            store=store, **options)


def _simulator(attitude: str):
    if attitude == "closed-loop":
        from rlvstab.studies.schedules import simulate_closed_loop
        return simulate_closed_loop
    from rlvstab.missions import simulate_mission
    return simulate_mission


def canonical_options(attitude: str, options: Mapping[str, Any] | None) -> dict:
    """``options`` without the numeric entries equal to the simulator's own defaults (e.g.
    ``{"wn": 4.0, "zeta": 0.8}`` of the closed loop is ``{}``): the same flight has one
    memo and disk key whoever asks for it (the report's closed-loop stage passes its
    design, the validation blocks do not)."""
    import inspect
    opts = dict(options or {})
    try:
        params = inspect.signature(_simulator(attitude)).parameters
    except (TypeError, ValueError):
        return opts
    for name in list(opts):
        p, v = params.get(name), opts[name]
        if (p is not None and isinstance(p.default, float) and isinstance(v, (int, float))
                and not isinstance(v, bool) and float(v) == p.default):
            del opts[name]
    return opts


def flight_key(disk: DiskCache, vehicle: Vehicle, mission: MissionConfig,
               attitude: str = "perfect", wind: str = "none", seed: int | None = None,
               options: Mapping[str, Any] | None = None) -> str:
    """The disk-cache key of the flight :func:`fly` stores for these (loaded) inputs
    (``options`` as :func:`canonical_options` gives them)."""
    return disk.key("mission", vehicle, mission, attitude, wind, seed,
                    canonical_options(attitude, options))


def fly(vehicle: Vehicle | None = None, mission: str | MissionConfig = "drl",
        attitude: str = "perfect", wind: Any = "none", seed: int | None = None, *,
        options: Mapping[str, Any] | None = None, store: Store | None = None,
        disk: DiskCache | None = None, guidance: str | None = None) -> MissionResult:
    """Fly one mission and return its :class:`~rlvstab.missions.results.MissionResult`.

    Parameters
    ----------
    vehicle, mission, wind, seed
        As for :func:`rlvstab.missions.simulate_mission` (default vehicle: the embedded
        reference booster; the mission by name, TOML path or loaded).
    attitude : {'perfect', 'closed-loop'}
        Perfect attitude (Sec. V.A: attitude = command, moments cancelled) or the
        attitude dynamics with PD control, allocation and actuators (Sec. V.B).
    options : mapping, optional
        Keyword arguments of the simulator (e.g. ``wn``, ``zeta`` of the closed loop);
        those equal to its defaults are dropped (:func:`canonical_options`).
    store : Store, optional
        In-process memo owned by the caller (keyed on the content of every input).
    disk : DiskCache, optional
        On-disk store read before and written after a simulation (only for a wind given
        by name: a wind model object is not a stored input); processes sharing it fly
        each flight once (:meth:`~rlvstab.cache.DiskCache.get_or_compute`).
    guidance : {'convex', 'ctv', 'ctv-drag'}, optional
        Recovery guidance law overriding the mission's (:func:`with_guidance`); it is part
        of the mission's content, hence of the memo and disk keys.

    Returns
    -------
    MissionResult

    Raises
    ------
    ConfigError
        For an unknown attitude mode or guidance law.
    """
    if attitude not in ATTITUDES:
        raise ConfigError(f"attitude mode '{attitude}' is unknown; allowed: "
                          f"{', '.join(ATTITUDES)}", key="--attitude", value=attitude)
    vehicle, mission = resolve_inputs(vehicle, mission)
    mission = with_guidance(mission, guidance)
    opts = canonical_options(attitude, options)

    def compute():
        if disk is None or not isinstance(wind, str):
            return _simulate(vehicle, mission, attitude, wind, seed, opts, store)
        key = flight_key(disk, vehicle, mission, attitude, wind, seed, opts)
        return disk.get_or_compute(
            key, lambda: _simulate(vehicle, mission, attitude, wind, seed, opts, store),
            result=True)

    if store is None or not isinstance(wind, str):
        return compute()
    return store.get("flight", (vehicle, mission, attitude, wind, seed, opts), compute)
