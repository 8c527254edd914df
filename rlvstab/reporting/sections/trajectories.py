"""Trajectories section (paper Figs. 10-11): one subsection per perfect-attitude mission,
with the flight-envelope and time-history figures and the event table."""

from __future__ import annotations

import numpy as np

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import (DEG, add_figure, column, error_text,
                                               event_caption, event_list, fmt, is_failure, num,
                                               phase_caption, split_by_phase, start)
from rlvstab.validation import paper

__all__ = ["EVENT_LABELS", "flight_panels_xy", "trajectories_section"]

#: Events of the events table: (indicator key, label, altitude key).
EVENT_LABELS = [("meco_s", "MECO", None),
                ("separation_s", "Separation", "separation_altitude_m"),
                ("apogee_s", "Apogee", "apogee_altitude_m"),
                ("reignition_s", "Re-ignition", None),
                ("touchdown_s", "Touchdown", None)]


def _velocity_panel(traj, use_phases):
    from rlvstab.reporting.figures import COLOURS
    h, vz, vh = (column(traj, "altitude_m"), column(traj, "v_r_z_mps"),
                 column(traj, "v_horizontal_mps"))
    if h is None or (vz is None and vh is None):
        return None
    series = []
    if vz is not None:
        series += split_by_phase(traj, vz, h / 1e3, "vertical v_z", COLOURS[0], use_phases)
    if vh is not None:
        series += split_by_phase(traj, vh, h / 1e3, "horizontal |v_xy|", COLOURS[1],
                                 use_phases)
    return {"series": series, "xlabel": "Velocity (m/s)", "ylabel": "Altitude (km)"}


def _loads_panel(traj, use_phases):
    from rlvstab.reporting.figures import COLOURS
    mach, q, qh = column(traj, "mach"), column(traj, "q_pa"), column(traj, "heat_flux_w_m2")
    if mach is None or (q is None and qh is None):
        return None
    p = {"series": [], "xlabel": "Mach number (-)", "ylabel": "Dynamic pressure Q (kPa)"}
    if q is not None:
        p["series"] = split_by_phase(traj, mach, q / 1e3, "Q", COLOURS[0], use_phases)
    if qh is not None:
        p["right"] = {"ylabel": "Heat flux Q_H (kW/m²)",
                      "series": split_by_phase(traj, mach, qh / 1e3, "Q_H", COLOURS[1],
                                               use_phases)}
    return p


def _legend_by_colour_and_style(panel: dict, traj, use_phases: bool) -> dict:
    """The panel's legend: one solid entry per quantity (its colour) and, with phases, one
    grey entry per line style naming the phases drawn in it, as the caption says."""
    from rlvstab.reporting.sections.common import phase_styles
    proxies, seen = [], set()
    for part in (panel, panel.get("right") or {}):
        stripped = []
        for x, y, label, style in part.get("series", ()):
            if label and label not in seen:
                seen.add(label)
                proxies.append((label, {"color": style["color"], "linestyle": "-"}))
            stripped.append((x, y, None, style))
        part["series"] = stripped
    if use_phases and traj.phases:
        proxies += [(names, {"color": "#4a525c", "linestyle": ls})
                    for ls, names in phase_styles(traj)]
    panel["legend_proxies"] = proxies
    return panel


def flight_panels_xy(traj, use_phases=True) -> list:
    """Velocity components vs altitude, Q and Q_H vs Mach (left-hand plots of Fig. 10)."""
    return [_legend_by_colour_and_style(p, traj, use_phases)
            for p in (_velocity_panel(traj, use_phases), _loads_panel(traj, use_phases))
            if p is not None]


def _attitude_panel(traj, t):
    att = []
    for ref, actual, sym in (("theta_ref_rad", "theta_rad", "θ"),
                             ("psi_ref_rad", "psi_rad", "ψ")):
        a, lab = column(traj, ref), f"{sym}_ref"
        if a is None:
            a, lab = column(traj, actual), sym
        if a is not None:
            att.append((t, a * DEG, lab, None))
    ae = column(traj, "alpha_eff_rad")
    if ae is not None:
        att.append((t, ae * DEG, "α_eff", None))
    return {"ylabel": "Angle (deg)", "series": att} if att else None


def _thrust_panels(traj, t) -> list:
    """Thrust and |M_aero| along the flight, and the thrust after separation on its own
    scale (the recovery burns, 10-800 kN, vanish beside the 2 MN of the ascent)."""
    thrust, mom = column(traj, "thrust_n"), column(traj, "aero_moment_nm")
    if thrust is None and mom is None:
        return []
    p = {"ylabel": "Thrust T (kN)", "series": []}
    if thrust is not None:
        p["series"] = [(t, thrust / 1e3, "T_ref", None)]
    if mom is not None:
        p["right"] = {"ylabel": "|M_aero| (kN·m)",
                      "series": [(t, np.abs(mom) / 1e3, "|M_aero|", None)]}
    panels = [p]
    sep = num(traj.events.get("separation"))
    if thrust is not None and np.isfinite(sep) and np.any(thrust[t > sep] > 0):
        panels.append({"ylabel": "Thrust after sep. (kN)", "legend": False,
                       "series": [(t, np.where(t > sep, thrust / 1e3, np.nan), None, None)]})
    return panels


