"""Stability and control section (paper Fig. 8, Sec. IV.A): effectiveness, scheduled gains,
margins and closed-loop poles along the flight, from a gains analysis.

The analysis (``GainsAnalysis``: effectiveness ``history``, gain ``schedule``, ``linear``
analysis with its per-phase minima, flagged regions, key times) is computed by the
analysis layer; this module only lays it out.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.reporting.model import Cell, Section
from rlvstab.reporting.sections.common import add_figure, column_texts, fmt, start

__all__ = ["stability_section"]

#: Columns of the key-times table: (attribute path, label).
_KEY_COLUMNS = [("history.mu_alpha", "μ_α"), ("history.mu_f", "μ_f"),
                ("history.mu_alpha_prime", "μ_α′"), ("history.mu_c", "μ_c"),
                ("history.mu_t", "μ_t"), ("schedule.kp", "k_p"), ("schedule.kd", "k_d"),
                ("linear.gain_margin_db", "GM (dB)"), ("linear.phase_margin_deg", "PM (deg)")]


def _array(ga, path: str, n: int) -> np.ndarray:
    part, name = path.split(".")
    a = np.asarray(getattr(getattr(ga, part), name), float).ravel()
    if a.size != n:
        raise ValueError(f"gains analysis {path}: {a.size} values for {n} times")
    return a


def _effectiveness_figure(sec: Section, ga, t) -> None:
    from rlvstab.reporting.figures.stability import signed_sqrt
    from rlvstab.reporting.figures.timehistory import time_history_panels
    h = ga.history
    panels = [
        {"ylabel": "√|μ|·sgn μ (rad/s)",
         "series": [(t, signed_sqrt(h.mu_alpha), "μ_α", None),
                    (t, signed_sqrt(h.mu_alpha_prime), "μ_α′", None)]},
        {"ylabel": "√|μ|·sgn μ (rad/s)",
         "series": [(t, signed_sqrt(h.mu_f), "μ_f", None), (t, signed_sqrt(h.mu_c), "μ_c", None),
                    (t, signed_sqrt(h.mu_t), "μ_t", None)]}]
    add_figure(sec, "Aerodynamic (μ_α, μ_α′) and control (μ_f fins, μ_c TVC, μ_t "
               "thrusters) effectiveness along the DRL flight (cf. paper Fig. 8a).",
               lambda: time_history_panels(panels, phases=ga.phases, panel_height_in=1.7),
               key="stab-effectiveness")


def _gains_figure(sec: Section, ga, t) -> None:
    from rlvstab.reporting.figures.timehistory import time_history_panels
    s = ga.schedule
    panels = [{"ylabel": "k_p (1/s²)", "series": [(t, s.kp, None, None)], "legend": False},
              {"ylabel": "k_d (1/s)", "series": [(t, s.kd, None, None)], "legend": False}]
    add_figure(sec, f"Scheduled PD gains for ω_n = {s.wn} rad/s, ζ = {s.zeta} "
               "(cf. paper Fig. 8b).",
               lambda: time_history_panels(panels, phases=ga.phases, panel_height_in=1.5),
               key="stab-gains")


def _max_real_pole(ga, t):
    lin = ga.linear
    pp = np.asarray(lin.poles, complex)
    if pp.ndim == 1:
        pp = pp[:, None]
    if not pp.size:
        return None
    max_real = np.nanmax(pp.real, axis=1)
    pt = np.asarray(lin.t_s, float).ravel()
    return max_real if pt.size == t.size else np.interp(t, pt, max_real)


def _margins_figure(sec: Section, ga, t) -> None:
    from rlvstab.reporting.figures.timehistory import time_history_panels
    lin = ga.linear
    # an open-loop unstable plant has a lower gain margin (< 0 dB); its distance from
    # 0 dB is what the limit applies to, as in rlvstab.analysis.linear
    gm = np.abs(_array(ga, "linear.gain_margin_db", t.size))
    gm = np.where(np.isfinite(gm), gm, np.nan)
    panels = []
    if np.isfinite(gm).any():
        panels.append({"ylabel": "|Gain margin| (dB)", "series": [(t, gm, None, None)],
                       "hlines": [(lin.gm_min_db, f"limit {lin.gm_min_db:g} dB")]})
    else:
        sec.paragraph("The gain margin is infinite at every scheduled time (no phase "
                      "crossover); it is not plotted.", "note")
    panels.append({"ylabel": "Phase margin (deg)",
                   "series": [(t, _array(ga, "linear.phase_margin_deg", t.size), None, None)],
                   "hlines": [(lin.pm_min_deg, f"limit {lin.pm_min_deg:g}°")]})
    max_real = _max_real_pole(ga, t)
    drawn = max_real is not None and not _poles_constant(ga)
    if drawn:
        panels.append({"ylabel": "max Re(pole) (1/s)", "series": [(t, max_real, None, None)],
                       "hlines": [(0.0, "stability boundary")]})
    add_figure(sec, "Stability margins of the attitude loop along the flight "
               "(control.stability_margins)"
               + (" and the largest real part of the closed-loop poles" if drawn else "")
               + "; red bands: flagged regions.",
               lambda: time_history_panels(panels, phases=ga.phases, flags=ga.flags,
                                           panel_height_in=1.5),
               key="stab-margins")


#: Relative spread below which the closed-loop poles count as one point along the flight.
_POLE_SPREAD_REL = 0.01


def _finite_poles(ga) -> np.ndarray:
    pp = np.asarray(ga.linear.poles, complex)
    return pp[np.isfinite(pp)] if pp.size else pp.ravel()


def _poles_constant(ga) -> bool:
    """True when every closed-loop pole stays within 1 % of its scale along the flight
    (the scheduled gains place them, Eq. 52): a map or a history of them shows nothing."""
    pp = np.asarray(ga.linear.poles, complex)
    if pp.ndim == 1:
        pp = pp[:, None]
    if not pp.size or not np.isfinite(pp).any():
        return False
    scale = np.nanmax(np.abs(pp))
    spread = np.nanmax(np.abs(pp - np.nanmedian(pp.real, axis=0) - 1j * np.nanmedian(
        pp.imag, axis=0)))
    return bool(spread <= _POLE_SPREAD_REL * scale)


def _pole_text(pp) -> str:
    uniq = []
    for p in sorted(pp, key=lambda z: (z.real, z.imag)):
        if not any(abs(p - q) <= _POLE_SPREAD_REL * max(abs(p), 1e-9) for q in uniq):
            uniq.append(p)
    return ", ".join(f"{p.real:.2f}{'+' if p.imag >= 0 else '−'}{abs(p.imag):.2f}j".replace(
        "-", "−") if abs(p.imag) > 1e-9 else f"{p.real:.2f}".replace("-", "−") for p in uniq)


def _poles_figure(sec: Section, ga) -> None:
    from rlvstab.reporting.figures.stability import pole_map
    if _poles_constant(ga):
        sec.paragraph("The closed-loop poles of the attitude loop stay at s = "
                      f"{_pole_text(_finite_poles(ga))} (1/s) at every scheduled time, within "
                      f"{100 * _POLE_SPREAD_REL:g} %: the scheduled gains place them there "
                      "(Eq. 52), so neither their s-plane map nor their largest real part is "
                      "drawn.")
        return
    add_figure(sec, "Closed-loop poles of the attitude loop in the s-plane, coloured "
               "by flight time.", lambda: pole_map(ga.linear.t_s, ga.linear.poles),
               key="stab-poles")


def _key_times_table(sec: Section, ga, t) -> None:
    idx = [int(k["index"]) for k in ga.key_times]
    if not idx:
        return
    cols = [[fmt(v, 1) for v in _array(ga, path, t.size)[idx]]  # margins: 0.1 dB / deg
            if path.startswith("linear.") else column_texts(_array(ga, path, t.size)[idx])
            for path, _ in _KEY_COLUMNS]
    times = column_texts(t[idx], 4)
    rows = [[times[k]] + [c[k] for c in cols] for k in range(len(idx))]
    sec.table("Effectiveness (1/s²), gains and margins at key times.",
              ["t (s)"] + [lab for _, lab in _KEY_COLUMNS], rows, key="stab-keytimes")


def _finite_or_none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _minima_table(sec: Section, ga) -> None:
    lin = ga.linear
    rows = []
    for p in lin.phase_minima:
        row = [p.name]
        for v, at, lim in ((p.min_abs_gain_margin_db, p.t_min_gain_margin_s, lin.gm_min_db),
                           (p.min_abs_phase_margin_deg, p.t_min_phase_margin_s,
                            lin.pm_min_deg)):
            v = _finite_or_none(v)
            row += [Cell(v, None if v is None else ("pass" if v >= lim else "fail")),
                    at if v is not None else None]
        rows.append(row)
    if rows:
        sec.table(f"Minimum margins per flight phase (limits {lin.gm_min_db:g} dB, "
                  f"{lin.pm_min_deg:g}°); infinite gain margins are ignored.",
                  ["Phase", "Min |GM| (dB)", "at t (s)", "Min |PM| (deg)", "at t (s)"], rows,
                  key="stab-minima")


def _flags_and_iterations(sec: Section, ga) -> None:
    if ga.flags:
        sec.table("Flagged regions: margins below the limits or unstable closed loop.",
                  ["From t (s)", "To t (s)", "Reason"], [[a, b, r] for a, b, r in ga.flags],
                  key="stab-flags")
    else:
        sec.paragraph("No scheduled time has margins below the limits or an unstable closed "
                      "loop.")
    its = ga.iterations
    if its:
        cols = list(dict.fromkeys(k for it in its for k in it))
        sec.table("Design iterations (design → closed-loop simulation → redesign).", cols,
                  [[it.get(c) for c in cols] for it in its], key="stab-iterations")


def stability_section(gains) -> Section | None:
    """Stability and control: Fig. 8a effectiveness (sqrt|mu| sgn mu), Fig. 8b gains,
    margins and closed-loop poles along the flight, flagged regions, phase minima.

    Parameters
    ----------
    gains : GainsAnalysis or Failure or None
        ``columns["t_s"]``, ``history`` (mu_alpha, mu_f, mu_alpha_prime, mu_c, mu_t),
        ``schedule`` (wn, zeta, sigma_d, kp, kd), ``linear`` (margins, poles, thresholds,
        phase_minima), ``phases``, ``key_times``, ``flags``, ``iterations``.
    """
    sec = start("stability", "Stability and control", gains)
    if sec is None or sec.status == "failed":
        return sec
    t = np.asarray(gains.columns["t_s"], float)
    s = gains.schedule
    sec.paragraph(
        "Pitch-channel attitude control: plant θ/m_ctr = 1/(s² − μ_α′) (Eq. 50), PD law with "
        f"a first-order derivative filter (σ_d = {s.sigma_d} s), gains "
        f"placed for ω_n = {s.wn} rad/s and ζ = {s.zeta} (Eq. 52). Effectiveness indicators "
        "are shown as √|μ|·sgn μ (rad/s) as in the paper's Fig. 8a: positive μ_α means an "
        "aerodynamically unstable vehicle.")
    _effectiveness_figure(sec, gains, t)
    _gains_figure(sec, gains, t)
    _margins_figure(sec, gains, t)
    _poles_figure(sec, gains)
    _key_times_table(sec, gains, t)
    _minima_table(sec, gains)
    _flags_and_iterations(sec, gains)
    return sec
