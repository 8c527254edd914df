"""Figures of a Monte-Carlo campaign (paper Fig. 12): landing trajectories, touchdown
dispersion with its 3-sigma ellipse, touchdown speed histogram.

Matplotlib object API only (``matplotlib.figure.Figure``, no pyplot state).  Each function
takes run records (``runs.jsonl`` lines, see :mod:`rlvstab.campaign.store`) and the
summary of :func:`rlvstab.campaign.stats.summarize_runs`, draws on an optional
``ax``/``fig`` and returns the figure.  No statistics are computed here beyond what is
needed to draw.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse

from rlvstab.reporting.figures import save_figure

__all__ = ["plot_landing_trajectories", "plot_touchdown_dispersion",
           "plot_touchdown_speed_histogram", "save_campaign_figures", "FIGURE_NAMES"]

#: Base names of the files written by :func:`save_campaign_figures`.
FIGURE_NAMES = ("mc_landing_trajectories", "mc_touchdown_dispersion", "mc_touchdown_speed")

_OK, _BAD = "#1f77b4", "#d62728"


def _touchdowns(records):
    rows = []
    for r in records:
        td = r.get("touchdown") or {}
        try:
            x, y = (float(c) for c in td["r_xy_m"])
            vz, vxy = float(td["v_z_mps"]), float(td["v_xy_mps"])
        except (KeyError, TypeError, ValueError):
            continue
        rows.append((x, y, vz, vxy, bool(r.get("landed"))))
    return np.asarray(rows, dtype=float).reshape(-1, 5)


def plot_landing_trajectories(records: Sequence[Mapping], ax=None, max_runs: int = 1000):
    """3-D landing trajectories in the recovery-pad frame (Fig. 12a).

    Parameters
    ----------
    records : sequence of dict
        Run records with ``trajectory`` ``{"x_m", "y_m", "z_m"}``.
    ax : mpl_toolkits.mplot3d.Axes3D, optional
    max_runs : int
        At most this many trajectories are drawn (the first by run index).
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    if ax is None:
        fig = Figure(figsize=(6.4, 5.6), layout="constrained")
        ax = fig.add_subplot(projection="3d")
    fig = ax.figure
    ok, bad = [], []
    for r in sorted(records, key=lambda r: r["run"])[:max_runs]:
        tr = r.get("trajectory") or {}
        try:
            seg = np.column_stack([tr["x_m"], tr["y_m"], tr["z_m"]]).astype(float)
        except (KeyError, TypeError, ValueError):
            continue
        if seg.shape[0] >= 2:
            (ok if r.get("landed") else bad).append(seg)
    for segs, colour, label in ((ok, _OK, "landed"), (bad, _BAD, "not landed")):
        if segs:
            ax.add_collection3d(Line3DCollection(segs, colors=colour, linewidths=0.5,
                                                 alpha=0.35, label=f"{label} ({len(segs)})"))
    allpts = np.concatenate(ok + bad) if (ok or bad) else np.zeros((1, 3))
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    pad = np.maximum(0.05 * (hi - lo), 1.0)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_zlim(max(0.0, lo[2] - pad[2]), hi[2] + pad[2])
    ax.scatter([0.0], [0.0], [0.0], color="k", marker="x", s=30, label="pad centre")
    ax.set_xlabel("x_R (m)")
    ax.set_ylabel("y_R (m)")
    ax.set_zlabel("altitude above pad (m)")
    ax.set_title(f"Landing trajectories ({len(ok) + len(bad)} runs)")
    ax.legend(loc="upper left", fontsize="small")
    return fig


