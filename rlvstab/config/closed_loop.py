"""The closed-loop flight's options file (``rlvstab/data/control/closed_loop.toml``).

:func:`closed_loop_defaults` reads its ``[closed_loop]`` and ``[reference_shaper]`` tables
with the one TOML validator (:func:`~rlvstab.config.fields.read_section`: unknown or missing
keys, types, ranges, one line per problem naming the file and the key) into the keyword
defaults of :func:`rlvstab.missions.closed_loop.simulate_closed_loop` (and of
:func:`~rlvstab.missions.closed_loop.closed_loop_ballistic_pad`,
:class:`~rlvstab.missions.closed_loop_attitude.ClosedLoopAttitude`), in SI (``*_deg``
keys in radians), so the numbers of the closed loop's design choices live in the data file
only.  The packaged file is the one the flights read (edit it in place); ``path`` serves
the tests and a check of an edited copy.
"""

from __future__ import annotations

from importlib import resources

from rlvstab.config.fields import Field, check_keys, read_section, read_toml

__all__ = ["CLOSED_LOOP_FIELDS", "SHAPER_FIELDS", "closed_loop_defaults",
           "closed_loop_path"]

_POS = dict(lo=0.0, lo_open=True)

#: Keys of ``[closed_loop]`` (ranges: what the flight's own checks accept, bounded to
#: values a flight can work with).
CLOSED_LOOP_FIELDS = (
    Field("sigma_d_s", hi=10.0, unit="s", **_POS),
    Field("k_phi_s", lo=0.0, hi=10.0, unit="s"),
    Field("alpha_limiter", kind="bool"),
    Field("trim_margin", hi=1.0, **_POS),
    Field("slew_rate_deg_s", hi=180.0, unit="deg/s", **_POS),
    Field("thrust_gate_deg", hi=90.0, unit="deg", **_POS),
    Field("aero_authority_blend", kind="list",
          rule=lambda v: len(v) == 2 and 0.0 <= v[0] < v[1],
          rule_text="a list [lo, hi] of two finite numbers with 0 <= lo < hi"),
    Field("terminal_hold_s", lo=0.0, hi=10.0, unit="s (0: the mission's cut-off only)"),
    Field("terminal_tilt_window_s", lo=0.0, hi=60.0, unit="s (0: no tilt cap)"),
    Field("terminal_tilt_max_deg", hi=90.0, hi_open=True, unit="deg", **_POS),
)

#: Keys of ``[reference_shaper]``, in the order of
#: :class:`~rlvstab.control.closed_loop_law.ReferenceShaper`'s arguments.
SHAPER_FIELDS = (
    Field("wn_radps", hi=100.0, unit="rad/s", **_POS),
    Field("zeta", hi=10.0, **_POS),
    Field("rate_max_deg_s", hi=1000.0, unit="deg/s", **_POS),
    Field("acc_max_deg_s2", hi=10000.0, unit="deg/s^2", **_POS),
)

#: ``simulate_closed_loop`` keyword of a key whose SI name differs.
_NAMES = {"slew_rate_rad_s": "slew_rate_radps"}


def closed_loop_path():
    """The packaged closed-loop options file."""
    return resources.files("rlvstab") / "data" / "control" / "closed_loop.toml"


def closed_loop_defaults(path=None) -> dict:
    """The keyword defaults of the closed-loop flight from an options file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        Default: the packaged ``rlvstab/data/control/closed_loop.toml``.

    Returns
    -------
    dict
        In SI: ``sigma_d_s``, ``k_phi_s``, ``alpha_limiter``, ``trim_margin``,
        ``slew_rate_radps``, ``thrust_gate_rad``, ``terminal_hold_s``,
        ``aero_authority_blend`` (``(lo, hi)``), ``terminal_tilt_window_s``,
        ``terminal_tilt_max_rad`` and ``reference_shaper`` (``(wn_radps, zeta,
        rate_max_radps, acc_max_radps2)``).

    Raises
    ------
    ConfigError
        A missing, unknown or out-of-range key, or a malformed file (one line naming the
        file and the key).
    """
    path = closed_loop_path() if path is None else path
    source = str(path)
    doc, _ = read_toml(path, "closed-loop options file")
    check_keys(doc, ("closed_loop", "reference_shaper"), source)
    values = read_section(doc, "closed_loop", CLOSED_LOOP_FIELDS, source)
    out = {_NAMES.get(k, k): v for k, v in values.items()}
    shaper = read_section(doc, "reference_shaper", SHAPER_FIELDS, source)
    out["reference_shaper"] = tuple(shaper.values())
    return out

