"""Load and validate vehicle TOML files (and, generically, any rlvstab TOML file).

Every problem raises :class:`rlvstab.errors.ConfigError` with the file (``source``), the
dotted key (``key``), the offending value and what is allowed, so that the CLI prints it as
one line.  Checks, in order: TOML syntax (with line/column), unknown sections, unknown keys
(listing the allowed ones), missing keys, type (number vs string; booleans are not numbers),
finiteness, sign and range, then cross-field consistency (tanks inside the stage and not
overlapping, tank radius inside the body, Table 1 ratios against the masses and tank
geometry, inertia triangle inequality, thrust range), then the aero tables.

The generic validator (:class:`~rlvstab.config.fields.Field`,
:func:`~rlvstab.config.fields.read_section`, :func:`~rlvstab.config.fields.read_toml`) is
:mod:`rlvstab.config.fields`, shared with the mission, campaign and allocation files; the
optional ``[control_allocation]`` table is read by :mod:`rlvstab.config.allocation` (SI).
"""

from __future__ import annotations

import hashlib
import math
import os
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from rlvstab.config.allocation import read_allocation_section
from rlvstab.config.fields import Field, read_section, read_toml
from rlvstab.config.schema import (
    OPTIONAL_SECTIONS, Aero, Engine, Fins, RigidMass, Site, Tanks, Thrusters, Vehicle,
)
from rlvstab.errors import ConfigError

__all__ = ["load_vehicle", "default_vehicle_path", "VEHICLE_SPEC"]

# --------------------------------------------------------------------------- vehicle spec

_POS = dict(lo=0.0, lo_open=True)
_NONNEG = dict(lo=0.0)
#: Allowed keys of each vehicle section, with type and range (values as written in the file).
VEHICLE_SPEC: Mapping[str, list[Field]] = MappingProxyType({
    "": [Field("name", kind="string")],
    "engine": [
        Field("isp_s", lo=50.0, hi=500.0, unit="s"),
        Field("thrust_max_n", unit="N", **_POS),
        Field("thrust_min_n", unit="N", **_NONNEG),
        Field("boostback_thrust_n", unit="N", **_POS),
        Field("x_pvp_m", lo=-10.0, hi=100.0, unit="m"),
        Field("tvc_max_deg", lo=0.0, hi=90.0, unit="deg"),
        Field("oxidizer_fuel_mass_ratio", lo=0.0, lo_open=True, hi=20.0),
        Field("oxidizer_fuel_density_ratio", lo=0.0, lo_open=True, hi=20.0),
    ],
    "tanks": [
        Field("fuel_mass_kg", unit="kg", **_POS),
        Field("oxidizer_mass_kg", unit="kg", **_POS),
        Field("fuel_tank_height_m", unit="m", **_NONNEG),
        Field("oxidizer_tank_height_m", unit="m", **_NONNEG),
        Field("fuel_tank_depth_m", unit="m", **_POS),
        Field("oxidizer_tank_depth_m", unit="m", **_POS),
        Field("radius_m", unit="m", **_POS),
    ],
    "dry": [
        Field("mass_kg", unit="kg", **_POS),
        Field("cg_height_m", unit="m", **_POS),
        Field("moi_axial_kgm2", unit="kg m^2", **_POS),
        Field("moi_lateral_kgm2", unit="kg m^2", **_POS),
    ],
    "payload": [
        Field("mass_kg", unit="kg (0 = no payload)", **_NONNEG),
        Field("cg_height_m", unit="m", **_POS),
        Field("moi_axial_kgm2", unit="kg m^2", **_NONNEG),
        Field("moi_lateral_kgm2", unit="kg m^2", **_NONNEG),
    ],
    "fins": [
        Field("area_m2", unit="m^2", **_POS),
        Field("c_fin_max", unit="(-)", **_POS),
        Field("x_fin_m", unit="m", **_POS),
        Field("max_deflection_deg", lo=0.0, hi=90.0, unit="deg"),
    ],
    "thrusters": [
        Field("thrust_n", unit="N", **_NONNEG),
        Field("x_thr_m", unit="m", **_POS),
        Field("max_command", lo=0.0, hi=1.0, unit="(normalised)"),
    ],
    "aero": [
        Field("s_ref_m2", unit="m^2", **_POS),
        Field("r_ref_m", unit="m", **_POS),
        Field("k_h", unit="SI", **_POS),
        Field("stage_length_m", unit="m", **_POS),
        Field("full_vehicle_table", kind="string"),
        Field("first_stage_table", kind="string"),
    ],
    "site": [
        Field("latitude_deg", lo=-90.0, hi=90.0, unit="deg"),
        Field("longitude_deg", lo=-180.0, hi=360.0, unit="deg"),
        Field("altitude_m", lo=-500.0, hi=10000.0, unit="m"),
        Field("azimuth_deg", lo=-360.0, hi=360.0, unit="deg"),
    ],
})

