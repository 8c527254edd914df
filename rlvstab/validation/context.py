"""The flights shared by the blocks of one ``validate`` run."""

from __future__ import annotations

import dataclasses

from rlvstab.studies.flights import closed_loop_available, fly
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
    """

    def __init__(self, vehicle=None, store: Store | None = None):
        from rlvstab.config.loader import load_vehicle
        self.vehicle = vehicle or load_vehicle()
        self.store = store if store is not None else Store()

    def mission(self, name: str, law: str | None = None, wind: str = "none",
                seed: int | None = None):
        """The perfect-attitude flight of mission ``name`` (recovery ``law`` if given)."""
        from rlvstab.missions import load_mission
        m = load_mission(name)
        if law is not None:
            m = m.replace(recovery=dataclasses.replace(m.recovery, guidance=law))
        return fly(self.vehicle, m, wind=wind, seed=seed, store=self.store)

    def closed_loop(self, name: str = "drl"):
        """The closed-loop flight of mission ``name`` (no wind), or ``None`` without the
        closed-loop simulator.  Simulated afresh (not read from the disk cache)."""
        if not closed_loop_available():
            return None
        return fly(self.vehicle, name, attitude="closed-loop", store=self.store)
