"""Vehicle summary: masses, CG and inertia at lift-off, MECO and after separation
(Eqs. 37-46), the actuator limits and the aero tables (``rlvstab vehicle``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rlvstab.config.schema import Vehicle

__all__ = ["MECO_PROPELLANT_FRACTION", "summary"]

#: Propellant fraction left at MECO (the paper's Sec. V: 90.3 % of the propellant burnt).
MECO_PROPELLANT_FRACTION = 0.097


def summary(vehicle: Vehicle, meco_fraction: float = MECO_PROPELLANT_FRACTION) -> dict:
    """Mass-property and actuator summary of a vehicle (plain dict, SI units).

    Parameters
    ----------
    vehicle : rlvstab.config.schema.Vehicle
        Validated vehicle.
    meco_fraction : float
        Propellant fraction left at MECO.

    Returns
    -------
    dict
        ``{"mass_properties": {state: {...}}, "actuators": {...}, "aero_tables": {...}}``.
    """
    from rlvstab.vehicle.mass import mass_properties

    m0 = vehicle.tanks.propellant_mass_kg
    states = {
        "lift-off": (m0, True),
        "MECO": (meco_fraction * m0, True),
        "after separation": (meco_fraction * m0, False),
        "dry stage (empty)": (0.0, False),
    }
    mp = {}
    for label, (prop, attached) in states.items():
        p = mass_properties(vehicle, prop, attached)
        mp[label] = {"propellant_kg": prop, "payload_attached": attached,
                     "mass_kg": p.mass_kg, "x_cg_m": p.x_cg_m,
                     "j_axial_kgm2": p.j_axial_kgm2, "j_lateral_kgm2": p.j_lateral_kgm2}
    e, f, t = vehicle.engine, vehicle.fins, vehicle.thrusters
    act = {
        "thrust_range_n": [e.thrust_min_n, e.thrust_max_n],
        "boostback_thrust_n": e.boostback_thrust_n,
        "tvc_max_deg": math.degrees(e.tvc_max_rad), "x_pvp_m": e.x_pvp_m,
        "fin_max_deflection_deg": math.degrees(f.max_deflection_rad), "x_fin_m": f.x_fin_m,
        "fin_area_m2": f.area_m2, "c_fin_max": f.c_fin_max,
        "thruster_thrust_n": t.thrust_n, "thruster_max_command": t.max_command,
        "x_thr_m": t.x_thr_m,
    }
    tables = {}
    for key in ("full_vehicle", "first_stage"):
        tables[key] = vehicle.to_dict()["aero"][key]
    return {"mass_properties": mp, "actuators": act, "aero_tables": tables}
