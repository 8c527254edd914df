"""The vehicle file's ``[control_allocation]`` table, read with the one TOML validator.

Keys are the fields of :class:`rlvstab.control.allocation.AllocationConfig`, every
``*_rad`` field written ``*_deg`` in the file; the loader converts them once (radians,
``*_rad`` names) and keeps only the keys given, so that
:meth:`~rlvstab.control.allocation.AllocationConfig.from_vehicle` can tell a limit set in
the file from one taken from the vehicle.  The defaults are the dataclass's.
"""

from __future__ import annotations

import dataclasses
from typing import Mapping

from rlvstab.config.fields import Field, check_keys, si_name
from rlvstab.control.allocation import AllocationConfig

__all__ = ["ALLOCATION_FIELDS", "read_allocation_section", "load_allocation"]

SECTION = "control_allocation"

#: Range of the keys other than plain ``>= 0`` (as written in the file).
_RANGES = {"thruster_max": dict(hi=1.0, unit="(normalised)"),
           "mu_eps": dict(lo=0.0, lo_open=True, unit="1/s^2")}


def _field(f: dataclasses.Field) -> Field:
    if f.name == "clip_secondary":
        return Field(f.name, kind="bool")
    if f.name.endswith("_rad"):
        return Field(f.name[:-4] + "_deg", lo=0.0, hi=90.0, unit="deg")
    unit = "N" if f.name.endswith("_n") else "1/s^2" if f.name.endswith("_per_s2") else ""
    spec = dict(lo=0.0, unit=unit)
    spec.update(_RANGES.get(f.name, {}))
    return Field(f.name, **spec)


#: Allowed keys of ``[control_allocation]`` (all optional).
ALLOCATION_FIELDS: tuple[Field, ...] = tuple(_field(f) for f in
                                             dataclasses.fields(AllocationConfig))


def read_allocation_section(section: Mapping | None, source: str | None = None) -> dict:
    """Validate a ``[control_allocation]`` table; return the keys given, in SI.

    Parameters
    ----------
    section : Mapping or None
        The TOML table (``*_deg`` keys in degrees).
    source : str, optional
        File path for error messages.

    Returns
    -------
    dict
        ``{field name: value}`` (radians under the ``*_rad`` names), only the keys given.

    Raises
    ------
    ConfigError
        Unknown key, wrong type, out of range, or inconsistent thresholds (hysteresis).
    """
    section = dict(section or {})
    by_key = {f.key: f for f in ALLOCATION_FIELDS}
    check_keys(section, list(by_key), source, SECTION)
    out = {si_name(k): by_key[k].check(v, source, f"{SECTION}.{k}") for k, v in section.items()}
    AllocationConfig.from_mapping(out, source)  # the cross-field rules of the dataclass
    return out


def load_allocation(section: Mapping | None, source: str | None = None) -> AllocationConfig:
    """:class:`AllocationConfig` of a ``[control_allocation]`` table (defaults for the
    keys not given)."""
    return AllocationConfig(**read_allocation_section(section, source))