def _mass_panels(traj, t):
    panels = []
    m = column(traj, "mass_kg")
    if m is not None:
        panels.append({"ylabel": "Mass (t)", "yscale": "log",
                       "series": [(t, m / 1e3, None, None)], "legend": False})
    s = [(t, a, lab, None) for a, lab in ((column(traj, "x_cp_m"), "x_CP"),
                                           (column(traj, "x_cg_m"), "x_CG")) if a is not None]
    if s:
        panels.append({"ylabel": "Position from base (m)", "series": s})
    return panels


def mission_time_panels(traj) -> list:
    """Right-hand plots of Fig. 10: attitude, thrust and moment, mass, CP/CG."""
    t = np.asarray(traj.time_s, float)
    att = _attitude_panel(traj, t)
    return ([att] if att is not None else []) + _thrust_panels(traj, t) + _mass_panels(traj, t)


def _touchdown_text(name: str, ind: dict) -> str:
    rec = ind.get("recovery") or {}
    txt = (f"{name} under {ind.get('attitude', 'perfect')} attitude control, wind "
           f"'{ind.get('wind', 'none')}'. ")
    landed = ind.get("landed")
    if landed is not None:
        txt += ("The stage lands: " if landed else "The stage does NOT land: ")
        txt += (f"touchdown at {fmt(abs(num(rec.get('touchdown_vz_mps'))), 2)} m/s vertical, "
                f"{fmt(rec.get('touchdown_vxy_mps'), 2)} m/s horizontal, "
                f"{fmt(rec.get('touchdown_rxy_m'), 2)} m from the pad centre, "
                f"{fmt(rec.get('propellant_margin_pct'), 2)} % of the propellant left.")
    return txt


def _mission_figures(sub: Section, mk: str, key: str, traj) -> None:
    from rlvstab.reporting.figures.timehistory import time_history_panels
    from rlvstab.reporting.figures.xy import xy_panels
    name, fig_no = mk.upper(), 10 if mk == "drl" else 11
    pxy = flight_panels_xy(traj)
    if pxy:
        add_figure(sub, f"{name}: velocity components against altitude and aerothermal "
                   f"loads against Mach number (cf. paper Fig. {fig_no}, left)."
                   + phase_caption(traj),
                   lambda: xy_panels(pxy, ncols=2, height_in=2.9), key=f"{key}-xy")
    pt = mission_time_panels(traj)
    if pt:
        add_figure(sub, f"{name}: attitude references and total angle of attack, thrust "
                   "and aerodynamic moment (the recovery thrust after separation on its own "
                   "scale), mass, CP and CG positions along the flight "
                   f"(cf. paper Fig. {fig_no}, right); phases shaded."
                   + event_caption(event_list(traj)),
                   lambda: time_history_panels(pt, phases=traj.phases,
                                               events=event_list(traj),
                                               panel_height_in=1.45),
                   key=f"{key}-time")


def _events_table(sub: Section, name: str, key: str, ev: dict) -> None:
    rows = []
    for k, lab, alt_key in EVENT_LABELS:
        if k in ev:
            alt = ev.get(alt_key) if alt_key else None
            rows.append([lab, num(ev.get(k)), num(alt) / 1e3 if alt is not None else None])
    if not rows:
        return
    notes = []
    if ev.get("apogee_mach") is not None:
        # the paper gives the apogee Mach number of its DRL flight (Fig. 10) only
        ref = (f"paper, DRL: about {paper.LAUNCH['apogee_mach']:g}" if name == "DRL"
               else f"the paper publishes none for {name}")
        notes.append(f"Mach number at apogee: {fmt(ev['apogee_mach'], 2)} ({ref}).")
    sub.table(f"{name}: events.", ["Event", "Time (s)", "Altitude (km)"], rows,
              notes=notes, key=f"{key}-events")


def _mission_subsection(parent: Section, mk: str, result) -> None:
    name, key = mk.upper(), f"traj-{mk}"
    if is_failure(result):
        parent.subsection(key, f"{name} mission", "failed", error_text(result))
        parent.fail(f"{name}: {error_text(result)}")
        return
    sub = parent.subsection(key, f"{name} mission")
    ind = result.indicators
    sub.paragraph(_touchdown_text(name, ind))
    _mission_figures(sub, mk, key, result.trajectory)
    _events_table(sub, name, key, ind.get("events") or {})


def trajectories_section(missions) -> Section | None:
    """Trajectories for DRL and RTLS (Figs. 10-11): one subsection per mission.

    Parameters
    ----------
    missions : dict of str to MissionResult or Failure, or None
    """
    sec = start("trajectories", "Trajectories", missions)
    if sec is None or sec.status == "failed":
        return sec
    present = {k: v for k, v in missions.items() if v is not None}
    if not present:
        return None
    sec.paragraph("Launch and recovery under perfect attitude control (the attitude equals "
                  "its command and the moments are cancelled, paper Sec. V.A), with CTV "
                  "guidance from 25 km to touchdown.")
    order = [m for m in ("drl", "rtls") if m in present]
    order += [m for m in present if m not in ("drl", "rtls")]
    for mk in order:
        _mission_subsection(sec, mk, present[mk])
    return sec
