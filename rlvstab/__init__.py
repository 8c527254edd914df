"""rlvstab: coupled flight mechanics, guidance and control of a reusable VTVL booster.

Open-source re-implementation of the benchmark of the reference paper (equations cited as
``Eq. (n)`` throughout the code).  The public API is imported lazily so that
``import rlvstab`` stays fast:

- :func:`load_vehicle`, :func:`load_mission`: the vehicle and mission files;
- :func:`fly`: fly a mission with perfect attitude or in closed loop
  (:func:`rlvstab.studies.flights.fly`), :func:`simulate_mission` (perfect attitude) and
  :func:`simulate` (its shortcut);
- :class:`Store`: the explicit memo a caller passes to the studies;
- :class:`ConfigError`, :class:`SimulationError`: the errors rlvstab raises.

This module is the public aggregator: the layering test (``tests/unit/test_layers.py``)
exempts it, every other module imports downward only.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rlvstab.errors import ConfigError, SimulationError

__version__ = "0.1.0"

__all__ = ["__version__", "load_vehicle", "load_mission", "fly", "simulate_mission",
           "simulate", "Store", "ConfigError", "SimulationError"]

if TYPE_CHECKING:  # the names the lazy attributes resolve to, for type checkers
    from rlvstab.config.loader import load_vehicle
    from rlvstab.missions import load_mission, simulate, simulate_mission
    from rlvstab.studies.flights import fly
    from rlvstab.studies.store import Store

#: Public name -> module that defines it (imported on first access, PEP 562).
_LAZY: dict[str, str] = {
    "load_vehicle": "rlvstab.config.loader",
    "load_mission": "rlvstab.missions",
    "simulate_mission": "rlvstab.missions",
    "simulate": "rlvstab.missions",
    "fly": "rlvstab.studies.flights",
    "Store": "rlvstab.studies.store",
}


def __getattr__(name: str) -> Any:
    """The lazy public API (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'rlvstab' has no attribute {name!r}")
    import importlib
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
