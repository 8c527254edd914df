"""Families of curves over a parameter, coloured by it (e.g. Q-alpha vs time per wind)."""

from __future__ import annotations

import numpy as np
from matplotlib import cm, colors

from rlvstab.reporting.figures import (EmptyFigureError, new_figure, require_unit, styled)
from rlvstab.reporting.figures.timehistory import shade_phases

__all__ = ["parameter_colours", "family_curves"]


def parameter_colours(values, cmap: str = "viridis"):
    """(Normalize, ScalarMappable) mapping parameter values to colours."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
    if hi <= lo:
        lo, hi = lo - 0.5, hi + 0.5
    norm = colors.Normalize(lo, hi)
    return norm, cm.ScalarMappable(norm=norm, cmap=cmap)


@styled
def family_curves(x, family_values, y, xlabel: str, ylabel: str, colorbar_label: str,
                  highlight=None, highlight_label: str | None = None, phases=None,
                  ax=None, height_in: float = 3.0, cmap: str = "viridis",
                  title: str | None = None, yscale: str = "linear"):
    """Curves ``y[k](x)`` for each parameter value ``family_values[k]``, with a colour bar.

    Parameters
    ----------
    x : (n,) array_like
        Common abscissa (e.g. time, s).
    family_values : (m,) array_like
        Parameter of each curve (e.g. wind speed, m/s).
    y : (m, n) array_like
        Curves; NaN points are gaps; all-NaN curves are skipped.
    xlabel, ylabel, colorbar_label : str
        Labels with units.
    highlight : float, optional
        Parameter value drawn in black on top (e.g. 0 m/s, the nominal).
    highlight_label : str, optional
        Legend label of the highlighted curve.
    phases : list of (name, t0, t1), optional
        Shaded when x is time.
    ax : Axes, optional
        Axes to draw into.
    height_in : float
        Height of a new figure, inches.
    cmap : str
        Colour map name.
    title : str, optional
        Axes title.
    yscale : str
        'linear' or 'log'.

    Returns
    -------
    matplotlib.figure.Figure
    """
    require_unit(xlabel, "x label")
    require_unit(ylabel, "y label")
    require_unit(colorbar_label, "colour-bar label")
    x = np.asarray(x, float).ravel()
    fv = np.asarray(family_values, float).ravel()
    yy = np.atleast_2d(np.asarray(y, float))
    if yy.shape != (fv.size, x.size):
        raise ValueError(f"y must have shape ({fv.size}, {x.size}) (parameters x abscissa), "
                         f"got {yy.shape}")
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    norm, sm = parameter_colours(fv, cmap)
    n = 0
    hi_line = None
    for k in np.argsort(fv):
        ok = np.isfinite(x) & np.isfinite(yy[k])
        if yscale == "log":
            ok &= yy[k] > 0
        if not ok.any():
            continue
        yk = np.where(ok, yy[k], np.nan)
        if highlight is not None and np.isclose(fv[k], highlight):
            hi_line = (x, yk)
            continue
        ax.plot(x, yk, color=sm.to_rgba(fv[k]), lw=1.0)
        n += 1
    if hi_line is not None:
        ax.plot(*hi_line, color="#000000", lw=1.5, label=highlight_label, zorder=4)
        n += 1
    if n == 0:
        raise EmptyFigureError("family_curves: no finite data in any curve")
    if yscale == "log":
        ax.set_yscale("log")
    ax.set_xlim(np.nanmin(x[np.isfinite(x)]), np.nanmax(x[np.isfinite(x)]))
    if phases:
        shade_phases(ax, phases, label=True)
    cb = fig.colorbar(sm, ax=ax, pad=0.01, fraction=0.04)
    cb.set_label(colorbar_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if hi_line is not None and highlight_label:  # under the axes: never over a curve
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
    return fig