#: Relative tolerance of the Table 1 ratio checks (mass ratio vs masses; density ratio vs
#: the masses per unit tank depth).
RATIO_TOLERANCE = 0.01


#: Reader of each optional section (:data:`OPTIONAL_SECTIONS`): ``(table, source) -> dict``
#: of its validated content in SI.
_OPTION_READERS = MappingProxyType({"control_allocation": read_allocation_section})


def default_vehicle_path() -> Path:
    """Path of the embedded reference vehicle ``rlvstab/data/vehicle/default.toml``."""
    return Path(str(resources.files("rlvstab") / "data" / "vehicle" / "default.toml"))


def _load_aero_table(path: Path):
    """Load an aero table with the aero module's loader (imported lazily).

    Parameters
    ----------
    path : Path
        CSV file.

    Returns
    -------
    AeroTable or None
        ``None`` only while :mod:`rlvstab.vehicle.aerodynamics` does not exist yet.
    """
    try:
        from rlvstab.vehicle.aerodynamics import load_aero_table
    except ImportError:  # pragma: no cover - aero module not written yet
        return None
    return load_aero_table(path)


def _aero_module_available() -> bool:
    """Whether :mod:`rlvstab.vehicle.aerodynamics` can be imported (transitional stub)."""
    try:
        import rlvstab.vehicle.aerodynamics  # noqa: F401
    except ImportError:
        return False
    return True


def _fail(msg, source, key, value):
    raise ConfigError(msg, source=source, key=key, value=value)


