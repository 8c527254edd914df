"""Trim section (paper Figs. 15-16, Eq. 56): trim curves at the paper's times and at
rlvstab's own re-ignition and maximum recovery Q-alpha, the flight condition of each, the key
points beside the paper's with the moment terms that explain the differences, and the corner
cases of mu_alpha and mu_f."""

from __future__ import annotations

import math

from rlvstab.analysis.trim import key_point_text
from rlvstab.reporting.model import Cell, Section
from rlvstab.reporting.sections.common import add_figure, fmt, num, start
from rlvstab.validation import paper

__all__ = ["TRIM_KEYS", "trim_section", "kp_text", "kp_cell"]

#: Key points of Fig. 15b: (label, unit, key of ``KeyPoints.to_dict()``).
TRIM_KEYS = [
    ("(1) fin-only trim, no wind", "deg", "fin_only_no_wind_deg"),
    ("(2) split point: TVC deflection", "deg", "split_tvc_deg"),
    ("(2) split point: fin deflection", "deg", "split_fin_deg"),
    ("(3) max wind, fins alone", "m/s", "max_wind_fins_only_mps"),
    ("(4) max wind, fins fixed at (2) + TVC", "m/s", "max_wind_fixed_fin_tvc_mps"),
    ("(5) max wind, fins and TVC at full authority", "m/s", "max_wind_both_mps"),
]

#: Flight-condition rows: (label, unit, function of (condition dict, moment terms)).
_CONDITION_ROWS = [
    ("Dynamic pressure Q", "kPa", lambda c, m: c["q_pa"] / 1e3, 2),
    ("Mach number", "–", lambda c, m: c["mach"], 2),
    ("Angle of attack α_0", "deg", lambda c, m: c["alpha0_deg"], 1),
    ("x_CP − x_CG", "m", lambda c, m: c["x_cp_m"] - c["x_cg_m"], 2),
    ("Normal-force coefficient C_N(α_0)", "–", lambda c, m: m["c_n"], 3),
    ("Thrust T", "kN", lambda c, m: c["thrust_n"] / 1e3, 1),
    ("Aerodynamic term S_ref (x_CP − x_CG) C_N", "m³", lambda c, m: m["aero_m3"], 2),
    ("Fin term 2 S_fin (x_fin − x_CG) C_fin,max", "m³", lambda c, m: m["fin_m3"], 2),
    ("TVC term T/Q (x_CG − x_PVP)", "m³", lambda c, m: m["tvc_m3"], 2),
]


def kp_text(kp: dict, key: str) -> str:
    """A key point as report text (true minus sign; "≥ 250 m/s (search limit)", "n/a
    (engine off)", "not trimmable")."""
    return key_point_text(kp, key).replace("-", "−")


def kp_cell(kp: dict, key: str):
    """A key point as a table cell: a search limit is marked (a bound, not a result)."""
    text = kp_text(kp, key)
    return Cell(text, "warn") if (kp.get("limited") or {}).get(key) else text


def _marks(kp: dict) -> list:
    """Numbered marks (label, fin deg, TVC deg) of key points (1) and (2)."""
    marks = []
    f1 = num(kp.get("fin_only_no_wind_deg"))
    if math.isfinite(f1):
        marks.append(("1", f1, 0.0))
    f2, t2 = num(kp.get("split_fin_deg")), num(kp.get("split_tvc_deg"))
    if math.isfinite(f2) and math.isfinite(t2):
        marks.append(("2", f2, t2))
    return marks


def _ranges_deg(an):
    return (math.degrees(float(an.curves.fin_grid_rad[-1])),
            math.degrees(float(an.curves.tvc_grid_rad[-1])))


def _curves_figure(sec: Section, i: int, case) -> None:
    from rlvstab.reporting.figures.trim import trim_curves
    an = case.analysis
    fin_max, tvc_max = _ranges_deg(an)
    curves, kp = an.curves.to_list(), an.key_points.to_dict()
    engine = "" if kp["tvc_available"] else " Engine off: no TVC moment, fin-only points."
    add_figure(sec, f"Trim curves at the {case.label}, one colour per wind speed; dashed "
               f"box: the vehicle's fin and TVC limits (±{fin_max:g}°, ±{tvc_max:g}°); "
               f"numbered: key points (1) and (2).{engine}",
               lambda: trim_curves(curves, _marks(kp), fin_max, tvc_max, title=case.label),
               key=f"trim-{i}")


