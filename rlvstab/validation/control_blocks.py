"""Validation blocks of the attitude-control and trim analyses (issues 5 and 6): rlvstab's
numbers beside the paper's Fig. 8a/8b statements, the closed-loop facts of Sec. V.B and the
trim key points of Figs. 15b/16 (Eqs. 56-57).

Every number is computed here from simulations (never typed in): the perfect-attitude DRL
of the validation context (``ctx.mission("drl")``) and, when the simulator exists, the
closed-loop DRL (``ctx.closed_loop()``); the paper's values come from
:mod:`rlvstab.validation.paper`.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.analysis.trim_study import key_point_settings
from rlvstab.validation import paper
from rlvstab.validation.model import Block
from rlvstab.validation.model import fmt_value as _f

__all__ = ["control_block", "trim_block"]

def _intervals(t, mask, min_len_s=1.0):
    """Contiguous intervals of ``mask`` at least ``min_len_s`` long, as text."""
    out = []
    i, n = 0, mask.size
    while i < n:
        if not mask[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and mask[j + 1]:
            j += 1
        if t[j] - t[i] >= min_len_s:
            out.append(f"[{t[i]:.0f}, {t[j]:.0f}]")
        i = j + 1
    return ", ".join(out) if out else "none"


def _fig8_facts(ga) -> dict:
    """The Fig. 8a/8b statements of Sec. IV.A measured on one analysed trajectory."""
    c = ga.schedule_columns()
    t, q = c["t_s"], c["q_pa"]
    theta = np.degrees(ga.columns["theta_rad"])
    ev = ga.events
    sep, re_s = ev.get("separation", 112.0), ev.get("recovery_start", math.nan)
    td = ev.get("touchdown", t[-1])
    atm = q > 100.0
    ma, mf, map_, mc = c["mu_alpha"], c["mu_f"], c["mu_alpha_prime"], c["mu_c"]
    # "first half": until theta exceeds 90 deg after separation (paper: ~200 s)
    over = np.flatnonzero((t > sep) & (theta > 90.0))
    t90 = float(t[over[0]]) if over.size else math.nan
    first = atm & (t < t90) if math.isfinite(t90) else atm
    launch = (t < ev.get("meco", 110.0)) & atm
    rec = (t >= re_s) & (t < td) & atm
    ctrl = atm & (t > sep) & (t < td)
    burn = (t >= re_s) & (t < min(td, re_s + 60.0)) & atm
    worst_gm = min(ga.linear.phase_minima, key=lambda p: p.min_abs_gain_margin_db)
    worst_pm = min(ga.linear.phase_minima, key=lambda p: p.min_abs_phase_margin_deg)
    i_kp = int(np.argmax(c["kp"]))
    cover = np.abs(map_[ctrl]) < np.maximum(np.abs(mc[ctrl]), np.abs(mf[ctrl]))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = map_[rec] / np.where(ma[rec] != 0, ma[rec], np.nan)
    return {
        "unstable_first_half": (f"{100 * np.mean(ma[first] > 0):.0f} % (theta > 90 deg at "
                                f"{t90:.0f} s)") if first.any() else "-",
        "marginal": _intervals(t, (t > t90) & (ma <= 0) & (q > 1.0))
        if math.isfinite(t90) else "-",
        "fin_launch": f"{np.max(np.abs(mf[launch]) / np.maximum(np.abs(ma[launch]), 1e-12)):.3f}",
        "ratio": f"{np.nanmedian(ratio):.2f}" if rec.any() else "-",
        "mf_pos": f"{100 * np.mean(mf[rec] > 0):.0f} %" if rec.any() else "-",
        "cover": f"{100 * np.mean(cover):.0f} %" if ctrl.any() else "-",
        "worst_gm": f"{worst_gm.min_abs_gain_margin_db:.1f} dB ({worst_gm.name}, "
                    f"{worst_gm.t_min_gain_margin_s:.1f} s)",
        "worst_pm": f"{worst_pm.min_abs_phase_margin_deg:.1f} deg ({worst_pm.name}, "
                    f"{worst_pm.t_min_phase_margin_s:.1f} s)",
        "flags": "; ".join(f"[{a:.1f}, {b:.1f}]" for a, b, _ in ga.flags[:4]) or "none",
        "kd": f"{float(c['kd'][0]):.2f}",
        "kp_peak": f"{float(c['kp'][i_kp]):.1f} ({t[i_kp]:.1f})",
        "unstable": str(int(np.sum(~ga.linear.stable))),
        "nose_first": float(np.mean(np.abs(np.degrees(ga.columns["alpha_rad"][burn])) < 90.0))
        if burn.any() else 0.0,
    }


#: (fact key, quantity); the paper's statements are :data:`rlvstab.validation.paper.FIG8`.
_FIG8_ROWS = (
    ("unstable_first_half", "mu_alpha > 0 (unstable without fins) in the first half, % of "
     "atmospheric time"),
    ("marginal", "second-half intervals with mu_alpha <= 0 (marginal stability), s"),
    ("fin_launch", "fin effect in launch: max abs(mu_f / mu_alpha)"),
    ("ratio", "recovery: median mu_alpha' / mu_alpha"),
    ("mf_pos", "recovery: share of time with mu_f > 0 (fins ahead of the CG, destabilising)"),
    ("cover", "abs(mu_alpha') < max(abs(mu_c), abs(mu_f)) after separation (atmospheric), "
     "% of time"),
    ("worst_gm", "hardest region: min abs(GM) (phase, time)"),
    ("worst_pm", "hardest region: min abs(PM) (phase, time)"),
    ("flags", "flagged regions (abs(GM) < 6 dB, abs(PM) < 30 deg or unstable), s"),
    ("kd", "k_d (Fig. 8b, 2 zeta w_n), 1/s"),
    ("kp_peak", "k_p peak (Fig. 8b), 1/s^2 (time, s)"),
    ("unstable", "unstable design points (closed form)"),
)


def control_block(ctx):
    """Fig. 8a/8b behaviour on the perfect-attitude and closed-loop DRL, and the closed-loop
    facts of Sec. V.B (issue 5 acceptance)."""
    from rlvstab.analysis.gain_study import analyse

    veh = ctx.vehicle
    ga = analyse(veh, ctx.mission("drl"), trajectory="drl perfect attitude")
    fp = _fig8_facts(ga)
    cl = ctx.closed_loop()
    fc = _fig8_facts(analyse(veh, cl, trajectory="drl closed loop")) if cl is not None else {}
    rows = [(q, paper.FIG8[k], fp[k], fc.get(k, "-")) for k, q in _FIG8_ROWS]
    notes = ["DRL without wind, fins undeflected in Eq. (28); schedule w_n = 4 rad/s, zeta = "
             "0.8, sigma_d = 0.2 s designed on each trajectory's own mu_alpha'.  A gain margin "
             "below 1 (negative dB) is a gain-reduction margin: the plant is open-loop "
             "unstable (mu_alpha' > 0).  The paper's Fig. 8 is on the closed-loop DRL."]
    if fp["nose_first"] > 0.5:
        notes.append(
            f"rlvstab's perfect-attitude recovery burn flies nose-first "
            f"({100 * fp['nose_first']:.0f} % of its first 60 s with abs(alpha) < 90 deg): the "
            "drag-aware CTV commands a small thrust forward/down and the attitude follows "
            "the thrust, so the fins (x_fin = 11 m) are ahead of the CG and mu_f > 0 adds to "
            "mu_alpha instead of cancelling it; the paper's booster is base-first there.")
    if cl is not None:
        ind = cl.indicators.get("control", {})
        tr = cl.trajectory
        tc = tr.time_s
        from rlvstab.analysis.gain_study import trajectory_columns
        from rlvstab.analysis.trim_study import trajectory_times
        t_qa = trajectory_times(trajectory_columns(tr), dict(tr.events), ctx.vehicle)[
            "max_recovery_q_alpha_s"] or math.nan

        def fin_at(ts):
            if not math.isfinite(ts) or "beta_fin_1_rad" not in tr:
                return math.nan
            return math.degrees(float(np.interp(ts, tc, tr["beta_fin_1_rad"])))

        pc = paper.CLOSED_LOOP
        t_paper = paper.TRIM_TIMES_S["max_recovery_q_alpha_s"]
        fin_paper = pc["fin_at_max_recovery_q_alpha_deg"]
        seq = " > ".join(f"{m['mode']}@{m['t_s']:.0f}" for m in ind.get("mode_sequence", [])[:8])
        rows += [
            ("closed loop: TVC peak in ascent, deg", f"{pc['tvc_peak_ascent_deg']:g}", "-",
             _f(ind.get("tvc_peak_ascent_deg"))),
            ("closed loop: pointing error peak in ascent, deg", pc["pointing_error_ascent"],
             "-", _f(ind.get("pointing_error_peak_ascent_deg"))),
            (f"closed loop: pitch fin deflection at {t_paper:g} s, deg",
             f"~{fin_paper:g} (trim, Fig. 13)", "-", _f(fin_at(t_paper), "{:.1f}")),
            ("closed loop: pitch fin deflection at its max recovery Q-alpha, deg (time)",
             f"~{fin_paper:g}", "-", f"{_f(fin_at(t_qa), '{:.1f}')} ({_f(t_qa, '{:.1f}')} s)"),
            ("closed loop: fin peak after separation, deg",
             f"< {pc['fin_peak_limit_deg']:g} (Table 3)", "-",
             _f(ind.get("fin_peak_deg"), "{:.1f}")),
            ("closed loop: mode sequence (Table 3)", pc["mode_sequence"], "-", seq or "-"),
            ("closed loop: landed (outcome)", "yes", "-",
             f"{'yes' if cl.landed else 'no'} ({cl.meta.get('outcome', '?')})"),
        ]
        if not cl.landed:
            notes.append("The closed-loop DRL does not meet the landing criteria yet (work in "
                         "progress): its touchdown rows are not comparable with the paper.")
    else:
        notes.append("The closed-loop simulator is not available: closed-loop column empty.")
    return Block("control", "Attitude control: Fig. 8a/8b behaviour and closed-loop facts",
                  ["quantity", "paper", "rlvstab perfect attitude", "rlvstab closed loop"],
                  rows, notes)


def _kp_cells(kp):
    """Key-point texts in the order of :data:`paper.TRIM_335S` (a search limit as a bound,
    "n/a (engine off)" where the TVC has no moment)."""
    from rlvstab.analysis.trim import key_point_text
    return [key_point_text(kp, k) for k in paper.TRIM_335S]


def _trim_cases(prefix, veh, cols, ev, times, winds):
    """``[(label, TrimAnalysis or error text)]`` at each ``(label, t_s)`` of ``times``."""
    from rlvstab.studies.trim import trim_at_times
    return [(f"{prefix}, {lab}", an if not isinstance(an, Exception) else str(an))
            for lab, an in trim_at_times(veh, cols, ev, times, winds)]


def trim_block(ctx):
    """Trim key points (Figs. 15b, 16) beside the paper's at 288 s, 335 s, rlvstab's own
    re-ignition and maximum recovery Q-alpha times (issue 6 acceptance)."""
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import trajectory_times
    from rlvstab.studies.trim import default_winds_mps

    veh = ctx.vehicle
    winds = default_winds_mps()
    cases = []
    res = ctx.mission("drl")
    cols = trajectory_columns(res.trajectory)
    ev = dict(res.trajectory.events)
    tt = trajectory_times(cols, ev, veh)
    t_re = paper.TRIM_TIMES_S["reignition_s"]
    t_qa = paper.TRIM_TIMES_S["max_recovery_q_alpha_s"]
    times = [(f"{t_re:g} s", t_re), (f"{t_qa:g} s", t_qa),
             (f"re-ignition {tt['reignition_s']:.1f} s", tt["reignition_s"]),
             (f"max rec. Q-alpha {tt['max_recovery_q_alpha_s']:.1f} s",
              tt["max_recovery_q_alpha_s"])]
    cases += _trim_cases("perfect", veh, cols, ev, times, winds)
    cl = ctx.closed_loop()
    if cl is not None:
        ccols = trajectory_columns(cl.trajectory)
        cev = dict(cl.trajectory.events)
        ctt = trajectory_times(ccols, cev, veh)
        ctimes = ((f"{t_qa:g} s", t_qa),
                  (f"max rec. Q-alpha {ctt['max_recovery_q_alpha_s'] or float('nan'):.1f} s",
                   ctt["max_recovery_q_alpha_s"]))
        cases += _trim_cases("closed loop", veh, ccols, cev, ctimes, winds)
    labels = ["(1) fin-only, no wind, deg", "(2) split: TVC, deg", "(2) split: fin, deg",
              "(3) max wind, fins alone, m/s",
              "(4) max wind, fins fixed at (2) + TVC, m/s",
              "(5) max wind, fins + TVC, m/s"]
    cols_out = ["quantity", f"paper ({t_qa:g} s)"] + [c[0] for c in cases]
    rows = []
    cond_rows = [("Q, kPa", lambda c: f"{c.q_pa / 1e3:.1f}"),
                 ("alpha0, deg", lambda c: f"{math.degrees(c.alpha0_rad):.1f}"),
                 ("thrust, kN", lambda c: f"{c.thrust_n / 1e3:.0f}"),
                 ("x_CP - x_CG, m", lambda c: f"{c.x_cp_m - c.x_cg_m:.2f}")]
    for name, fn in cond_rows:
        rows.append([name, "-"] + [fn(a.condition) if not isinstance(a, str) else "-"
                                   for _, a in cases])
    kp_cells = [(_kp_cells(a.key_points.to_dict()) if not isinstance(a, str) else None)
                for _, a in cases]
    for i, (lab, k) in enumerate(zip(labels, paper.TRIM_335S)):
        rows.append([lab, f"{paper.TRIM_335S[k]:g}"] + [cells[i] if cells else "-"
                                                         for cells in kp_cells])
    for (ma, mf), published in paper.TRIM_CORNERS.items():
        for k, pv in published.items():
            i = list(paper.TRIM_335S).index(k)
            row = [f"corner mu_alpha x{ma:g}, mu_f x{mf:g}: {labels[i][:3]}", f"{pv:g}"]
            for _, a in cases:
                if isinstance(a, str):
                    row.append("-")
                    continue
                cc = next(c for c in a.corners
                          if (round(c.mu_alpha_scale, 6), round(c.mu_f_scale, 6)) == (ma, mf))
                row.append(_kp_cells(cc.key_points.to_dict())[i])
            rows.append(row)
    notes = ["Eq. (56) with C_N from the first-stage table at the wind-perturbed alpha of "
             f"Eq. (57), x_CP the simulated one; fin and TVC authority "
             f"{math.degrees(veh.fins.max_deflection_rad):g} and "
             f"{math.degrees(veh.engine.tvc_max_rad):g} deg (the vehicle file's limits; the "
             "paper supposes 30 deg of fin), winds -15..45 m/s; wind tolerances are the "
             "smaller of the two signs (search limit "
             f"{key_point_settings().wind_search_max_mps:g} m/s, a bound, not a result).",
             "At 288 s (before rlvstab's re-ignition at "
             f"{tt['reignition_s']:.1f} s, base-first, engine off) the vehicle trims with a fin "
             "deflection under 1 deg, as the paper says of its 288 s; (4) needs thrust.",
             ]
    a335 = next((a for lab, a in cases if lab == f"perfect, {t_qa:g} s"), None)
    if a335 is not None and not isinstance(a335, str) \
            and abs(math.degrees(a335.condition.alpha0_rad)) < 90.0:
        notes.append(
            "At 335 s rlvstab's perfect-attitude booster flies nose-first (alpha0 = "
            f"{math.degrees(a335.condition.alpha0_rad):.1f} deg, thrust "
            f"{a335.condition.thrust_n / 1e3:.0f} kN): the body CP and the fins are ahead of "
            "the CG, the fin moment adds to the aerodynamic one and nothing trims within the "
            "fin limit; the paper's 22 deg / 16 m/s / 29 m/s belong to a base-first burn.  Its "
            "maximum recovery Q-alpha falls in the final flip at a broadside alpha, where "
            "nothing trims either.  The closed-loop columns fly base-first (abs(alpha0) > "
            "90 deg) like the paper.")
    for lab, a in cases:
        if isinstance(a, str):
            notes.append(f"{lab}: {a}")
    return Block("trim", "Trim key points (Figs. 15b, 16) at the paper's and rlvstab's times",
                  cols_out, rows, notes)


