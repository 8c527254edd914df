"""Definition of a Monte-Carlo campaign: what it flies, how many runs, which dispersions.

The paper's campaign (Sec. V.A, Fig. 12) flies 1000 downrange landings with severe Dryden
wind (Eq. 6) on ascent and descent.  A :class:`Campaign` holds everything that determines
its results (its :meth:`Campaign.definition_hash` names the campaign on disk);
:func:`load_campaign` reads it from a campaign TOML file (default: the packaged
``data/campaigns/default.toml``) through the one TOML validator of
:mod:`rlvstab.config.fields`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from rlvstab.config.fields import Field, bad_value, check_keys, load_toml, read_section, table
from rlvstab.errors import ConfigError
from rlvstab.missions.laws import GUIDANCES

__all__ = ["MISSIONS", "ATTITUDES", "WIND_LEVELS", "DISTRIBUTIONS", "KNOWN_DISPERSIONS",
           "DEFAULT_CAMPAIGN_PATH", "Dispersion", "Campaign", "load_campaign",
           "hash_definition"]

MISSIONS = ("drl", "rtls")
ATTITUDES = ("perfect", "closed-loop")
WIND_LEVELS = ("none", "light", "moderate", "severe")
DISTRIBUTIONS = ("normal", "uniform", "lognormal")
#: Dispersions the mission knows how to apply (name -> meaning).
KNOWN_DISPERSIONS = {
    "mu_alpha_scale": "scale factor on the aerodynamic effectiveness mu_alpha, Eq. (17)",
    "mu_f_scale": "scale factor on the fin effectiveness mu_f, Eq. (32)",
    "propellant_mass_scale": "scale factor on the initial propellant masses (Table 1)",
    "dry_mass_kg": "dry first-stage mass, kg (Table 2)",
    "dry_cg_m": "dry first-stage CG height from the stage base, m (Table 2)",
    "isp_s": "engine specific impulse, s (Eq. 26)",
}
DEFAULT_CAMPAIGN_PATH = Path(__file__).resolve().parents[1] / "data" / "campaigns" / "default.toml"


def is_int(value) -> bool:
    """An integer (Python or numpy), not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


#: Campaign fields: TOML key of ``[campaign]`` -> its Field (defaults: :class:`Campaign`'s).
_FIELDS = {
    "mission": Field("mission", kind="choice", choices=MISSIONS),
    "attitude": Field("attitude", kind="choice", choices=ATTITUDES),
    "wind": Field("wind", kind="choice", choices=WIND_LEVELS),
    "runs": Field("runs", kind="integer", lo=1),
    "seed": Field("seed", kind="integer", lo=0),
    "threshold_speed_mps": Field("threshold_speed_mps", lo=0.0, lo_open=True, unit="m/s"),
    "trajectory_points": Field("trajectory_points", kind="integer", lo=2),
    "vehicle": Field("vehicle", kind="string"),
    "guidance": Field("guidance", kind="choice", choices=GUIDANCES),
}
#: Keys of a ``[dispersions.NAME]`` table.
_DISPERSION_FIELDS = (Field("nominal"), Field("sigma", lo=0.0, default=0.0),
                      Field("distribution", kind="choice", choices=DISTRIBUTIONS,
                            default="normal"))


def _toml_key(name: str) -> str:
    return "vehicle" if name == "vehicle_path" else name


def _check_field(name: str, value, source: str | None, key: str | None):
    """Validate one campaign field (``None`` is a valid ``vehicle_path``); return it."""
    if name in ("vehicle_path", "guidance") and value is None:
        return None
    return _FIELDS[_toml_key(name)].check(value, source, key)


def _check_dispersion(name, nominal, sigma, distribution, source=None, key=None) -> None:
    """Validate one dispersion; raise ConfigError naming ``source``/``key``."""
    key = key or f"dispersions.{name}"
    if name not in KNOWN_DISPERSIONS:
        raise bad_value(source, key, f"unknown dispersion {name!r}",
                        ", ".join(KNOWN_DISPERSIONS), name)
    for f, v in zip(_DISPERSION_FIELDS, (nominal, sigma, distribution)):
        f.check(v, source, f"{key}.{f.key}")
    if distribution == "lognormal" and nominal <= 0:
        raise bad_value(source, f"{key}.nominal", f"value {nominal!r} of a lognormal "
                        "dispersion", "nominal > 0 (the median)", nominal)


