"""Summary section: the touchdowns against each mission's landing criteria, key numbers
beside the paper's and the status of every other section."""

from __future__ import annotations

import math

from rlvstab.reporting.model import Cell, Section
from rlvstab.reporting.sections.common import (fmt, is_failure, landed_cell, landing_caption,
                                               landing_cells, num)
from rlvstab.reporting.sections.trim import kp_text
from rlvstab.validation import paper

__all__ = ["summary_section"]

_LEAD = ("This note assesses the flight mechanics, guidance and attitude control of the "
         "{vehicle}: downrange landing (DRL) and return to launch site (RTLS) under perfect "
         "attitude control, the attitude-control design and its stability along the "
         "flight, the closed-loop DRL, and the trim capability against wind.")


def _ok(result) -> bool:
    return result is not None and not is_failure(result)


def _landing_table(sec: Section, results) -> None:
    cases = [("DRL, perfect attitude", results.missions.get("drl"), "drl"),
             ("RTLS, perfect attitude", results.missions.get("rtls"), "rtls"),
             ("DRL, closed-loop attitude", results.closed_loop, results.closed_loop_mission)]
    rows, shown = [], []
    for label, res, mission in cases:
        if res is None:
            continue
        if is_failure(res):
            rows.append([label] + [Cell("–", "muted")] * 4 + [Cell("analysis failed", "fail")])
            continue
        cfg = results.mission_config(mission)
        shown.append(cfg)
        rows.append([label] + landing_cells(res.indicators.get("recovery") or {}, cfg)
                    + [landed_cell(res.indicators)])
    if rows:
        sec.table(landing_caption(shown), ["Case", "|v_z| (m/s)", "|v_xy| (m/s)",
                  "|r_xy| (m)", "Margin (%)", "Result"], rows, key="summary-landing")


def _mission_bullets(results) -> list:
    pub, out = paper.TABLE4_PUBLISHED, []
    drl, rtls = results.missions.get("drl"), results.missions.get("rtls")
    if _ok(drl):
        rec = drl.indicators.get("recovery") or {}
        out.append(f"DRL recovery: {fmt(rec.get('propellant_burnt_pct'), 2)} % of the "
                   f"propellant burnt (paper {pub['propellant_burnt_pct']['DRL']} %), max Q "
                   f"{fmt(rec.get('max_q_kpa'), 1)} kPa (paper {pub['max_q_kpa']['DRL']} kPa), "
                   f"max heat flux {fmt(rec.get('max_heat_flux_kw_m2'), 1)} kW/m² (paper "
                   f"{pub['max_heat_flux_kw_m2']['DRL']} kW/m²).")
    if _ok(rtls):
        rec = rtls.indicators.get("recovery") or {}
        out.append(f"RTLS recovery: {fmt(rec.get('propellant_burnt_pct'), 2)} % burnt "
                   f"(paper {pub['propellant_burnt_pct']['RTLS']} %), propellant margin "
                   f"{fmt(rec.get('propellant_margin_pct'), 2)} % (paper "
                   f"{paper.RECOVERY_TEXT['rtls_propellant_margin_pct']} %).")
    return out


def _gains_bullet(gains) -> list:
    if not _ok(gains):
        return []
    minima = gains.linear.phase_minima
    gm = [p.min_abs_gain_margin_db for p in minima if math.isfinite(p.min_abs_gain_margin_db)]
    pm = [p.min_abs_phase_margin_deg for p in minima
          if math.isfinite(p.min_abs_phase_margin_deg)]
    parts = []
    if gm:
        parts.append(f"minimum |gain margin| {min(gm):.1f} dB")
    if pm:
        parts.append(f"minimum |phase margin| {min(pm):.1f}°")
    if not parts:
        return []
    return [f"Attitude loop (ω_n = {gains.schedule.wn} rad/s, ζ = {gains.schedule.zeta}): "
            + ", ".join(parts) + "."]


def _trim_bullets(trim) -> list:
    if not _ok(trim):
        return []
    out = []
    for c in trim.cases:
        v = kp_text(c.analysis.key_points.to_dict(), "max_wind_both_mps")
        v += " m/s" if v[:1].isdigit() else ""
        out.append(f"Trim at the {c.label}: largest wind trimmable with fins and TVC {v} "
                   f"(paper at 335 s: {paper.TRIM_335S['max_wind_both_mps']:g} m/s).")
    return out


def _montecarlo_bullet(mc) -> list:
    if not _ok(mc):
        return []
    s = mc["summary"]
    return [f"Monte-Carlo ({s.get('runs', '?')} runs): landed fraction "
            f"{fmt(num(s.get('landed_fraction')) * 100, 1)} %, touchdown 3σ "
            f"{fmt(s.get('touchdown_rxy_3sigma_m'), 2)} m (paper "
            f"{paper.MONTECARLO['touchdown_rxy_3sigma_m']:g} m)."]


def _status_table(sec: Section, sections) -> None:
    """One row per section: failed or skipped as the section says; otherwise "flagged"
    with its first findings (:meth:`Section.findings`) when any of its tables marks a
    value, "ok" only when none does."""
    rows = []
    for s in sections:
        if s is None or s.key == "summary":
            continue
        findings = s.findings() if s.status == "ok" else []
        if findings:
            more = f" (+{len(findings) - 2} more)" if len(findings) > 2 else ""
            rows.append([s.title, Cell(f"flagged ({len(findings)})", "fail"),
                         "; ".join(findings[:2]) + more])
            continue
        cls = {"ok": "pass", "failed": "fail", "skipped": "muted"}[s.status]
        note = (s.error or "").splitlines()[0][:110] if s.error else ""
        rows.append([s.title, Cell(s.status, cls), note])
    if rows:
        sec.table("Status of the analyses in this report.", ["Section", "Status", "Note"],
                  rows, key="summary-status")


def summary_section(results, sections: list) -> Section:
    """Summary: landing criteria pass/fail per flight, key numbers, analysis status.

    Parameters
    ----------
    results : ReportResults
        Read: ``inputs`` (vehicle name, mission criteria), ``missions``, ``closed_loop``,
        ``gains``, ``trim``, ``montecarlo``.
    sections : list of Section
        The other sections already built (their status is tabulated).
    """
    sec = Section("summary", "Summary")
    vehicle = getattr(results.inputs, "vehicle", None) if _ok(results.inputs) else None
    name = getattr(vehicle, "name", None)
    sec.paragraph(_LEAD.format(vehicle=f"reusable first stage '{name}'" if name
                               else "reusable first stage"))
    _landing_table(sec, results)
    bullets = (_mission_bullets(results) + _gains_bullet(results.gains)
               + _trim_bullets(results.trim) + _montecarlo_bullet(results.montecarlo))
    if bullets:
        sec.paragraph("Key numbers:")
        sec.bullets(bullets)
    _status_table(sec, sections)
    return sec