def _conditions_table(sec: Section, cases) -> None:
    rows = []
    for lab, unit, fn, nd in _CONDITION_ROWS:
        vals = [fn(c.analysis.condition.to_dict(), c.moment_terms()) for c in cases]
        rows.append([lab, unit] + [f"{v:.{nd}f}".replace("-", "−") for v in vals])
    sec.table("Flight conditions of the trim analyses and the terms of Eq. (56) they give.",
              ["Quantity", "Unit"] + [c.label for c in cases], rows, key="trim-conditions")


def _key_points_table(sec: Section, cases) -> None:
    kps = [c.analysis.key_points.to_dict() for c in cases]
    rows = [[lab, unit] + [kp_cell(kp, k) for kp in kps] + [f"{paper.TRIM_335S[k]:g}"]
            for lab, unit, k in TRIM_KEYS]
    rows.append(["fin / TVC authority", "deg"]
                + [f"{kp['fin_max_deg']:g} / {kp['tvc_max_deg']:g}" for kp in kps]
                + ["30 / 15"])
    sec.table("Trim key points of rlvstab's flight beside the paper's (Fig. 15b, maximum "
              "recovery Qα at 335 s).",
              ["Key point", "Unit"] + [c.label for c in cases] + ["Paper (335 s)"], rows,
              notes=["At re-ignition (288 s) the paper finds the vehicle always trimmable "
                     "with fin or TVC deflections under 1°.",
                     "'not trimmable': no solution within the authority; '≥ 100 m/s (search "
                     "limit)': trimmable up to the largest wind searched, a bound and not a "
                     "result; 'n/a (engine off)': T = 0, the TVC has no moment.",
                     "The authorities are the vehicle file's fin and TVC limits (the ones the "
                     "closed loop flies with); the paper supposes 30° of fin."],
              key="trim-keypoints")


def _fin_only_need_m3(fin_m3: float, alpha0_deg: float, fin_deg: float) -> float:
    """Aerodynamic term a fin-only trim of ``fin_deg`` balances at ``alpha0`` (Eq. 56 with
    C_fin = C_fin_max sin: F (sin(2 beta - alpha) - sin alpha) / 2, on the mirror side where
    alpha0 > 0), m^3."""
    a = math.radians(abs(alpha0_deg))
    b = math.radians(fin_deg)
    return 0.5 * fin_m3 * abs(math.sin(2 * b - a) - math.sin(a))


def _difference_text(case) -> str:
    """Why the key points at the paper's 335 s differ, from the terms of Eq. (56)."""
    c = case.analysis.condition.to_dict()
    m = case.moment_terms()
    kp = case.analysis.key_points.to_dict()
    need = _fin_only_need_m3(m["fin_m3"], c["alpha0_deg"],
                             paper.TRIM_335S["fin_only_no_wind_deg"])
    ratio = need / abs(m["aero_m3"]) if m["aero_m3"] else math.inf
    off = 180.0 - abs(c["alpha0_deg"])
    text = (f"At the {case.label} rlvstab's stage flies {off:.1f}° off base-first "
            f"(α_0 = {fmt(c['alpha0_deg'], 1)}°) at Q = {c['q_pa'] / 1e3:.1f} kPa, Mach "
            f"{c['mach']:.2f}, with x_CP − x_CG = {fmt(c['x_cp_m'] - c['x_cg_m'], 2)} m and "
            f"C_N = {fmt(m['c_n'], 3)}: the aerodynamic term of Eq. (56) is "
            f"{fmt(m['aero_m3'], 2)} m³ against a fin term of {m['fin_m3']:.1f} m³, so the "
            f"fins alone trim with {kp_text(kp, 'fin_only_no_wind_deg')}° (paper: 22°, "
            f"which with these fins needs an aerodynamic term of about {need:.1f} m³, "
            f"{ratio:.1f} times rlvstab's: a larger angle off base-first, where C_N grows, "
            "and a CP farther from the CG).")
    if not kp["tvc_available"]:
        return text + ("  The engine is off at this time: the TVC key points (2), (4), (5) "
                       "are not applicable.")
    w3 = kp.get("max_wind_fins_only_mps")
    more = "more" if (w3 is None or w3 > paper.TRIM_335S["max_wind_fins_only_mps"]) \
        else "less"
    return text + (f"  The thrust is {c['thrust_n'] / 1e3:.1f} kN, so the TVC term is "
                   f"{fmt(m['tvc_m3'], 2)} m³ per unit sine and 15° of TVC balance "
                   f"{m['tvc_m3'] * math.sin(math.radians(15.0)):.2f} m³: this sets (4), "
                   "the wind held with the fins fixed at (2) and the TVC free.  The fins "
                   f"alone hold {more} wind than the paper's 16 m/s because the aerodynamic "
                   f"term uses {abs(m['aero_m3']) / m['fin_m3'] * 100:.0f} % of the fin "
                   "term at no wind.")