@dataclass(frozen=True)
class Dispersion:
    """One dispersed vehicle parameter.

    Parameters
    ----------
    name : str
        One of :data:`KNOWN_DISPERSIONS`.
    nominal : float
        Nominal value (SI units as the name says; scale factors are 1 nominally).
    sigma : float
        Standard deviation, >= 0; 0 switches the dispersion off (it is then *not* passed
        to ``run_one``, which keeps the vehicle's own value).  ``normal``: value =
        nominal + sigma z.  ``uniform``: value uniform on nominal +- sqrt(3) sigma (so
        sigma is its standard deviation).  ``lognormal``: value = nominal exp(sigma z),
        i.e. sigma is the standard deviation of ln(value), nominal its median
        (requires nominal > 0).  Drawn from its own generator per run
        (:func:`dispersion_seed_sequence`).
    distribution : {'normal', 'uniform', 'lognormal'}
    """

    name: str
    nominal: float
    sigma: float = 0.0
    distribution: str = "normal"

    def __post_init__(self):
        self.validate()

    def validate(self, source: str | None = None, key: str | None = None) -> None:
        """Raise ConfigError if the dispersion is not usable."""
        _check_dispersion(self.name, self.nominal, self.sigma, self.distribution, source, key)

    @property
    def active(self) -> bool:
        """True when sigma > 0 (the value is passed to ``run_one``)."""
        return self.sigma > 0.0

    def sample(self, rng: np.random.Generator) -> float:
        """Draw one value from ``rng``."""
        if self.distribution == "uniform":
            u = float(rng.random())
            return float(self.nominal + self.sigma * math.sqrt(3.0) * (2.0 * u - 1.0))
        z = float(rng.standard_normal())
        if self.distribution == "lognormal":
            return float(self.nominal * math.exp(self.sigma * z))
        return float(self.nominal + self.sigma * z)

    def to_dict(self) -> dict:
        return {"name": self.name, "nominal": float(self.nominal), "sigma": float(self.sigma),
                "distribution": self.distribution}


