"""Configuration section: vehicle data, analysis parameters, data sources, software
versions, seeds and the input hash of the run."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from importlib import metadata

import numpy as np

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import DEG, start

__all__ = ["SOFTWARE_PACKAGES", "software_versions", "display_path", "configuration_section"]

#: Packages whose versions the configuration section lists.
SOFTWARE_PACKAGES = ("rlvstab", "numpy", "scipy", "control", "matplotlib", "jinja2",
                     "weasyprint", "brahe", "ambiance")

_SUFFIX_UNITS = [("_kgm2", "kg·m²", 1.0), ("_m2", "m²", 1.0), ("_rad", "deg", DEG),
                 ("_kg", "kg", 1.0), ("_mps", "m/s", 1.0), ("_m", "m", 1.0),
                 ("_n", "N", 1.0), ("_s", "s", 1.0), ("_pa", "Pa", 1.0), ("_deg", "deg", 1.0),
                 ("_pct", "%", 1.0)]


def software_versions(packages=SOFTWARE_PACKAGES) -> dict:
    """Installed versions (importlib.metadata) of the packages the results depend on."""
    import platform
    out = {"python": platform.python_version()}
    for p in packages:
        try:
            out[p] = metadata.version(p)
        except metadata.PackageNotFoundError:
            out[p] = "not installed"
    return out


def _is_tree(v) -> bool:
    return (dataclasses.is_dataclass(v) and not isinstance(v, type)) or isinstance(v, Mapping)


def _flatten(obj, prefix="") -> list:
    """(dotted name, value) pairs of a dataclass / mapping tree; arrays summarised."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        items = [(f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj)]
    else:
        items = list(obj.items())
    out = []
    for k, v in items:
        name = f"{prefix}.{k}" if prefix else str(k)
        if _is_tree(v):
            out += _flatten(v, name)
        elif isinstance(v, np.ndarray) or (isinstance(v, (list, tuple)) and len(v) > 6):
            shape = "×".join(str(n) for n in np.shape(v))
            out.append((name, f"array ({shape})"))
        else:
            out.append((name, v))
    return out


#: Reading names of the vehicle file's groups and keys (the unit suffix removed); a key
#: not listed is named from its words.
_GROUP_LABELS = {"engine": "Engine", "tanks": "Tanks", "dry": "Dry stage",
                 "payload": "Payload (upper stages)", "fins": "Grid fins",
                 "thrusters": "Cold-gas thrusters", "aero": "Aerodynamics",
                 "site": "Launch site"}
_KEY_LABELS = {
    "isp": "specific impulse I_sp", "thrust_max": "maximum thrust (recovery)",
    "thrust_min": "minimum thrust (recovery)", "boostback_thrust": "boostback thrust",
    "x_pvp": "TVC pivot from the base x_PVP", "tvc_max": "TVC deflection limit",
    "oxidizer_fuel_mass_ratio": "oxidiser/fuel mass ratio",
    "oxidizer_fuel_density_ratio": "oxidiser/fuel density ratio",
    "fuel_mass": "fuel mass", "oxidizer_mass": "oxidiser mass",
    "fuel_tank_height": "fuel tank height", "oxidizer_tank_height": "oxidiser tank height",
    "fuel_tank_depth": "fuel tank depth", "oxidizer_tank_depth": "oxidiser tank depth",
    "radius": "tank radius", "mass": "mass", "cg_height": "CG height from the base",
    "moi_axial": "axial moment of inertia", "moi_lateral": "lateral moment of inertia",
    "area": "fin area", "c_fin_max": "maximum fin coefficient C_fin,max",
    "x_fin": "fin position from the base", "max_deflection": "fin deflection limit",
    "thrust": "thrust per thruster", "x_thr": "thruster position from the base",
    "max_command": "command limit", "s_ref": "reference area S_ref",
    "r_ref": "reference radius", "k_h": "Sutton-Graves constant k_H",
    "length": "reference length", "path": "table file", "alpha_deg_range": "α_eff range",
    "mach_range": "Mach range", "shape": "grid (α × Mach points)", "latitude": "latitude",
    "longitude": "longitude", "altitude": "altitude", "azimuth": "launch azimuth",
}
_UNITLESS = {"alpha_deg_range": "deg", "k_h": "SI (Eq. 20)"}


def display_path(path) -> str:
    """A file path as the report prints it: inside the package ``rlvstab/...`` (package
    data), inside the working folder relative to it, else the file name only (no absolute
    path of the machine, e.g. a virtual environment, in a report)."""
    from pathlib import Path
    p = Path(str(path))
    pkg = Path(__file__).resolve().parents[3]  # the folder holding the rlvstab package
    for root, fmt in ((pkg, "{} (package data)"), (Path.cwd(), "{}")):
        try:
            return fmt.format(p.resolve().relative_to(root).as_posix())
        except ValueError:
            continue
    return p.name


