"""Readable text summaries of mission results (Table 4 beside the paper's values).

Used by ``rlvstab simulate``; the paper's values come from :mod:`rlvstab.validation.paper`.
"""

from __future__ import annotations

from rlvstab.validation.paper import TABLE4

__all__ = ["table4_rows", "summary_table"]

_ROWS = (
    ("propellant burnt, % of initial", "propellant_burnt_pct", "{:.2f}"),
    ("max Q, kPa", "max_q_kpa", "{:.1f}"),
    ("max heat flux, kW/m^2", "max_heat_flux_kw_m2", "{:.1f}"),
    ("touchdown |v_z|, m/s", "touchdown_vz_mps", "{:.2f}"),
    ("touchdown |v_xy|, m/s", "touchdown_vxy_mps", "{:.2f}"),
    ("touchdown |r_xy|, m", "touchdown_rxy_m", "{:.3f}"),
    ("propellant margin, %", "propellant_margin_pct", "{:.2f}"),
)


def _fmt(fmt, v):
    return "-" if v is None else fmt.format(v)


def table4_rows(indicators: dict, mission_kind: str):
    """Rows ``(label, paper_launch, ours_launch, paper_recovery, ours_recovery)``."""
    paper_rec = TABLE4.get(mission_kind, {})
    rows = []
    for label, key, fmt in _ROWS:
        rows.append((label,
                     _fmt(fmt, TABLE4["launch"].get(key)),
                     _fmt(fmt, indicators["launch"].get(key)),
                     _fmt(fmt, paper_rec.get(key)),
                     _fmt(fmt, indicators["recovery"].get(key))))
    return rows


def summary_table(result, mission=None) -> str:
    """Plain-text summary of a mission result for the terminal.

    Parameters
    ----------
    result : MissionResult
        The flown mission.
    mission : MissionConfig, optional
        The mission flown: its recovery guidance law and ``[landing]`` criteria are
        printed (default: the named mission of ``result.meta["mission"]``, or DRL).
    """
    if mission is None:
        from rlvstab.missions import MISSIONS, load_mission
        name = str(result.meta.get("mission", "drl"))
        mission = load_mission(name if name in MISSIONS else "drl")
    ind = result.indicators
    kind = result.meta.get("mission", ind.get("mission", ""))
    kind = "rtls" if "rtls" in str(kind) else "drl"
    head = ("indicator", "paper launch", "rlvstab launch", f"paper {kind.upper()}",
            f"rlvstab {kind.upper()}")
    rows = [head] + table4_rows(ind, kind)
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    line = lambda r: "  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i])  # noqa: E731
                               for i, c in enumerate(r))
    ev = ind["events"]
    from rlvstab.studies.flights import guidance_of
    out = [f"rlvstab simulate: mission {ind['mission']}, guidance {guidance_of(mission)}, "
           f"attitude {ind['attitude']}, wind {ind['wind']}, seed {ind['seed']}",
           f"outcome: {result.meta.get('outcome', '?')}; landed: {ind['landed']} "
           f"(criteria: |v_z| <= {mission.landing_vz_max_mps:g} m/s, |v_xy| <= "
           f"{mission.landing_vxy_max_mps:g} m/s, |r_xy| <= {mission.landing_rxy_max_m:g} m, "
           "propellant left)",
           "", line(head), line(["-" * w for w in widths])]
    out += [line(r) for r in rows[1:]]
    fmt = (lambda v, f="{:.1f}": "-" if v is None else f.format(v))  # noqa: E731
    out += ["", "events: MECO {} s, separation {} s at {} km, apogee {} s at {} km (Mach {}), "
            "re-ignition {} s, touchdown {} s".format(
                fmt(ev["meco_s"]), fmt(ev["separation_s"]),
                fmt(ev["separation_altitude_m"] / 1e3), fmt(ev["apogee_s"]),
                fmt(ev["apogee_altitude_m"] / 1e3), fmt(ev["apogee_mach"], "{:.2f}"),
                fmt(ev["reignition_s"]), fmt(ev["touchdown_s"], "{:.2f}"))]
    pad = result.pad
    out.append("recovery pad: lat {:.5f} deg, lon {:.5f} deg ({} km downrange, {} km "
               "crossrange of the launch site)".format(
                   pad["latitude_deg"], pad["longitude_deg"],
                   fmt(pad["downrange_from_launch_m"] / 1e3, "{:.2f}"),
                   fmt(pad["crossrange_from_launch_m"] / 1e3, "{:.2f}")))
    out.append("heat flux in kW/m^2 (the paper's Table 4 label kW/cm^2 is a typo)")
    return "\n".join(out)