@dataclass(frozen=True)
class Campaign:
    """Definition of a Monte-Carlo campaign (everything that determines its results).

    Parameters
    ----------
    mission : {'drl', 'rtls'}
    attitude : {'perfect', 'closed-loop'}
    wind : {'none', 'light', 'moderate', 'severe'}
        Dryden level of the two horizontal components (Eq. 6) on ascent and descent.
    runs : int
        Number of runs, >= 1.
    seed : int
        Master seed of :class:`numpy.random.SeedSequence`, >= 0.
    dispersions : tuple of Dispersion
    threshold_speed_mps : float
        Touchdown speed threshold of the summary (paper: 3.5 m/s, Fig. 12b).
    trajectory_points : int
        Maximum number of points kept of each landing trajectory.
    vehicle_path : str or None
        Vehicle TOML passed to ``run_one`` (None: the embedded reference booster).
    guidance : {'convex', 'ctv', 'ctv-drag'} or None
        Recovery guidance law overriding the mission file's (None: the file's; left out of
        :meth:`to_dict`, so the definition hash of a campaign without it is unchanged).
    """

    mission: str = "drl"
    attitude: str = "perfect"
    wind: str = "severe"
    runs: int = 1000
    seed: int = 1
    dispersions: tuple = ()
    threshold_speed_mps: float = 3.5
    trajectory_points: int = 100
    vehicle_path: str | None = None
    guidance: str | None = None

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name != "dispersions":
                _check_field(f.name, getattr(self, f.name), None, f.name)
        object.__setattr__(self, "dispersions", tuple(self.dispersions))
        names = [d.name for d in self.dispersions]
        for d in self.dispersions:
            if not isinstance(d, Dispersion):
                raise ConfigError(f"dispersions must be Dispersion objects, got {d!r}",
                                  key="dispersions", value=d)
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ConfigError(f"dispersion given twice: {', '.join(dup)}", key="dispersions",
                              value=dup)

    def replace(self, **changes) -> "Campaign":
        """Copy with some fields changed (validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        """JSON-able definition (the content of ``campaign.json['definition']``)."""
        out = {"mission": self.mission, "attitude": self.attitude, "wind": self.wind,
               "runs": int(self.runs), "seed": int(self.seed),
               "dispersions": [d.to_dict() for d in self.dispersions],
               "threshold_speed_mps": float(self.threshold_speed_mps),
               "trajectory_points": int(self.trajectory_points),
               "vehicle_path": self.vehicle_path}
        if self.guidance is not None:
            out["guidance"] = self.guidance
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> "Campaign":
        """Inverse of :meth:`to_dict`."""
        d = dict(data)
        d["dispersions"] = tuple(Dispersion(**x) for x in d.get("dispersions", ()))
        return cls(**d)

    def definition_hash(self) -> str:
        """SHA-256 (hex) of the canonical JSON of :meth:`to_dict`.

        Canonical: dispersions that are off (sigma 0) are left out and the others sorted by
        name, since neither changes any run (see :func:`dispersion_seed_sequence`).
        """
        return hash_definition(self.to_dict())


def hash_definition(definition: Mapping) -> str:
    canon = dict(definition)
    canon["dispersions"] = sorted((d for d in canon.get("dispersions", ())
                                   if float(d.get("sigma", 0.0)) > 0.0),
                                  key=lambda d: d["name"])
    text = json.dumps(canon, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def load_campaign(path=None, overrides: Mapping[str, tuple[Any, str]] | None = None,
                  base: Campaign | None = None) -> Campaign:
    """Read a campaign TOML (default: the packaged ``default.toml``) and apply overrides.

    Parameters
    ----------
    path : str or Path, optional
        Campaign file: a ``[campaign]`` table (keys ``mission, attitude, wind, runs, seed,
        threshold_speed_mps, trajectory_points, vehicle, guidance``) and ``[dispersions.NAME]``
        tables (keys ``nominal, sigma, distribution``).  ``vehicle`` is relative to the file.
    overrides : mapping, optional
        ``{field: (value, flag)}`` from the command line (``value`` None = not given);
        ``flag`` is named by the error if the value is invalid.
    base : Campaign, optional
        Start from this campaign instead of a file (``--resume``: the definition stored
        in the campaign folder); exclusive with ``path``.

    Raises
    ------
    ConfigError
        Unreadable file, unknown key, or invalid value (naming file/flag, key and value).
    """
    if base is not None:
        if path is not None:
            raise ValueError("give a campaign file or a base campaign, not both")
        values = {f.name: getattr(base, f.name) for f in dataclasses.fields(Campaign)}
        return _override(values, overrides)
    src_path = Path(path) if path is not None else DEFAULT_CAMPAIGN_PATH
    source = str(src_path)
    doc = load_toml(src_path, "campaign file")
    check_keys(doc, ("campaign", "dispersions"), source)
    table_ = table(doc, "campaign", source, required=False) or {}
    check_keys(table_, list(_FIELDS), source, "campaign")
    values: dict[str, Any] = {}
    for k, v in table_.items():
        name = "vehicle_path" if k == "vehicle" else k
        v = _check_field(name, v, source, f"campaign.{k}")
        if name == "vehicle_path":
            v = str((src_path.parent / v).resolve())
        values[name] = v
    disps = []
    for name, spec in (table(doc, "dispersions", source, required=False) or {}).items():
        key = f"dispersions.{name}"
        if name not in KNOWN_DISPERSIONS:
            _check_dispersion(name, 0.0, 0.0, "normal", source, key)
        d = read_section({name: spec}, key, _DISPERSION_FIELDS, source)
        _check_dispersion(name, d["nominal"], d["sigma"], d["distribution"], source, key)
        disps.append(Dispersion(name, d["nominal"], d["sigma"], d["distribution"]))
    values["dispersions"] = tuple(disps)
    return _override(values, overrides)


def _override(values: dict, overrides: Mapping[str, tuple[Any, str]] | None) -> Campaign:
    """The campaign of ``values`` with the command-line ``overrides`` applied (validated)."""
    names = {f.name for f in dataclasses.fields(Campaign)} - {"dispersions"}
    for name, (value, flag) in (overrides or {}).items():
        if value is None:
            continue
        if name not in names:
            raise bad_value(flag, None, f"cannot override {name!r}", ", ".join(sorted(names)))
        values[name] = _check_field(name, value, flag, None)
    return Campaign(**values)


