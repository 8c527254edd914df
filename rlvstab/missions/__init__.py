"""Launch-and-recovery missions (DRL, RTLS) under perfect attitude control (Sec. III, V.A)."""

from rlvstab.missions.config import MISSIONS, MissionConfig, load_mission
from rlvstab.missions.runner import WIND_LEVELS, simulate_mission

__all__ = ["MISSIONS", "MissionConfig", "load_mission", "simulate_mission", "WIND_LEVELS",
           "simulate"]


def simulate(mission="drl", vehicle=None, **kwargs):
    """Shortcut for :func:`simulate_mission` (``rlvstab.simulate``)."""
    return simulate_mission(vehicle=vehicle, mission=mission, **kwargs)
