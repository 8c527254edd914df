"""Monte-Carlo section (paper Fig. 12): landing trajectories, touchdown scatter with the
3-sigma ellipse, touchdown-speed histogram and the campaign statistics beside the paper's.

Takes the campaign's own outputs: its summary (``summary.json``) and its run records
(``runs.jsonl`` lines: ``landed``, ``error``, ``touchdown`` ``{"r_xy_m", "v_z_mps",
"v_xy_mps"}``, ``trajectory`` ``{"t_s", "x_m", "y_m", "z_m"}`` in the recovery-pad frame).
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import add_figure, num, start
from rlvstab.validation import paper

__all__ = ["montecarlo_section"]

_MAX_DRAWN = 200


def _landing_figure(sec: Section, runs) -> None:
    from rlvstab.reporting.figures import COLOURS
    from rlvstab.reporting.figures.xy import xy_panels
    paths = []
    for r in runs:
        tr = r.get("trajectory") or {}
        x, y, h = (np.asarray(tr.get(k, []), float) for k in ("x_m", "y_m", "z_m"))
        if x.size and x.size == y.size == h.size:
            paths.append((x, y, h))
    if not paths:
        return
    style = {"color": COLOURS[0], "alpha": 0.35, "lw": 0.6}
    drawn = paths[:_MAX_DRAWN]
    sx = [(x, h / 1e3, None, style) for x, _, h in drawn]
    sy = [(y, h / 1e3, None, style) for _, y, h in drawn]
    add_figure(sec, f"Landing trajectories in the recovery-pad frame ({len(drawn)} of "
               f"{len(paths)} runs drawn; cf. paper Fig. 12a).",
               lambda: xy_panels([{"series": sx, "xlabel": "Down-range x_R (m)",
                                   "ylabel": "Altitude (km)", "legend": False},
                                  {"series": sy, "xlabel": "Cross-range y_R (m)",
                                   "ylabel": "Altitude (km)", "legend": False}],
                                 ncols=2, height_in=2.7), key="mc-landing")


def _touchdown_figures(sec: Section, runs, threshold_mps: float) -> None:
    from rlvstab.reporting.figures.statistics import histogram, scatter_with_ellipse
    td = [r.get("touchdown") or {} for r in runs]
    tx = [num((d.get("r_xy_m") or [None, None])[0]) for d in td]
    ty = [num((d.get("r_xy_m") or [None, None])[1]) for d in td]
    speed = [math.hypot(num(d.get("v_z_mps")), num(d.get("v_xy_mps"))) for d in td]
    if len(tx) >= 3:
        add_figure(sec, "Touchdown positions relative to the pad centre with the 3σ "
                   "covariance ellipse (cf. paper Fig. 12b).",
                   lambda: scatter_with_ellipse(tx, ty, n_sigma=3.0,
                                                xlabel="Down-range x_R (m)",
                                                ylabel="Cross-range y_R (m)"),
                   key="mc-scatter")
    if speed:
        add_figure(sec, f"Touchdown speed |v(t_f)| of the runs; dashed: {threshold_mps:g} m/s.",
                   lambda: histogram(speed, "Touchdown speed |v(t_f)| (m/s)",
                                     threshold=threshold_mps,
                                     threshold_label=f"{threshold_mps:g} m/s"),
                   key="mc-speed")


def _stats_rows(s: dict, n_failed: int, threshold_mps: float) -> list:
    ref = paper.MONTECARLO
    ci = s.get("landed_fraction_ci") or {}
    rows = [["Runs", s.get("runs"), f"{ref['runs']:g}"],
            ["Landed", s.get("landed"), "–"],
            ["Landed fraction (%)", num(s.get("landed_fraction")) * 100, "–"]]
    if ci:
        rows.append(["Landed fraction 95 % interval (%)",
                     f"{100 * num(ci.get('low')):.1f} – {100 * num(ci.get('high')):.1f}", "–"])
    rows += [["Touchdown position 3σ (m)", s.get("touchdown_rxy_3sigma_m"),
              f"{ref['touchdown_rxy_3sigma_m']:g}"],
             [f"Runs above {threshold_mps:g} m/s (%)",
              num(s.get("touchdown_speed_above_threshold_fraction")) * 100,
              f"< {ref['above_threshold_pct_max']:g}"],
             ["Failed runs (errors)", n_failed, "–"]]
    return rows


def montecarlo_section(mc) -> Section | None:
    """Monte-Carlo campaign (Fig. 12): landing trajectories, touchdown scatter with the 3σ
    ellipse, touchdown-speed histogram, statistics beside the paper's.

    Parameters
    ----------
    mc : dict or Failure or None
        ``{"summary": <summary.json>, "runs": [<runs.jsonl record>], "campaign":
        {"mission", "wind", "seed"}}``.
    """
    sec = start("montecarlo", "Monte-Carlo", mc)
    if sec is None or sec.status == "failed":
        return sec
    s = mc["summary"]
    camp = mc.get("campaign") or {}
    runs = list(mc["runs"])
    ok_runs = [r for r in runs if not r.get("error")]
    failed_runs = [r for r in runs if r.get("error")]
    threshold = float(s.get("threshold_speed_mps", paper.MONTECARLO["speed_threshold_mps"]))
    sec.paragraph(f"{s.get('runs', len(runs))} runs of the "
                  f"{str(camp.get('mission', 'drl')).upper()} mission with "
                  f"'{camp.get('wind', 'severe')}' Dryden wind on ascent and descent, master "
                  f"seed {camp.get('seed', '?')} (each run seeded from it by "
                  "SeedSequence.spawn).")
    _landing_figure(sec, ok_runs)
    _touchdown_figures(sec, ok_runs, threshold)
    sec.table("Monte-Carlo statistics beside the paper's (1000 runs, severe wind).",
              ["Statistic", "rlvstab", "Paper"], _stats_rows(s, len(failed_runs), threshold),
              key="mc-stats")
    if failed_runs:
        sec.paragraph(f"{len(failed_runs)} run(s) ended with an error, e.g. run "
                      f"{failed_runs[0].get('run')}: {failed_runs[0].get('error')}", "warning")
    return sec
