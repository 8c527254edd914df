"""Configuration section: vehicle data, analysis parameters, data sources, software
versions, seeds and the input hash of the run."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from importlib import metadata

import numpy as np

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import DEG, start

__all__ = ["SOFTWARE_PACKAGES", "software_versions", "configuration_section"]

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


def _param_row(name: str, value) -> list:
    leaf = name.rsplit(".", 1)[-1]
    for suf, unit, factor in _SUFFIX_UNITS:
        if leaf.endswith(suf) and isinstance(value, (int, float)) and not isinstance(value, bool):
            return [name[: len(name) - len(suf)], value * factor, unit]
    return [name, value if isinstance(value, (int, float, bool)) or value is None
            else str(value), ""]


def _vehicle_table(sec: Section, vehicle) -> None:
    name, src = vehicle.name, getattr(vehicle, "source", None)
    sec.paragraph(f"Vehicle '{name}' read from {src}." if src else f"Vehicle '{name}'.")
    rows = [_param_row(n, v) for n, v in _flatten(vehicle.to_dict())
            if n not in ("name", "source", "input_hash")]
    if rows:
        sec.table("Vehicle data (SI units; angles in degrees).", ["Parameter", "Value",
                  "Unit"], rows, key="config-vehicle")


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
        facts.append(f"Command: {inputs.command}")
    return facts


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
        rows = [[str(k), v if isinstance(v, (int, float, bool)) or v is None else str(v)]
                for k, v in inputs.parameters.items()]
        sec.table("Analysis parameters of this report.", ["Parameter", "Value"], rows,
                  key="config-parameters")
    if inputs.data_sources:
        sec.table("Data sources.", ["Data", "Source"],
                  [[str(a), str(b)] for a, b in inputs.data_sources], key="config-sources")
    soft = inputs.software or software_versions()
    sec.table("Software versions.", ["Package", "Version"],
              [[k, str(v)] for k, v in soft.items()], key="config-software")
    sec.bullets(_facts(inputs))
    return sec