def _check_consistency(v: dict, source: str) -> None:
    """Cross-field checks on the validated (SI) section dicts."""
    eng, tk, dry, pl, aero = v["engine"], v["tanks"], v["dry"], v["payload"], v["aero"]
    length = aero["stage_length_m"]

    # Thrust range.
    if not eng["thrust_min_n"] < eng["thrust_max_n"]:
        _fail(f"thrust_min_n = {eng['thrust_min_n']:g} N must be < thrust_max_n = "
              f"{eng['thrust_max_n']:g} N; allowed: 0 <= thrust_min_n < thrust_max_n",
              source, "engine.thrust_min_n", eng["thrust_min_n"])
    if not eng["thrust_min_n"] <= eng["boostback_thrust_n"] <= eng["thrust_max_n"]:
        _fail(f"boostback_thrust_n = {eng['boostback_thrust_n']:g} N outside the throttle "
              f"range; allowed: [{eng['thrust_min_n']:g}, {eng['thrust_max_n']:g}] N",
              source, "engine.boostback_thrust_n", eng["boostback_thrust_n"])

    # Tanks in the stage and not overlapping.
    tanks = [("fuel", tk["fuel_tank_height_m"], tk["fuel_tank_depth_m"]),
             ("oxidizer", tk["oxidizer_tank_height_m"], tk["oxidizer_tank_depth_m"])]
    for name, bottom, depth in tanks:
        top = bottom + depth
        if top > length:
            _fail(f"{name} tank top {bottom:g} + {depth:g} = {top:g} m is above the stage top "
                  f"(aero.stage_length_m = {length:g} m); allowed: {name}_tank_height_m + "
                  f"{name}_tank_depth_m <= {length:g} m", source,
                  f"tanks.{name}_tank_depth_m", depth)
    (n1, b1, d1), (n2, b2, d2) = sorted(tanks, key=lambda t: t[1])
    if b1 + d1 > b2 + 1e-12:
        _fail(f"the {n1} tank ({b1:g} to {b1 + d1:g} m) overlaps the {n2} tank (from {b2:g} "
              f"m); allowed: the lower tank's top <= the upper tank's bottom", source,
              f"tanks.{n2}_tank_height_m", b2)
    r_body = math.sqrt(aero["s_ref_m2"] / math.pi)
    if not tk["radius_m"] < r_body:
        _fail(f"tank radius {tk['radius_m']:g} m does not fit in the body (radius "
              f"sqrt(s_ref_m2/pi) = {r_body:.4g} m); allowed: radius_m < {r_body:.4g} m",
              source, "tanks.radius_m", tk["radius_m"])

    # Table 1 ratios against the masses and the tank geometry.
    ratio = tk["oxidizer_mass_kg"] / tk["fuel_mass_kg"]
    want = eng["oxidizer_fuel_mass_ratio"]
    if abs(ratio - want) > RATIO_TOLERANCE * want:
        _fail(f"oxidizer_fuel_mass_ratio = {want:g} disagrees with oxidizer_mass_kg / "
              f"fuel_mass_kg = {ratio:.4g}; allowed: within {RATIO_TOLERANCE:.0%}", source,
              "engine.oxidizer_fuel_mass_ratio", want)
    rho_ratio = ((tk["oxidizer_mass_kg"] / tk["oxidizer_tank_depth_m"])
                 / (tk["fuel_mass_kg"] / tk["fuel_tank_depth_m"]))
    want = eng["oxidizer_fuel_density_ratio"]
    if abs(rho_ratio - want) > RATIO_TOLERANCE * want:
        _fail(f"oxidizer_fuel_density_ratio = {want:g} disagrees with the tanks (equal radii: "
              f"(m_oxid/d_oxid)/(m_fuel/d_fuel) = {rho_ratio:.4g}); allowed: within "
              f"{RATIO_TOLERANCE:.0%}", source, "engine.oxidizer_fuel_density_ratio", want)

    # Stations inside the stage; pivot below the dry CG.
    for sec, key in (("dry", "cg_height_m"), ("fins", "x_fin_m"), ("thrusters", "x_thr_m")):
        x = v[sec][key]
        if x > length:
            _fail(f"{key} = {x:g} m is above the stage top; allowed: (0, {length:g}] m "
                  f"(aero.stage_length_m)", source, f"{sec}.{key}", x)
    if not eng["x_pvp_m"] < dry["cg_height_m"]:
        _fail(f"TVC pivot x_pvp_m = {eng['x_pvp_m']:g} m must lie below the dry CG "
              f"({dry['cg_height_m']:g} m), else the TVC moment changes sign; allowed: "
              f"x_pvp_m < dry.cg_height_m", source, "engine.x_pvp_m", eng["x_pvp_m"])

    # Inertia triangle inequality of an axisymmetric body: J_axial <= 2 J_lateral.
    for sec, body in (("dry", dry), ("payload", pl)):
        if body["moi_axial_kgm2"] > 2.0 * body["moi_lateral_kgm2"] * (1 + 1e-12):
            _fail(f"moi_axial_kgm2 = {body['moi_axial_kgm2']:g} exceeds 2 x moi_lateral_kgm2 "
                  f"= {2 * body['moi_lateral_kgm2']:g}, impossible for a real body; allowed: "
                  f"moi_axial_kgm2 <= 2 moi_lateral_kgm2", source, f"{sec}.moi_axial_kgm2",
                  body["moi_axial_kgm2"])


