"""Table 4 section: the paper's published launch and recovery indicators beside rlvstab's."""

from __future__ import annotations

import math

from rlvstab.reporting.model import Cell, Section
from rlvstab.reporting.sections.common import decimals, error_text, fmt, is_failure, num, start
from rlvstab.validation import paper

__all__ = ["TABLE4_ROWS", "table4_section"]

#: Rows of Table 4: (indicator label, unit, indicator key); the published values are
#: :data:`rlvstab.validation.paper.TABLE4_PUBLISHED` and, for the propellant margin (given
#: in the text of Sec. V.A, "about"), :data:`_MARGIN_PUBLISHED`.
TABLE4_ROWS = [
    ("Propellant burnt, m_burnt/m_prop(0)", "%", "propellant_burnt_pct"),
    ("Propellant margin left at touchdown", "%", "propellant_margin_pct"),
    ("Maximum dynamic pressure, max Q", "kPa", "max_q_kpa"),
    ("Maximum heat flux, max Q_H", "kW/m²", "max_heat_flux_kw_m2"),
    ("Touchdown vertical speed, |v_Rz(t_f)|", "m/s", "touchdown_vz_mps"),
    ("Touchdown horizontal speed, |v_Rxy(t_f)|", "m/s", "touchdown_vxy_mps"),
    ("Touchdown position error, |r_Rxy(t_f)|", "m", "touchdown_rxy_m"),
]
#: The propellant margins of Sec. V.A ("a margin of about 4.7 %", "only 0.1 %").
_MARGIN_PUBLISHED = {"DRL": f"{paper.TABLE4['drl']['propellant_margin_pct']:g}",
                     "RTLS": f"{paper.TABLE4['rtls']['propellant_margin_pct']:g}"}
_CASES = ("Launch", "DRL", "RTLS")


def _published(key: str) -> dict:
    return _MARGIN_PUBLISHED if key == "propellant_margin_pct" else paper.TABLE4_PUBLISHED[key]


def _shown_decimals(value: float, published_decimals: int) -> int:
    """Decimals that show ``value`` with at least two significant digits (and at least
    the paper's decimals): 0.014 beside a published 0.01 is not "0.01"."""
    if value == 0 or not math.isfinite(value):
        return published_decimals
    need = 1 - int(math.floor(math.log10(abs(value))))
    return min(max(published_decimals, need), 4)


def _row(label, unit, key, case, published: str, value) -> list:
    if key == "touchdown_vz_mps":
        value = abs(value)
    if not math.isfinite(value):
        return [label, unit, case, published, Cell("not available", "muted"), "–", "–"]
    pub = float(published)
    dec = _shown_decimals(value, decimals(published))
    d = value - pub
    # the difference to the decimals of the value shown; two significant digits when that
    # would round it to zero
    d_dec = dec if round(abs(d), dec) > 0 or d == 0 else _shown_decimals(d, dec)
    r = 100 * d / pub if pub else float("nan")
    rel = (f"{r:+.{1 if abs(r) < 10 else 0}f} %".replace("-", "−")
           if math.isfinite(r) else "–")
    return [label, unit, case, published, fmt(value, dec),
            ("+" if d >= 0 else "") + fmt(d, d_dec), rel]


def _indicator_blocks(missions, failed: list) -> dict:
    """{"Launch", "DRL", "RTLS"} -> indicator block; failed missions are listed in
    ``failed``."""
    ind = {}
    for mk in ("drl", "rtls"):
        res = missions.get(mk)
        if res is None:
            continue
        if is_failure(res):
            failed.append(f"{mk.upper()}: {error_text(res)}")
            continue
        ind[mk] = res.indicators
    launch_from = ind.get("drl", ind.get("rtls", {}))
    return {"Launch": launch_from.get("launch") or {},
            "DRL": ind.get("drl", {}).get("recovery") or {},
            "RTLS": ind.get("rtls", {}).get("recovery") or {}}


def table4_section(missions) -> Section | None:
    """Table 4: the paper's published indicators beside rlvstab's, with differences.

    Parameters
    ----------
    missions : dict of str to MissionResult or Failure, or None
        The launch column is taken from the DRL run (the RTLS run's ascent is the same).
    """
    sec = start("table4", "Table 4 comparison", missions)
    if sec is None:
        return None
    sec.paragraph("The nominal launch and recovery indicators of the paper's Table 4 beside "
                  "rlvstab's (perfect attitude control, no wind), with the propellant margins "
                  "the paper gives in its text (Sec. V.A). Differences are rlvstab minus "
                  "paper, relative to the paper's value; rlvstab's values and the "
                  "differences keep at least two significant digits.")
    failed = []
    blocks = _indicator_blocks(missions, failed) if sec.status != "failed" else \
        {c: {} for c in _CASES}
    rows = [_row(label, unit, key, case, _published(key)[case], num(blocks[case].get(key)))
            for label, unit, key in TABLE4_ROWS for case in _CASES
            if case in _published(key)]
    sec.table("Nominal launch and recovery performance indicators: paper (Table 4) and "
              "rlvstab.", ["Indicator", "Unit", "Case", "Paper", "rlvstab", "Difference",
                           "Relative"], rows,
              notes=["The paper prints the heat-flux unit as kW/cm²; with the Sutton-Graves "
                     "relation (Eq. 20) the published values are in kW/m², as used here.",
                     "Launch values are the DRL run's ascent (both missions share it).",
                     "Propellant margins: the paper's text says 'about 4.7 %' (DRL) and "
                     "'only 0.1 %' (RTLS); they are not in its Table 4."],
              key="table4")
    if failed:
        sec.fail("; ".join(failed))
    return sec
