"""Vehicle configuration: schema (frozen dataclasses), the one TOML validator and the loaders."""

from rlvstab.config.fields import load_toml
from rlvstab.config.loader import default_vehicle_path, load_vehicle
from rlvstab.config.schema import (
    OPTIONAL_SECTIONS, Aero, Engine, Fins, RigidMass, Site, Tanks, Thrusters, Vehicle,
)

__all__ = ["load_vehicle", "load_toml", "default_vehicle_path", "OPTIONAL_SECTIONS", "Vehicle",
           "Engine", "Tanks", "RigidMass", "Fins", "Thrusters", "Aero", "Site"]
