"""Vehicle configuration schema: frozen dataclasses, SI units and radians inside.

The shape follows the team contract (``notes/CONTRACT.md``).  Values come from the vehicle
TOML file (default: ``rlvstab/data/vehicle/default.toml``) through
:func:`rlvstab.config.loader.load_vehicle`, which validates every value; the dataclasses
themselves do not re-validate.  Stations ``x_*_m`` / heights ``*_height_m`` are measured
along the body axis from the first-stage base (0.66 m above the nozzle exit), positive
towards the nose (paper Sec. II.G).

A few fields were added after the contract's list, all with defaults so that positional
construction in the contract's order keeps working: ``Aero.full_vehicle_path``,
``Aero.first_stage_path``, ``Vehicle.input_hash`` and ``Vehicle.options``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

__all__ = [
    "Engine", "Tanks", "RigidMass", "Fins", "Thrusters", "Aero", "Site", "Vehicle",
    "OPTIONAL_SECTIONS",
]

#: Optional top-level TOML sections; the loader validates them and stores their content
#: (read-only, SI: ``*_deg`` keys converted to ``*_rad``) in ``Vehicle.options[section]``
#: for the module that uses it.  Keys: section name; value: who reads it.
OPTIONAL_SECTIONS: Mapping[str, str] = MappingProxyType({
    "control_allocation": "rlvstab.control.allocation (mode thresholds, effector authorities)",
})


@dataclass(frozen=True)
class Engine:
    """Main engine and thrust vector control (paper Sec. II.D, Table 1).

    Parameters
    ----------
    isp_s : float
        Specific impulse, s (Eq. 26).
    thrust_max_n, thrust_min_n : float
        Recovery (deep-throttling) thrust range when lit, N.  The ascent thrust profile is a
        separate mission data file and is not limited by this range.
    boostback_thrust_n : float
        Open-loop boostback thrust, N (paper Sec. III.A).
    x_pvp_m : float
        TVC pivot station, m from the stage base (Eq. 23).
    tvc_max_rad : float
        Symmetric TVC deflection limit per axis, rad.
    oxidizer_fuel_mass_ratio, oxidizer_fuel_density_ratio : float
        Table 1 ratios (-).
    """

    isp_s: float
    thrust_max_n: float
    thrust_min_n: float
    boostback_thrust_n: float
    x_pvp_m: float
    tvc_max_rad: float
    oxidizer_fuel_mass_ratio: float
    oxidizer_fuel_density_ratio: float


@dataclass(frozen=True)
class Tanks:
    """Propellant tanks modelled as end-burning cylinders (paper Sec. II.G, Eqs. 38-46).

    Parameters
    ----------
    fuel_mass_kg, oxidizer_mass_kg : float
        Initial propellant masses, kg (Table 1).
    fuel_tank_height_m, oxidizer_tank_height_m : float
        Height of each tank's bottom above the stage base, m (h_tk in Eq. 42).
    fuel_tank_depth_m, oxidizer_tank_depth_m : float
        Depth of each tank (full level), m (d_tk in Eq. 40).
    radius_m : float
        Tank radius, m (r_tk in Eqs. 43-45).
    """

    fuel_mass_kg: float
    oxidizer_mass_kg: float
    fuel_tank_height_m: float
    oxidizer_tank_height_m: float
    fuel_tank_depth_m: float
    oxidizer_tank_depth_m: float
    radius_m: float

    @property
    def propellant_mass_kg(self) -> float:
        """Initial propellant mass m_prop(0) = m_fuel(0) + m_oxid(0), kg (Eq. 38)."""
        return self.fuel_mass_kg + self.oxidizer_mass_kg

    @property
    def fuel_tank_top_m(self) -> float:
        """Station of the fuel tank top, m."""
        return self.fuel_tank_height_m + self.fuel_tank_depth_m

    @property
    def oxidizer_tank_top_m(self) -> float:
        """Station of the oxidizer tank top, m."""
        return self.oxidizer_tank_height_m + self.oxidizer_tank_depth_m


@dataclass(frozen=True)
class RigidMass:
    """A rigid body's mass, CG station and moments of inertia about its own CG (Table 2).

    Parameters
    ----------
    mass_kg : float
        Mass, kg.
    cg_height_m : float
        CG station above the first-stage base, m.
    moi_axial_kgm2, moi_lateral_kgm2 : float
        Axial and lateral moments of inertia about the body's own CG, kg m^2.
    """

    mass_kg: float
    cg_height_m: float
    moi_axial_kgm2: float
    moi_lateral_kgm2: float


@dataclass(frozen=True)
class Fins:
    """Four fins: a pitch pair (1, 2) and a yaw pair (3, 4) (paper Sec. II.E, Eqs. 27-33).

    Parameters
    ----------
    area_m2 : float
        Area of one fin S_fin, m^2.
    c_fin_max : float
        Maximum normal-force coefficient C_fin bar (Eq. 27), -.
    x_fin_m : float
        Fin station (on the axis, Eq. 31), m.
    max_deflection_rad : float
        Symmetric deflection limit, rad.
    """

    area_m2: float
    c_fin_max: float
    x_fin_m: float
    max_deflection_rad: float


@dataclass(frozen=True)
class Thrusters:
    """Cold-gas thrusters, one pair for pitch and one for yaw (paper Sec. II.F, Eqs. 34-36).

    Parameters
    ----------
    thrust_n : float
        Maximum thruster force T_thr bar, N.
    x_thr_m : float
        Thruster station, m.
    max_command : float
        Limit of the normalised command magnitude (<= 1).
    """

    thrust_n: float
    x_thr_m: float
    max_command: float


@dataclass(frozen=True)
class Aero:
    """Aerodynamic reference data and tables (paper Sec. II.C).

    Parameters
    ----------
    s_ref_m2 : float
        Reference area, m^2 (Eq. 13).
    r_ref_m : float
        Sutton-Graves nose radius, m (Eq. 20).
    k_h : float
        Sutton-Graves constant, SI (Eq. 20; heat flux in W/m^2).
    length_m : float
        First-stage length, m (TOML key ``stage_length_m``).
    full_vehicle, first_stage : AeroTable or None
        C_D, C_L, x_CP tables (``rlvstab.vehicle.aerodynamics.AeroTable``) of the full vehicle
        and of the first stage alone.
    full_vehicle_path, first_stage_path : str
        Resolved paths of the two tables (for reports).
    """

    s_ref_m2: float
    r_ref_m: float
    k_h: float
    length_m: float
    full_vehicle: Any
    first_stage: Any
    full_vehicle_path: str = ""
    first_stage_path: str = ""

    @property
    def body_radius_m(self) -> float:
        """Body radius implied by the reference area, sqrt(S_ref / pi), m."""
        return math.sqrt(self.s_ref_m2 / math.pi)


@dataclass(frozen=True)
class Site:
    """Launch site and azimuth (paper Sec. II.A).

    Parameters
    ----------
    latitude_rad, longitude_rad : float
        Geodetic latitude and longitude, rad.
    altitude_m : float
        Height above the WGS-84 ellipsoid, m.
    azimuth_rad : float
        Launch azimuth chi from North, rad.
    """

    latitude_rad: float
    longitude_rad: float
    altitude_m: float
    azimuth_rad: float


@dataclass(frozen=True)
class Vehicle:
    """The validated booster configuration.

    Parameters
    ----------
    name : str
        Label of the configuration.
    source : str
        Path of the TOML file it was loaded from.
    engine, tanks, dry, payload, fins, thrusters, aero, site
        Sub-configurations (see their classes).
    input_hash : str
        sha256 (hex) of the TOML bytes followed by the bytes of both aero tables: it changes
        whenever any input file changes.  ``dataclasses.replace`` keeps it, so code that
        perturbs a loaded vehicle must set a new one
        (:func:`rlvstab.campaign.run.apply_dispersions` does); caches should rather key on
        the content itself (:func:`rlvstab.studies.store.content_key`).
    options : Mapping[str, Mapping]
        Read-only, validated content (SI) of the optional sections
        (:data:`OPTIONAL_SECTIONS`) present.
    """

    name: str
    source: str
    engine: Engine
    tanks: Tanks
    dry: RigidMass
    payload: RigidMass
    fins: Fins
    thrusters: Thrusters
    aero: Aero
    site: Site
    input_hash: str = field(default="", compare=False)
    options: Mapping[str, Mapping[str, Any]] = field(
        default_factory=lambda: MappingProxyType({}), compare=False)

    @property
    def hash(self) -> str:
        """Alias of :attr:`input_hash` (cache key)."""
        return self.input_hash

    def __getstate__(self) -> dict:
        """Pickle state (worker processes): the read-only options as plain dicts."""
        state = dict(self.__dict__)
        state["options"] = {k: dict(v) for k, v in self.options.items()}
        return state

    def __setstate__(self, state: dict) -> None:
        """Inverse of :meth:`__getstate__` (options read-only again)."""
        state = dict(state)
        state["options"] = MappingProxyType({k: MappingProxyType(dict(v))
                                             for k, v in state.get("options", {}).items()})
        for name, value in state.items():
            object.__setattr__(self, name, value)

    def to_dict(self) -> dict:
        """Plain nested dict for reports and JSON (SI units, radians; tables summarised).

        Returns
        -------
        dict
            ``{"name", "source", "input_hash", "engine": {...}, ..., "options": {...}}``; each
            aero table is replaced by ``{"path", "alpha_deg_range", "mach_range", "shape"}``.
        """
        out: dict = {"name": self.name, "source": self.source, "input_hash": self.input_hash}
        for f in dataclasses.fields(self):
            if f.name in ("name", "source", "input_hash", "options"):
                continue
            sub = getattr(self, f.name)
            d = {}
            for g in dataclasses.fields(sub):
                val = getattr(sub, g.name)
                if g.name in ("full_vehicle", "first_stage"):
                    path = getattr(sub, g.name + "_path", "")
                    d[g.name] = _table_summary(val, path)
                elif g.name in ("full_vehicle_path", "first_stage_path"):
                    continue
                else:
                    d[g.name] = val
            out[f.name] = d
        out["options"] = {k: dict(v) for k, v in self.options.items()}
        return out


def _table_summary(table, path: str) -> dict:
    """Summary of an AeroTable for reports (path, ranges, shape)."""
    summary: dict = {"path": path}
    if table is None:
        return summary
    try:
        alpha = [float(a) * 180.0 / math.pi for a in table.alpha_rad]
        mach = [float(m) for m in table.mach]
        summary["alpha_deg_range"] = [min(alpha), max(alpha)]
        summary["mach_range"] = [min(mach), max(mach)]
        summary["shape"] = [len(alpha), len(mach)]
    except (AttributeError, TypeError, ValueError):  # pragma: no cover - foreign table type
        pass
    return summary