def _corner_row(corner) -> list:
    ma, mf = corner.mu_alpha_scale, corner.mu_f_scale
    kp = corner.key_points.to_dict()
    published = paper.TRIM_CORNERS.get((round(ma, 2), round(mf, 2)), {})
    row = [f"{ma:g}", f"{mf:g}"]
    for _, _, k in TRIM_KEYS:
        cell = kp_cell(kp, k)
        if k in published:
            text = cell.value if isinstance(cell, Cell) else cell
            text += f" (paper {published[k]:g})"
            cell = Cell(text, cell.status) if isinstance(cell, Cell) else text
        row.append(cell)
    return row


def _corner_figures(sec: Section, i: int, case) -> None:
    from rlvstab.reporting.figures.trim import trim_curves
    fin_max, tvc_max = _ranges_deg(case.analysis)
    named = [c for c in case.analysis.corners if c.label and c.curves is not None]
    for j, c in enumerate(named):
        title = f"μ_α × {c.mu_alpha_scale:g}, μ_f × {c.mu_f_scale:g}"
        add_figure(sec, f"Trim curves at the {case.label} with μ_α × {c.mu_alpha_scale:g} "
                   f"and μ_f × {c.mu_f_scale:g} (cf. paper Fig. 16).",
                   lambda c=c, title=title: trim_curves(
                       c.curves.to_list(), _marks(c.key_points.to_dict()), fin_max, tvc_max,
                       title=title),
                   key=f"trim-{i}-corner-{j}")


def _corners(sec: Section, i: int, case) -> None:
    corners = case.analysis.corners
    if not corners:
        return
    sec.table(f"Corner cases at the {case.label}: key points with μ_α and μ_f scaled "
              "(cf. paper Fig. 16).",
              ["μ_α scale", "μ_f scale", "(1) deg", "(2) TVC deg", "(2) fin deg",
               "(3) m/s", "(4) m/s", "(5) m/s"], [_corner_row(c) for c in corners],
              key=f"trim-corners-{i}")
    _corner_figures(sec, i, case)


def _is_max_q_alpha(case) -> bool:
    return "max recovery Q-alpha" in case.label


def trim_section(study) -> Section | None:
    """Trim (Figs. 15-16): trim curves at each time, flight conditions, key points beside the
    paper's with the reasons of the differences, corner cases at the max-Q-alpha times.

    Parameters
    ----------
    study : TrimStudy or Failure or None
        :func:`rlvstab.studies.trim.trim_study` result: its ``cases`` (TrimCase) are one
        labelled TrimAnalysis, with the corner cases, per flight time (the paper's times and
        rlvstab's own); ``skipped`` the times where trim is impossible.
    """
    sec = start("trim", "Trim", study)
    if sec is None or sec.status == "failed":
        return sec
    cases = list(study.cases)
    if not cases:
        return None
    kp0 = cases[0].analysis.key_points.to_dict()
    sec.paragraph("Solutions of the pitch-moment balance of Eq. (56) in the plane of fin and "
                  "TVC deflections for normal wind speeds v_w (Eq. 57), on rlvstab's flight at "
                  "the paper's times (288 s re-ignition, 335 s maximum recovery Qα) and at "
                  "rlvstab's own re-ignition (first thrust of the recovery burn) and maximum "
                  "recovery Qα (median-smoothed, away from transients, manoeuvres and "
                  "actuator saturation).  Key points as in the paper's Fig. 15b: (1) fin-only trim "
                  "without wind, (2) a split with a given TVC deflection, (3)-(5) the largest "
                  "wind trimmable with fins alone, with fins fixed at (2) plus TVC, and with "
                  f"both at full authority (±{kp0['fin_max_deg']:g}° fin, "
                  f"±{kp0['tvc_max_deg']:g}° TVC: the vehicle file's limits).")
    for i, case in enumerate(cases):
        _curves_figure(sec, i, case)
    _conditions_table(sec, cases)
    _key_points_table(sec, cases)
    at335 = next((c for c in cases if c.source == "paper" and _is_max_q_alpha(c)), None)
    if at335 is not None:
        sec.paragraph(_difference_text(at335))
    for label, reason in getattr(study, "skipped", ()):
        sec.paragraph(f"No trim at the {label}: {reason}", "warning")
    for i, case in enumerate(cases):
        if _is_max_q_alpha(case):
            _corners(sec, i, case)
    return sec
