"""Statistics figures: scatter with an n-sigma covariance ellipse, histograms."""

from __future__ import annotations

import re

import numpy as np
from matplotlib.patches import Ellipse
from matplotlib.ticker import MaxNLocator

from rlvstab.reporting.figures import (COLOURS, EmptyFigureError, new_figure, require_unit,
                                       styled)

__all__ = ["covariance_ellipse", "scatter_with_ellipse", "histogram"]


def covariance_ellipse(cov, n_sigma: float = 3.0):
    """Semi-axes and orientation of the n-sigma ellipse of a 2x2 covariance.

    The ellipse is the set ``d^T C^-1 d = n_sigma^2`` (Mahalanobis distance n_sigma).

    Returns
    -------
    (a, b, angle_rad)
        Semi-major, semi-minor axis and the angle of the major axis from +x.
    """
    c = np.asarray(cov, dtype=float)
    if c.shape != (2, 2) or not np.all(np.isfinite(c)):
        raise ValueError(f"covariance must be a finite 2x2 matrix, got {c.shape}")
    if not np.allclose(c, c.T, rtol=1e-9, atol=1e-15 * max(1.0, np.abs(c).max())):
        raise ValueError("covariance must be symmetric")
    w, v = np.linalg.eigh(c)
    if w[0] < -1e-12 * max(1.0, abs(w[1])):
        raise ValueError("covariance must be positive semi-definite")
    w = np.clip(w, 0.0, None)
    a, b = n_sigma * np.sqrt(w[1]), n_sigma * np.sqrt(w[0])
    angle = float(np.arctan2(v[1, 1], v[0, 1]))
    return float(a), float(b), angle


@styled
def scatter_with_ellipse(x, y, cov=None, n_sigma: float = 3.0, center=None,
                         xlabel: str = "Cross-range position (m)",
                         ylabel: str = "Down-range position (m)", label: str = "runs",
                         target=(0.0, 0.0), target_label: str | None = "pad centre",
                         ax=None, height_in: float = 3.6, equal: bool = True,
                         title: str | None = None):
    """Scatter of points with the n-sigma covariance ellipse around their mean.

    Parameters
    ----------
    x, y : array_like
        Coordinates; NaN/inf points are dropped.
    cov : (2, 2) array_like, optional
        Covariance of (x, y); default: the sample covariance (needs >= 3 points).
    n_sigma : float
        Ellipse size in standard deviations (Mahalanobis distance).
    center : (float, float), optional
        Ellipse centre; default: the sample mean.
    xlabel, ylabel : str
        Axis labels with units.
    label : str
        Legend label of the points.
    target : (float, float) or None
        A reference point drawn as a cross (e.g. the pad centre).
    target_label : str or None
        Its legend label.
    ax : Axes, optional
        Axes to draw into.
    height_in : float
        Height of a new figure, inches.
    equal : bool
        Equal axis scales (an ellipse should look like one).
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    require_unit(xlabel, "x label")
    require_unit(ylabel, "y label")
    x = np.asarray(x, float).ravel()
    y = np.asarray(y, float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"x and y lengths differ ({x.size} vs {y.size})")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size == 0:
        raise EmptyFigureError("scatter_with_ellipse: no finite points")
    if cov is None:
        if x.size < 3:
            raise ValueError(f"scatter_with_ellipse: {x.size} points are too few for a "
                             "sample covariance (need 3); pass cov")
        cov = np.cov(np.vstack([x, y]))
    if center is None:
        center = (float(x.mean()), float(y.mean()))
    a, b, ang = covariance_ellipse(cov, n_sigma)
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    ax.scatter(x, y, s=6, color=COLOURS[0], alpha=0.6, lw=0, label=f"{label} ({x.size})")
    m = re.search(r"\(([^()]*)\)\s*$", xlabel)
    unit = f" {m.group(1)}" if m and m.group(1) not in ("-", "") else ""
    ell = Ellipse(center, 2 * a, 2 * b, angle=np.degrees(ang), fill=False,
                  edgecolor=COLOURS[1], lw=1.4,
                  label=f"{n_sigma:g}σ ellipse,\nsemi-axes {a:.3g}{unit}, {b:.3g}{unit}")
    ax.add_patch(ell)
    ax.plot([center[0]], [center[1]], "+", color=COLOURS[1], ms=7, mew=1.2, label="mean")
    if target is not None:
        ax.plot([target[0]], [target[1]], "x", color="#000000", ms=7, mew=1.2,
                label=target_label)
    if equal:
        ax.set_aspect("equal", adjustable="box")
    # make sure the ellipse is inside the view
    r = max(a, 1e-12)
    xs = np.concatenate([x, [center[0] - r, center[0] + r]])
    ys = np.concatenate([y, [center[1] - r, center[1] + r]])
    pad = 0.08
    dx = (xs.max() - xs.min()) or 1.0
    dy = (ys.max() - ys.min()) or 1.0
    ax.set_xlim(xs.min() - pad * dx, xs.max() + pad * dx)
    ax.set_ylim(ys.min() - pad * dy, ys.max() + pad * dy)
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    return fig


@styled
def histogram(values, xlabel: str, ylabel: str = "Runs (-)", bins="auto",
              threshold: float | None = None, threshold_label: str | None = None,
              ax=None, height_in: float = 2.6, title: str | None = None,
              density: bool = False):
    """Histogram with an optional threshold line and the fraction of values above it.

    Parameters
    ----------
    values : array_like
        Samples; NaN/inf are dropped (their count is shown when any).
    xlabel, ylabel : str
        Axis labels with units.
    bins : int, sequence or str
        As :func:`numpy.histogram_bin_edges`.
    threshold : float, optional
        Vertical line; the legend gives the fraction of samples above it.
    threshold_label : str, optional
        Name of the threshold in the legend.
    ax : Axes, optional
        Axes to draw into.
    height_in : float
        Height of a new figure, inches.
    title : str, optional
        Axes title.
    density : bool
        Probability density instead of counts (then ylabel should say so).

    Returns
    -------
    matplotlib.figure.Figure
    """
    require_unit(xlabel, "x label")
    require_unit(ylabel, "y label")
    v = np.asarray(values, float).ravel()
    n_bad = int((~np.isfinite(v)).sum())
    v = v[np.isfinite(v)]
    if v.size == 0:
        raise EmptyFigureError("histogram: no finite values")
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    if np.ptp(v) == 0:
        if v[0] == 0:
            bins = np.array([v[0] - 0.5, v[0] + 0.5])
        elif v[0] > 0:
            bins = np.array([v[0] * 0.95, v[0] * 1.05])
        else:
            bins = np.array([v[0] * 1.05, v[0] * 0.95])
    edges = np.histogram_bin_edges(v, bins=bins)
    ax.hist(v, bins=edges, color=COLOURS[0], alpha=0.85, edgecolor="white", lw=0.4,
            density=density, label=f"{v.size} samples" + (f" ({n_bad} not finite, omitted)"
                                                          if n_bad else ""))
    if threshold is not None:
        frac = float((v > threshold).mean())
        name = threshold_label or f"threshold {threshold:g}"
        ax.axvline(threshold, color=COLOURS[1], lw=1.2, ls="--",
                   label=f"{name}: {100 * frac:.2g} % above")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)  # outside
    return fig
