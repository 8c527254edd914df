"""Trim section (paper Figs. 15-16, Eq. 56): trim curves at each analysed time, key points
beside the paper's and the corner cases of mu_alpha and mu_f."""

from __future__ import annotations

import math

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import add_figure, num, start
from rlvstab.validation import paper

__all__ = ["TRIM_KEYS", "trim_section"]

#: Key points of Fig. 15b: (label, unit, key of ``KeyPoints.to_dict()``).
TRIM_KEYS = [
    ("(1) fin-only trim, no wind", "deg", "fin_only_no_wind_deg"),
    ("(2) split point: TVC deflection", "deg", "split_tvc_deg"),
    ("(2) split point: fin deflection", "deg", "split_fin_deg"),
    ("(3) max wind, fins alone", "m/s", "max_wind_fins_only_mps"),
    ("(4) max wind, fins fixed at (2) + TVC", "m/s", "max_wind_fixed_fin_tvc_mps"),
    ("(5) max wind, fins and TVC at full authority", "m/s", "max_wind_both_mps"),
]

#: Flight-condition rows: (key of ``FlightCondition.to_dict()``, label, unit, factor).
_CONDITION_ROWS = [
    ("q_pa", "Dynamic pressure Q", "kPa", 1e-3), ("mach", "Mach number", "-", 1),
    ("alpha0_deg", "Angle of attack α_0", "deg", 1), ("airspeed_mps", "Airspeed", "m/s", 1),
    ("thrust_n", "Thrust", "kN", 1e-3), ("x_cg_m", "x_CG", "m", 1), ("x_cp_m", "x_CP", "m", 1),
    ("x_pvp_m", "x_PVP", "m", 1), ("x_fin_m", "x_fin", "m", 1), ("s_ref_m2", "S_ref", "m²", 1),
    ("s_fin_m2", "S_fin", "m²", 1), ("c_fin_max", "C_fin,max", "-", 1),
    ("configuration", "Configuration", "", None)]


def kp_text(v) -> str:
    """A key-point value as text ("not trimmable" where there is none)."""
    x = num(v)
    return "not trimmable" if not math.isfinite(x) else f"{x:.1f}".replace("-", "−")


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
    t_s = an.condition.t_s
    fin_max, tvc_max = _ranges_deg(an)
    curves, kp = an.curves.to_list(), an.key_points.to_dict()
    add_figure(sec, f"Trim curves at {case.label} (t = {t_s:.0f} s), one colour per wind "
               "speed; dashed box: the fin and TVC ranges; numbered: key points "
               f"(cf. paper Fig. 15{'ab'[i] if i < 2 else ''}).",
               lambda: trim_curves(curves, _marks(kp), fin_max, tvc_max, title=case.label),
               key=f"trim-{i}")


def _conditions_table(sec: Section, cases) -> None:
    conds = [c.analysis.condition.to_dict() for c in cases]
    rows = []
    for k, lab, unit, f in _CONDITION_ROWS:
        vals = [d.get(k) for d in conds]
        if all(v is None for v in vals):
            continue
        rows.append([lab, unit] + [v * f if f is not None and isinstance(v, (int, float))
                                   else v for v in vals])
    if rows:
        sec.table("Flight conditions of the trim analyses.", ["Quantity", "Unit"] +
                  [f"{c.label} ({c.analysis.condition.t_s:.0f} s)" for c in cases],
                  rows, key="trim-conditions")


def _key_points_table(sec: Section, cases) -> None:
    kps = [c.analysis.key_points.to_dict() for c in cases]
    rows = [[lab, unit] + [kp_text(kp.get(k)) for kp in kps] + [f"{paper.TRIM_335S[k]:g}"]
            for lab, unit, k in TRIM_KEYS]
    sec.table("Trim key points beside the paper's (Fig. 15b, maximum recovery Qα at 335 s).",
              ["Key point", "Unit"] + [c.label for c in cases] + ["Paper (335 s)"], rows,
              notes=["At re-ignition (288 s) the paper finds the vehicle always trimmable with "
                     "fin or TVC deflections under 1°.",
                     "'not trimmable': no solution within the authority."],
              key="trim-keypoints")


def _corner_row(corner) -> list:
    ma, mf = corner.mu_alpha_scale, corner.mu_f_scale
    kp = corner.key_points.to_dict()
    published = paper.TRIM_CORNERS.get((round(ma, 2), round(mf, 2)), {})
    row = [f"{ma:g}", f"{mf:g}"]
    for _, _, k in TRIM_KEYS:
        txt = kp_text(kp.get(k))
        if k in published:
            txt += f" (paper {published[k]:g})"
        row.append(txt)
    return row


def _corner_figures(sec: Section, i: int, case) -> None:
    from rlvstab.reporting.figures.trim import trim_curves
    fin_max, tvc_max = _ranges_deg(case.analysis)
    named = [c for c in case.analysis.corners if c.label and c.curves is not None]
    for j, c in enumerate(named):
        title = f"μ_α × {c.mu_alpha_scale:g}, μ_f × {c.mu_f_scale:g}"
        add_figure(sec, f"Trim curves at {case.label} with μ_α × {c.mu_alpha_scale:g} and "
                   f"μ_f × {c.mu_f_scale:g} (cf. paper Fig. 16).",
                   lambda c=c, title=title: trim_curves(
                       c.curves.to_list(), _marks(c.key_points.to_dict()), fin_max, tvc_max,
                       title=title),
                   key=f"trim-{i}-corner-{j}")


def _corners(sec: Section, i: int, case) -> None:
    corners = case.analysis.corners
    if not corners:
        return
    sec.table(f"Corner cases at {case.label}: key points with μ_α and μ_f scaled "
              "(cf. paper Fig. 16).",
              ["μ_α scale", "μ_f scale", "(1) deg", "(2) TVC deg", "(2) fin deg",
               "(3) m/s", "(4) m/s", "(5) m/s"], [_corner_row(c) for c in corners],
              key=f"trim-corners-{i}")
    _corner_figures(sec, i, case)


def trim_section(study) -> Section | None:
    """Trim (Figs. 15-16): trim curves at each time, key points beside the paper's, corner
    cases of mu_alpha and mu_f.

    Parameters
    ----------
    study : TrimStudy or Failure or None
        :func:`rlvstab.studies.trim.trim_study` result: its ``cases`` (TrimCase) are one
        labelled TrimAnalysis, with the corner cases, per flight time.
    """
    sec = start("trim", "Trim", study)
    if sec is None or sec.status == "failed":
        return sec
    cases = list(study.cases)
    if not cases:
        return None
    sec.paragraph("Solutions of the pitch-moment balance of Eq. (56) in the plane of fin and "
                  "TVC deflections for normal wind speeds v_w (Eq. 57), at the recovery "
                  "re-ignition and at the maximum recovery Qα (the paper: 288 s and 335 s). "
                  "Key points as in the paper's Fig. 15b: (1) fin-only trim without wind, "
                  "(2) a split with a given TVC deflection, (3)-(5) the largest wind "
                  "trimmable with fins alone, with fins fixed at (2) plus TVC, and with both "
                  "at full authority.")
    for i, case in enumerate(cases):
        _curves_figure(sec, i, case)
    _conditions_table(sec, cases)
    _key_points_table(sec, cases)
    for i, case in enumerate(cases):
        _corners(sec, i, case)
    return sec
