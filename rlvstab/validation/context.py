"""The flights shared by the blocks of one ``validate`` run."""

from __future__ import annotations

from rlvstab.studies.flights import closed_loop_available, fly, with_guidance
from rlvstab.studies.store import Store

__all__ = ["ValidationContext"]


class ValidationContext:
    """Vehicle and memo of the flights of one validation run.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default: the embedded reference booster.
    store : Store, optional
        Memo of the flights (default: a new one, owned by this context).
    guidance : str, optional
        Recovery guidance law of every flight that does not name its own (``validate
        --guidance``; default: each mission file's).
    disk : DiskCache, optional
        Disk cache of the flights (and, through a new store, of the recovery plans,
        schedules and first plans): the report passes its own, so the blocks read what
        its stages and the other workers flew.  Default: none (``validate`` flies afresh;
        the guidance comparison uses ``$RLVSTAB_CACHE``).
    """

    def __init__(self, vehicle=None, store: Store | None = None,
                 guidance: str | None = None, disk=None):
        from rlvstab.config.loader import load_vehicle
        self.vehicle = vehicle or load_vehicle()
        self.disk = disk
        self.store = store if store is not None else Store(disk=disk)
        self.guidance = guidance

    def load(self, name: str):
        """The MissionConfig of ``name`` with this context's guidance law."""
        from rlvstab.missions import load_mission
        return with_guidance(load_mission(name), self.guidance)

    def mission(self, name: str, law: str | None = None, wind: str = "none",
                seed: int | None = None):
        """The perfect-attitude flight of mission ``name`` (recovery ``law`` if given,
        else the context's)."""
        m = with_guidance(self.load(name), law)
        return fly(self.vehicle, m, wind=wind, seed=seed, store=self.store, disk=self.disk)

    def fly(self, vehicle, mission, **kwargs):
        """:func:`rlvstab.studies.flights.fly` with this context's memo and disk cache."""
        return fly(vehicle, mission, store=self.store, disk=self.disk, **kwargs)

    def closed_loop(self, name: str = "drl"):
        """The closed-loop flight of mission ``name`` (no wind), or ``None`` without the
        closed-loop simulator.  Read from the context's disk cache if it has one (the
        report's closed-loop stage stores it there), else simulated afresh."""
        if not closed_loop_available():
            return None
        return fly(self.vehicle, self.load(name), attitude="closed-loop", store=self.store,
                   disk=self.disk)
