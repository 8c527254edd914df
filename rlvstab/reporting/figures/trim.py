"""Trim curves of Eq. (56): loci of (fin, TVC) deflections balancing the pitch moment,
one colour per wind speed, with the key points of Fig. 15b marked (:func:`trim_curves`, and
:func:`trim_figure` for side-by-side panels like Figs. 15b/16a/16b), and the Q-alpha wind
sweep of Fig. 14 (:func:`q_alpha_sweep_figure`)."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Rectangle

from rlvstab.reporting.figures import EmptyFigureError, new_figure, styled
from rlvstab.reporting.figures.family import parameter_colours

__all__ = ["trim_curves", "trim_figure", "q_alpha_sweep_figure"]


@styled
def trim_curves(curves, key_points=None, fin_max_deg: float | None = None,
                tvc_max_deg: float | None = None, ax=None, title: str | None = None,
                height_in: float = 3.4, colorbar: bool = True, cmap: str = "viridis",
                xlim=None, ylim=None):
    """Draw trim curves (Figs. 15-16).

    Parameters
    ----------
    curves : list of dict
        ``{"wind_mps": float, "fin_deg": [...], "tvc_deg": [...]}`` (the ``curves`` of the
        ``rlvstab trim --json`` output); NaN (or None) separates the pieces where the locus
        leaves the box, so no line is drawn along a saturated edge; a piece of one point is
        a marker; a wind whose arrays have no finite point is "not trimmable" and is listed
        in the legend as such.
    key_points : list of (label, fin_deg, tvc_deg), optional
        Points marked and numbered (e.g. ``("1", 22.0, 0.0)``); non-finite ones skipped.
    fin_max_deg, tvc_max_deg : float, optional
        Authority box drawn dashed at +-fin_max x +-tvc_max (the vehicle file's limits).
    ax : Axes, optional
        Axes to draw into (then ``colorbar`` is drawn beside it).
    title : str, optional
        Axes title, e.g. "t = 335 s".
    height_in : float
        Height of a new figure, inches.
    colorbar : bool
        Draw the wind colour bar.
    cmap : str
        Colour map.
    xlim, ylim : (float, float), optional
        Axis ranges (degrees); default: the data with a margin, at least the authority box.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    EmptyFigureError
        No curve with a finite point.
    """
    curves = list(curves or ())
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    winds = [float(c["wind_mps"]) for c in curves]
    norm, sm = parameter_colours(winds, cmap)
    n = 0
    not_trimmable = []
    for c in sorted(curves, key=lambda c: float(c["wind_mps"])):
        f = np.asarray(c["fin_deg"], float).ravel()
        tv = np.asarray(c["tvc_deg"], float).ravel()
        if f.shape != tv.shape:
            raise ValueError(f"wind {c['wind_mps']}: fin_deg and tvc_deg lengths differ")
        ok = np.isfinite(f) & np.isfinite(tv)
        if not ok.any():
            not_trimmable.append(float(c["wind_mps"]))
            continue
        colour = sm.to_rgba(float(c["wind_mps"]))
        ax.plot(np.where(ok, f, np.nan), np.where(ok, tv, np.nan), color=colour, lw=1.2)
        # a piece of one point (e.g. the fin-only trim with the engine off) as a marker
        prev = np.concatenate([[False], ok[:-1]])
        nxt = np.concatenate([ok[1:], [False]])
        alone = ok & ~prev & ~nxt
        if alone.any():
            ax.plot(f[alone], tv[alone], "o", ms=3.5, color=colour, ls="none")
        n += 1
    if n == 0:
        raise EmptyFigureError("trim_curves: no trim solution for any wind")
    if fin_max_deg is not None and tvc_max_deg is not None:
        ax.add_patch(Rectangle((-fin_max_deg, -tvc_max_deg), 2 * fin_max_deg, 2 * tvc_max_deg,
                               fill=False, ls="--", lw=0.9, edgecolor="#6b7480",
                               label=f"limits ±{fin_max_deg:g}° fin, ±{tvc_max_deg:g}° TVC"))
    for lab, fx, ty in key_points or ():
        if np.isfinite(fx) and np.isfinite(ty):
            ax.plot([fx], [ty], "o", ms=5, mfc="white", mec="#000000", mew=1.1, zorder=5)
            ax.annotate(f"({lab})", (fx, ty), xytext=(5, 4), textcoords="offset points",
                        fontsize=8, zorder=6)
    ax.axhline(0, color="#9aa1a9", lw=0.6)
    ax.axvline(0, color="#9aa1a9", lw=0.6)
    if xlim:
        ax.set_xlim(*xlim)
    if ylim:
        ax.set_ylim(*ylim)
    ax.set_xlabel("Fin deflection β_fin,y (deg)")
    ax.set_ylabel("TVC deflection β_TVC,y (deg)")
    if title:
        ax.set_title(title)
    handles, labels = ax.get_legend_handles_labels()
    if not_trimmable:
        from matplotlib.lines import Line2D
        handles.append(Line2D([], [], ls="none"))
        labels.append("not trimmable: " + ", ".join(f"{w:g}" for w in not_trimmable) + " m/s")
    if handles:
        ax.legend(handles, labels, loc="lower left", fontsize=8)
    if colorbar:
        cb = fig.colorbar(sm, ax=ax, pad=0.01, fraction=0.05)
        cb.set_label("Wind speed v_w (m/s)")
    return fig


def _no_solution_panel(ax, case):
    fr = float(case["fin_range_deg"])
    tr = float(case["tvc_range_deg"])
    fm, tm = case.get("fin_max_deg"), case.get("tvc_max_deg")
    if fm is not None and tm is not None:
        ax.add_patch(Rectangle((-fm, -tm), 2 * fm, 2 * tm, fill=False, ls="--", lw=0.9,
                               edgecolor="#6b7480"))
    ax.set_xlim(-fr * 1.05, fr * 1.05)
    ax.set_ylim(-tr * 1.1, tr * 1.1)
    ax.text(0.5, 0.5, f"no trim solution within ±{fr:g}° fin, ±{tr:g}° TVC\nfor any wind "
            "of the grid", transform=ax.transAxes, ha="center", va="center", fontsize=8.5,
            color="#b00020")
    ax.set_xlabel("Fin deflection β_fin,y (deg)")
    ax.set_ylabel("TVC deflection β_TVC,y (deg)")


#: Label offsets (points) of the key points, so that nearby points stay readable.
_MARK_OFFSETS = {"1": (-14, -12), "2": (6, 4), "3": (6, -12), "4": (-16, 5), "5": (6, 5)}


def _inward(offset, value, lo, hi):
    """Flip a label offset (points) towards the inside of ``[lo, hi]`` near its ends, so
    that labels at the authority corners stay inside the axes."""
    if hi > lo and value > lo + 0.8 * (hi - lo) and offset > 0:
        return -offset - 14
    if hi > lo and value < lo + 0.2 * (hi - lo) and offset < 0:
        return -offset
    return offset


def _draw_marks(ax, marks):
    """Mark key points ``(label, fin_deg, tvc_deg)``; a label ``"k: text"`` is drawn as
    ``(k)`` and its text listed in a box in the panel corner; labels near the axes' edges
    are turned inwards (never clipped)."""
    lines = []
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    for lab, fx, ty in marks or ():
        if not (np.isfinite(fx) and np.isfinite(ty)):
            continue
        key, _, extra = str(lab).partition(":")
        key = key.strip()
        dx, dy = _MARK_OFFSETS.get(key, (5, 4))
        dx, dy = _inward(dx, fx, x0, x1), _inward(dy, ty, y0, y1)
        ax.plot([fx], [ty], "o", ms=5, mfc="white", mec="#000000", mew=1.1, zorder=5)
        ax.annotate(f"({key})", (fx, ty), xytext=(dx, dy), textcoords="offset points",
                    fontsize=8, zorder=6, annotation_clip=False)
        if extra.strip():
            lines.append(f"({key}) {extra.strip()}")
    if lines:
        ax.text(0.99, 0.03, "max wind: " + ", ".join(lines), transform=ax.transAxes,
                ha="right", va="bottom", fontsize=7.5,
                bbox={"facecolor": "white", "edgecolor": "#c0c4ca", "alpha": 0.9,
                      "boxstyle": "round,pad=0.25"}, zorder=7)


@styled
def trim_figure(cases, cmap: str = "viridis", panel_height_in: float = 2.5,
                title: str | None = None):
    """Trim-curve panels stacked (Fig. 15b nominal, Figs. 16a/16b corner cases).

    Parameters
    ----------
    cases : list of dict
        ``{"title", "curves" (the JSON curves), "marks": [(label, fin_deg, tvc_deg)],
        "fin_max_deg", "tvc_max_deg" (authority box), "fin_range_deg", "tvc_range_deg"
        (axis ranges)}``; a label ``"3: 16.0 m/s"`` is marked ``(3)`` with its text in a
        box; a case without any trim solution gets a panel saying so.
    cmap : str
        Colour map of the wind speed (one shared colour bar).
    panel_height_in : float
        Height of one panel, inches.
    title : str, optional
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    cases = list(cases or ())
    if not cases:
        raise EmptyFigureError("trim_figure: no case")
    n = len(cases)
    fig = new_figure(panel_height_in * n + 0.4)
    axes = np.atleast_1d(fig.subplots(n, 1, squeeze=False, sharex=True).ravel())
    winds = [float(c["wind_mps"]) for case in cases for c in case.get("curves") or ()]
    norm, sm = parameter_colours(winds or [0.0], cmap)
    for k, (ax, case) in enumerate(zip(axes, cases)):
        fr = float(case["fin_range_deg"])
        tr = float(case["tvc_range_deg"])
        try:
            trim_curves(case.get("curves") or [], None, case.get("fin_max_deg"),
                        case.get("tvc_max_deg"), ax=ax, title=None, colorbar=False,
                        cmap=cmap, xlim=(-fr * 1.03, fr * 1.03), ylim=(-tr * 1.12, tr * 1.12))
            _draw_marks(ax, case.get("marks"))
            leg = ax.get_legend()
            if leg is not None:
                leg.remove()
            if k == 0:
                ax.legend(loc="lower left", fontsize=7.5)
        except EmptyFigureError:
            ax.cla()
            _no_solution_panel(ax, case)
        if k < n - 1:
            ax.set_xlabel("")
        ax.set_title(case.get("title", ""), fontsize=8.5, loc="left")
    cb = fig.colorbar(sm, ax=list(axes), pad=0.01, fraction=0.035, aspect=30)
    cb.set_label("Wind speed v_w (m/s)")
    if title:
        fig.suptitle(title)
    return fig


@styled
def q_alpha_sweep_figure(sweep, phases=None, mark_t_s: float | None = None,
                         height_in: float = 3.0, cmap: str = "viridis",
                         title: str | None = None):
    """Fig. 14: Q-alpha along the trajectory for each normal wind, with the launch and
    recovery peaks marked.

    Parameters
    ----------
    sweep : QAlphaSweep
        :func:`rlvstab.analysis.trim.q_alpha_wind_sweep` result (histories and peaks).
    phases : list of (name, t0, t1), optional
        Shaded.
    mark_t_s : float, optional
        A time drawn as a dotted line (e.g. the trim time).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from rlvstab.reporting.figures import COLOURS
    from rlvstab.reporting.figures.family import family_curves
    t = np.asarray(sweep.t_s, float)
    w = np.asarray(sweep.wind_mps, float)
    # kPa deg: Q [Pa] * alpha [rad] * 180/pi / 1000
    qa = np.asarray(sweep.q_alpha_pa_rad, float) * (180.0 / np.pi) / 1e3
    highlight = 0.0 if np.any(np.isclose(w, 0.0)) else None
    fig = family_curves(t, w, qa, "Time t (s)", "Q·α_eff (kPa·deg)", "Wind speed v_w (m/s)",
                        highlight=highlight, highlight_label="no wind", phases=phases,
                        height_in=height_in, cmap=cmap, title=title)
    ax = fig.axes[0]
    for peak, at, lab, mk in ((sweep.launch_peak_pa_rad, sweep.launch_peak_t_s, "launch peaks",
                               "v"),
                              (sweep.recovery_peak_pa_rad, sweep.recovery_peak_t_s,
                               "recovery peaks", "^")):
        pv = np.asarray(peak, float) * (180.0 / np.pi) / 1e3
        pt = np.asarray(at, float)
        ok = np.isfinite(pv) & np.isfinite(pt)
        if ok.any():
            ax.plot(pt[ok], pv[ok], mk, ms=4, mfc="none", mec=COLOURS[1], label=lab,
                    zorder=5)
    if mark_t_s is not None and np.isfinite(mark_t_s):
        ax.axvline(mark_t_s, color="#b00020", ls=":", lw=0.9, label=f"t = {mark_t_s:.1f} s")
    ax.legend(loc="upper left", fontsize=7.5)
    return fig
