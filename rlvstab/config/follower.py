"""The convex law's follower settings file (``rlvstab/data/guidance/follower.toml``).

:func:`follower_defaults` reads its ``[follower]`` table with the one TOML validator
(:func:`~rlvstab.config.fields.read_section`: unknown or missing keys, types, ranges, one
line per problem naming the file and the key) into the field values of
:class:`rlvstab.guidance.convex.follower.FollowerSettings`, in SI (``*_deg`` keys in
radians), so the numbers of the follower live in the data file only.
"""

from __future__ import annotations

import math
from importlib import resources

from rlvstab.config.fields import Field, bad_value, read_section, read_toml

__all__ = ["FOLLOWER_FIELDS", "check_fade", "follower_defaults", "follower_path"]

_POS = dict(lo=0.0, lo_open=True)

#: Keys of ``[follower]`` (ranges: what the follower can work with).
FOLLOWER_FIELDS = (
    Field("replan_period_s", hi=600.0, unit="s", **_POS),
    Field("replan_fraction", hi=1.0, **_POS),
    Field("replan_min_period_s", hi=600.0, unit="s", **_POS),
    Field("replan_min_t_go_s", lo=0.0, hi=600.0, unit="s"),
    Field("blend_s", hi=60.0, unit="s", **_POS),
    Field("k_pos_per_s2", lo=0.0, hi=100.0, unit="1/s^2"),
    Field("k_vel_per_s", lo=0.0, hi=100.0, unit="1/s"),
    Field("cone_margin_deg", lo=0.0, hi=90.0, hi_open=True, unit="deg"),
    Field("inversion_damping", hi=100.0, **_POS),
    Field("inversion_prior_plan", kind="bool"),
    Field("start_hold_s", hi=10.0, unit="s", **_POS),
    Field("max_iter", kind="integer", lo=1, hi=100),
    Field("accept_defect_mps", hi=1000.0, unit="m/s", **_POS),
    Field("fallback_defect_mps", hi=1000.0, unit="m/s", **_POS),
    Field("t_go_factors", kind="list", rule=lambda v: bool(v) and all(x > 0 for x in v),
          rule_text="a non-empty list of finite numbers > 0"),
    Field("retry_max_iter", kind="integer", lo=1, hi=100),
    Field("retry_factors", kind="integer", lo=0, hi=100),
    Field("air_relative", kind="bool"),
    Field("terminal_gain_floor_s", lo=0.0, hi=60.0, unit="s (0: fixed gains)"),
    Field("terminal_tilt_deg", hi=90.0, unit="deg", **_POS),
    Field("terminal_tilt_height_m", lo=0.0, hi=1e5, unit="m"),
    Field("flare_tilt_deg", lo=0.0, hi=90.0, unit="deg"),
    Field("flare_height_m", lo=0.0, hi=5000.0, unit="m (0: off)"),
    Field("flare_turn_rate_deg_s", hi=180.0, unit="deg/s (absent: no bound of its own)",
          default=None, **_POS),
    Field("flare_turn_rate_height_m", lo=0.0, hi=5000.0, unit="m (absent: flare_height_m)",
          default=None),
    Field("wind_feedforward_height_m", lo=0.0, hi=5000.0, unit="m (0: off)"),
    Field("air_relative_q_low_pa", lo=0.0, hi=1e6, unit="Pa"),
    Field("air_relative_q_high_pa", lo=0.0, hi=1e6, unit="Pa (0: no fade)"),
)

#: ``FollowerSettings`` field of a key whose SI name differs.
_NAMES = {"flare_turn_rate_rad_s": "flare_turn_rate_radps"}


def check_fade(source, low_key: str, low: float, high_key: str, high: float,
               high_max: float, unit: str, zero: str = "no fade") -> None:
    """A dynamic-pressure fade's ends (the air-relative fade in the follower file and in a
    mission's ``[recovery.convex]``, the trim feed-forward's there): ``high`` 0 (what
    ``zero`` says it means: "no fade", "off") or in ``(low, high_max]``.

    Raises
    ------
    ConfigError
        One line naming ``high_key``.
    """
    if high > 0.0 and not low < high:
        raise bad_value(source, high_key, f"value {high:g} is not above "
                        f"{low_key.rsplit('.', 1)[-1]} = {low:g}",
                        f"0 ({zero}) or ({low:g}, {high_max:g}] {unit}", high)


def follower_path():
    """The packaged follower settings file."""
    return resources.files("rlvstab") / "data" / "guidance" / "follower.toml"


def follower_defaults(path=None) -> dict:
    """The ``FollowerSettings`` field values of a follower settings file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        Default: the packaged ``rlvstab/data/guidance/follower.toml``.

    Returns
    -------
    dict
        ``{field name: value}`` in SI, every field of ``FollowerSettings``.

    Raises
    ------
    ConfigError
        A missing, unknown or out-of-range key, or a malformed file (one line naming the
        file and the key).
    """
    path = follower_path() if path is None else path
    source = str(path)
    doc, _ = read_toml(path, "follower settings file")
    values = read_section({"follower": dict(doc.get("follower", {}))}, "follower",
                          FOLLOWER_FIELDS, source)
    out = {_NAMES.get(k, k): v for k, v in values.items()}
    if out["flare_turn_rate_radps"] is None:
        out["flare_turn_rate_radps"] = math.inf
    check_fade(source, "follower.air_relative_q_low_pa", out["air_relative_q_low_pa"],
               "follower.air_relative_q_high_pa", out["air_relative_q_high_pa"], 1e6, "Pa")
    return out
