"""Curves in any plane (velocity vs altitude, Q vs Mach, landing trajectories)."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from rlvstab.reporting.figures import (COLOURS, EmptyFigureError, line_kwargs,
                                       new_figure, require_unit, styled)

__all__ = ["xy_curves", "xy_panels"]


def _draw(ax, series, logy, logx, colour_start=0):
    n = 0
    for k, item in enumerate(series):
        x, y = item[0], item[1]
        label = item[2] if len(item) > 2 else None
        style = item[3] if len(item) > 3 else None
        x = np.asarray(x, float).ravel()
        y = np.asarray(y, float).ravel()
        if x.shape != y.shape:
            raise ValueError(f"series {label!r}: x and y lengths differ ({x.size} vs {y.size})")
        ok = np.isfinite(x) & np.isfinite(y)
        if logy:
            ok &= y > 0
        if logx:
            ok &= x > 0
        if not ok.any():
            continue
        kw = line_kwargs(style)
        kw.setdefault("color", COLOURS[(colour_start + k) % len(COLOURS)])
        ax.plot(np.where(ok, x, np.nan), np.where(ok, y, np.nan), label=label, **kw)
        n += 1
    return n


def _panel(ax, p: dict, where: str):
    xlabel = require_unit(p.get("xlabel"), f"{where} x label")
    ylabel = require_unit(p.get("ylabel"), f"{where} y label")
    logy = p.get("yscale") == "log"
    logx = p.get("xscale") == "log"
    n = _draw(ax, p.get("series", ()), logy, logx)
    n_right = 0
    right = p.get("right")
    if right:
        ar = ax.twinx()
        ar.grid(False)
        n_right = _draw(ar, right.get("series", ()), right.get("yscale") == "log", logx,
                        colour_start=len(p.get("series", ())))
        ar.set_ylabel(require_unit(right.get("ylabel"), f"{where} right y label"))
        if right.get("yscale") == "log":
            ar.set_yscale("log")
    if n + n_right == 0:
        raise EmptyFigureError(f"{where} ({ylabel} vs {xlabel}): no finite data")
    if logy:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    for xv, lab in p.get("vlines", ()):
        ax.axvline(xv, color="#6b7480", lw=0.8, ls="--", label=lab)
    for yv, lab in p.get("hlines", ()):
        ax.axhline(yv, color="#6b7480", lw=0.8, ls="--", label=lab)
    for (mx, my, lab) in p.get("markers", ()):
        if np.isfinite(mx) and np.isfinite(my):
            ax.plot([mx], [my], "o", color="#000000", ms=4, zorder=5)
            if lab:
                ax.annotate(str(lab), (mx, my), xytext=(4, 4), textcoords="offset points",
                            fontsize=8)
    if p.get("equal"):
        ax.set_aspect("equal", adjustable="datalim")
    if p.get("xlim"):
        ax.set_xlim(*p["xlim"])
    if p.get("ylim"):
        ax.set_ylim(*p["ylim"])
    if not logx:
        ax.xaxis.set_major_locator(MaxNLocator(6))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if p.get("title"):
        ax.set_title(p["title"])
    handles, labels = ax.get_legend_handles_labels()
    if right:
        h2, l2 = ar.get_legend_handles_labels()
        handles, labels = handles + h2, labels + l2
    for lab, kw in p.get("legend_proxies", ()):
        handles.append(Line2D([], [], **kw))
        labels.append(lab)
    want = p.get("legend", any(lab and not lab.startswith("_") for lab in labels))
    if want and handles:
        loc = p.get("legend_loc", "below")
        if loc == "below":  # under the axes: a legend never hides a curve
            ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.2),
                      ncols=2, frameon=False, handlelength=2.2)
        else:
            ax.legend(handles, labels, loc=loc)


@styled
def xy_curves(series, xlabel: str, ylabel: str, ax=None, height_in: float = 3.0, **options):
    """Curves ``y(x)`` in one axes.

    Parameters
    ----------
    series : list of (x, y, label, style)
        As in :func:`~rlvstab.reporting.figures.timehistory.time_history_panels`.
    xlabel, ylabel : str
        Axis labels with units.
    ax : Axes, optional
        Axes to draw into; a new figure otherwise.
    height_in : float
        Height of a new figure, inches.
    **options
        ``xscale``, ``yscale`` ('log'), ``xlim``, ``ylim``, ``vlines``/``hlines`` =
        [(value, label)], ``markers`` = [(x, y, label)], ``equal`` (bool), ``title``,
        ``right`` = {``ylabel``, ``series``}, ``legend``, ``legend_loc`` (default
        ``'below'``: under the axes; or a matplotlib location), ``legend_proxies`` =
        [(label, Line2D properties)] (legend entries drawn by no series, e.g. the line
        style of a phase).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    EmptyFigureError
        No finite point in any series.
    """
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    _panel(ax, dict(options, series=series, xlabel=xlabel, ylabel=ylabel), "xy_curves")
    return fig


@styled
def xy_panels(panels: Sequence[dict], ncols: int = 2, height_in: float = 2.8, ax=None,
              title: str | None = None):
    """Several independent xy panels side by side (rows filled left to right).

    Parameters
    ----------
    panels : sequence of dict
        Each: ``series``, ``xlabel``, ``ylabel`` and the options of :func:`xy_curves`.
    ncols : int
        Panels per row.
    height_in : float
        Height of one row, inches.
    ax : sequence of Axes, optional
        One per panel.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    panels = list(panels or ())
    if not panels:
        raise EmptyFigureError("xy_panels: no panels")
    if ax is None:
        ncols = max(1, min(ncols, len(panels)))
        nrows = -(-len(panels) // ncols)
        fig = new_figure(height_in * nrows)
        axes = list(fig.subplots(nrows, ncols, squeeze=False).ravel())
        for extra in axes[len(panels):]:
            extra.remove()
    else:
        axes = list(np.atleast_1d(ax))
        fig = axes[0].figure
    for i, (a, p) in enumerate(zip(axes, panels)):
        _panel(a, p, f"panel {i + 1}")
    if title:
        fig.suptitle(title)
    return fig