def _label(name: str) -> str:
    parts = name.split(".")
    group = _GROUP_LABELS.get(parts[0], parts[0].replace("_", " ").capitalize())
    middle = [x.replace("_", " ") for x in parts[1:-1]]
    leaf = _KEY_LABELS.get(parts[-1], parts[-1].replace("_", " ")) if len(parts) > 1 else ""
    return ": ".join([group, " ".join(middle + [leaf]).strip()]) if leaf else group


def _value_text(leaf: str, value):
    if leaf == "path":
        return display_path(value)
    if isinstance(value, (list, tuple)) and len(value) == 2:
        sep = " × " if leaf == "shape" else " – "
        return sep.join(f"{x:g}" if isinstance(x, (int, float)) else str(x) for x in value)
    if isinstance(value, (int, float, bool)) or value is None:
        return value
    return str(value)


def _param_row(name: str, value) -> list:
    """[label, value, unit] of a vehicle-file value (SI; angles in degrees)."""
    leaf = name.rsplit(".", 1)[-1]
    for suf, unit, factor in _SUFFIX_UNITS:
        if leaf.endswith(suf) and isinstance(value, (int, float)) and not isinstance(value, bool):
            return [_label(name[: len(name) - len(suf)]), value * factor, unit]
    return [_label(name), _value_text(leaf, value), _UNITLESS.get(leaf, "–" if isinstance(
        value, (int, float)) and not isinstance(value, bool) else "")]


def _vehicle_table(sec: Section, vehicle) -> None:
    name, src = vehicle.name, getattr(vehicle, "source", None)
    sec.paragraph(f"Vehicle '{name}' read from {display_path(src)}." if src
                  else f"Vehicle '{name}'.")
    rows = [_param_row(n, v) for n, v in _flatten(vehicle.to_dict())
            if n not in ("name", "source", "input_hash")]
    if rows:
        sec.table("Vehicle data (SI units; angles in degrees).", ["Parameter", "Value",
                  "Unit"], rows, key="config-vehicle")


#: Reading names and units of the report's analysis parameters.
_PARAMETER_LABELS = {"mission": ("Mission of the stability analyses", ""),
                     "wn_radps": ("Attitude-loop natural frequency ω_n", "rad/s"),
                     "zeta": ("Attitude-loop damping ratio ζ", "–"),
                     "mc_runs": ("Severe-wind campaign runs (--mc-runs)", "–")}


def _facts(inputs) -> list:
    facts = []
    if inputs.seeds:
        facts.append("Seeds: " + ", ".join(f"{k} = {v}" for k, v in inputs.seeds.items())
                     + ".")
    else:
        facts.append("Seeds: none (deterministic analyses only).")
    if inputs.input_hash:
        facts.append(f"Input hash (SHA-256 of the vehicle data and parameters): "
                     f"{inputs.input_hash}.")
    if inputs.command:
        words = [f"…/{w.rstrip('/').rsplit('/', 1)[-1]}" if w.startswith("/") else w
                 for w in inputs.command.split()]
        facts.append("Command: " + " ".join(words))
    return facts


def _source_text(source) -> str:
    text = str(source)
    return display_path(text) if text.startswith("/") else text


def configuration_section(inputs) -> Section | None:
    """Configuration: vehicle data, data sources, software, seeds, input hash.

    Parameters
    ----------
    inputs : ReportInputs or Failure or None
    """
    sec = start("configuration", "Configuration", inputs)
    if sec is None or sec.status == "failed":
        return sec
    if inputs.vehicle is not None:
        _vehicle_table(sec, inputs.vehicle)
    if inputs.parameters:
        rows = [[_PARAMETER_LABELS.get(k, (str(k), ""))[0],
                 v.upper() if k == "mission" and isinstance(v, str) else
                 (v if isinstance(v, (int, float, bool)) or v is None else str(v)),
                 _PARAMETER_LABELS.get(k, ("", ""))[1]] for k, v in inputs.parameters.items()]
        sec.table("Analysis parameters of this report.", ["Parameter", "Value", "Unit"], rows,
                  key="config-parameters")
    if inputs.data_sources:
        sec.table("Data sources.", ["Data", "Source"],
                  [[str(a), _source_text(b)] for a, b in inputs.data_sources],
                  key="config-sources")
    soft = inputs.software or software_versions()
    sec.table("Software versions.", ["Package", "Version"],
              [[k, str(v)] for k, v in soft.items()], key="config-software")
    sec.bullets(_facts(inputs))
    return sec