def plot_touchdown_dispersion(records: Sequence[Mapping], summary: Mapping | None = None,
                              fig=None, threshold_speed_mps: float | None = None):
    """Touchdown position with the 3-sigma ellipse, and touchdown velocity (Fig. 12b).

    Left: horizontal touchdown position in the recovery-pad frame with the 3-sigma ellipse
    of ``summary['touchdown_position']``.  Right: horizontal vs vertical touchdown speed
    with the circle of the speed threshold.
    """
    if fig is None:
        fig = Figure(figsize=(11.0, 4.8), layout="constrained")
    ax_p, ax_v = fig.subplots(1, 2)
    td = _touchdowns(records)
    landed = td[:, 4] > 0.5
    for mask, colour, label in ((landed, _OK, "landed"), (~landed, _BAD, "not landed")):
        if mask.any():
            ax_p.scatter(td[mask, 0], td[mask, 1], s=6, color=colour, alpha=0.6,
                         label=f"{label} ({int(mask.sum())})")
            ax_v.scatter(td[mask, 3], np.abs(td[mask, 2]), s=6, color=colour, alpha=0.6,
                         label=f"{label} ({int(mask.sum())})")
    pos = (summary or {}).get("touchdown_position") or {}
    ell = pos.get("ellipse_3sigma")
    if ell and pos.get("mean_m") is not None:
        ax_p.add_patch(Ellipse(tuple(pos["mean_m"]), 2 * ell["semi_major_m"],
                               2 * ell["semi_minor_m"], angle=math.degrees(ell["angle_rad"]),
                               fill=False, color="k", lw=1.2,
                               label=f"3σ ellipse ({ell['semi_major_m']:.3g} m × "
                                     f"{ell['semi_minor_m']:.3g} m)"))
    ax_p.plot([0.0], [0.0], "k+", ms=10, label="pad centre")
    ax_p.set_aspect("equal", adjustable="datalim")
    ax_p.locator_params(axis="both", nbins=6)
    ax_p.ticklabel_format(axis="both", style="sci", scilimits=(-2, 4), useMathText=True)
    ax_p.set_xlabel("x_R (m)")
    ax_p.set_ylabel("y_R (m)")
    ax_p.set_title("Touchdown position")
    ax_p.legend(fontsize="small")
    thr = threshold_speed_mps or (summary or {}).get("threshold_speed_mps")
    if thr:
        a = np.linspace(0.0, math.pi / 2, 100)
        ax_v.plot(thr * np.cos(a), thr * np.sin(a), "k--", lw=1, label=f"{thr:g} m/s")
    ax_v.set_xlabel("horizontal touchdown speed (m/s)")
    ax_v.set_ylabel("vertical touchdown speed (m/s)")
    ax_v.set_xlim(left=0.0)
    ax_v.set_ylim(bottom=0.0)
    ax_v.set_title("Touchdown velocity")
    ax_v.legend(fontsize="small")
    return fig


def plot_touchdown_speed_histogram(records: Sequence[Mapping], threshold_speed_mps: float = 3.5,
                                   ax=None, bins: int = 40):
    """Histogram of the total touchdown speed sqrt(v_z^2 + v_xy^2) with the threshold."""
    if ax is None:
        fig = Figure(figsize=(6.4, 4.4), layout="constrained")
        ax = fig.add_subplot()
    td = _touchdowns(records)
    speed = np.hypot(td[:, 2], td[:, 3])
    if speed.size:
        ax.hist(speed, bins=bins, color=_OK, alpha=0.8)
    above = float(np.mean(speed > threshold_speed_mps)) if speed.size else float("nan")
    ax.axvline(threshold_speed_mps, color="k", ls="--",
               label=f"{threshold_speed_mps:g} m/s: {100 * above:.1f} % above")
    ax.set_xlabel("touchdown speed (m/s)")
    ax.set_ylabel("runs")
    ax.set_title(f"Touchdown speed ({speed.size} runs)")
    ax.legend(fontsize="small")
    return ax.figure


def save_campaign_figures(records: Sequence[Mapping], summary: Mapping, out_dir,
                          formats: Sequence[str] = ("png", "svg"), dpi: int = 150) -> list[Path]:
    """Write the three campaign figures as ``out_dir/<name>.<fmt>``; return the paths."""
    out = Path(out_dir)
    thr = float(summary.get("threshold_speed_mps") or 3.5)
    figs = dict(zip(FIGURE_NAMES, (
        plot_landing_trajectories(records),
        plot_touchdown_dispersion(records, summary),
        plot_touchdown_speed_histogram(records, thr))))
    return [save_figure(fig, out / f"{name}.{fmt}", flag="--out", dpi=dpi)
            for name, fig in figs.items() for fmt in formats]