def load_vehicle(path=None) -> Vehicle:
    """Load and validate a vehicle TOML file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        Vehicle file; default: the embedded reference booster
        ``rlvstab/data/vehicle/default.toml``.  Aero-table paths inside the file are
        relative to the file's folder (or absolute).

    Returns
    -------
    Vehicle
        Validated configuration, SI units and radians, with ``input_hash`` = sha256 of the
        TOML bytes and both aero tables' bytes.

    Raises
    ------
    ConfigError
        Any invalid input, naming the file, the dotted key, the value and what is allowed.
    """
    p = default_vehicle_path() if path is None else Path(path)
    source = str(p)
    doc, raw = read_toml(p, "vehicle file")

    allowed_sections = [s for s in VEHICLE_SPEC if s] + list(OPTIONAL_SECTIONS)
    top_keys = [f.key for f in VEHICLE_SPEC[""]]
    options = {}
    for key, val in doc.items():
        if isinstance(val, dict):
            if key in OPTIONAL_SECTIONS:
                options[key] = MappingProxyType(_OPTION_READERS[key](val, source))
            elif key not in VEHICLE_SPEC:
                raise ConfigError(f"unknown section [{key}]; allowed: "
                                  f"{', '.join(allowed_sections)}", source=source, key=key)
        elif key not in top_keys:
            raise ConfigError(f"unknown top-level key {key!r}; allowed keys: "
                              f"{', '.join(top_keys)}; allowed sections: "
                              f"{', '.join(allowed_sections)}", source=source, key=key,
                              value=val)

    v = {sec: read_section(doc, sec, fields, source) for sec, fields in VEHICLE_SPEC.items()}
    _check_consistency(v, source)

    digest = hashlib.sha256(raw)
    tables = {}
    paths = {}
    for key in ("full_vehicle_table", "first_stage_table"):
        rel = v["aero"][key]
        tpath = Path(rel) if os.path.isabs(rel) else (p.parent / rel)
        if not tpath.is_file():
            if not _aero_module_available():  # pragma: no cover - transitional stub
                tables[key], paths[key] = None, str(tpath)
                continue
            raise ConfigError(f"aero table {rel!r} not found (looked for {tpath}); allowed: a "
                              f"CSV path relative to the vehicle file or absolute",
                              source=source, key=f"aero.{key}", value=rel)
        table_bytes = tpath.read_bytes()
        digest.update(b"\0" + table_bytes)
        try:
            tables[key] = _load_aero_table(tpath)
        except ConfigError as exc:  # name the vehicle file and key as well as the table
            raise ConfigError(str(exc), source=source, key=f"aero.{key}", value=rel) from None
        paths[key] = str(tpath.resolve())

    e, t, d, pl, f, th, a, s = (v[k] for k in ("engine", "tanks", "dry", "payload", "fins",
                                                "thrusters", "aero", "site"))
    return Vehicle(
        name=v[""]["name"], source=source,
        engine=Engine(**e),
        tanks=Tanks(**t),
        dry=RigidMass(**d),
        payload=RigidMass(**pl),
        fins=Fins(**f),
        thrusters=Thrusters(**th),
        aero=Aero(s_ref_m2=a["s_ref_m2"], r_ref_m=a["r_ref_m"], k_h=a["k_h"],
                  length_m=a["stage_length_m"],
                  full_vehicle=tables["full_vehicle_table"],
                  first_stage=tables["first_stage_table"],
                  full_vehicle_path=paths["full_vehicle_table"],
                  first_stage_path=paths["first_stage_table"]),
        site=Site(**s),
        input_hash=digest.hexdigest(),
        options=MappingProxyType(options),
    )
