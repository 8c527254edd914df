"""Stability figures: closed-loop poles in the s-plane coloured by flight time, and the
effectiveness / gain / margin histories of the paper's Fig. 8 (:func:`effectiveness_panel`,
:func:`gains_panel`, :func:`margins_panels`, :func:`stability_figure`)."""

from __future__ import annotations

import numpy as np

from rlvstab.reporting.figures import EmptyFigureError, new_figure, styled
from rlvstab.reporting.figures.family import parameter_colours

__all__ = ["signed_sqrt", "pole_map", "effectiveness_panel", "gains_panel", "margins_panels",
           "stability_figure"]


def signed_sqrt(mu):
    """``sqrt(|mu|) * sign(mu)``: the scale of Fig. 8a (keeps the sign of an effectiveness
    ``mu`` in s^-2 while showing it in rad/s, comparable with a natural frequency)."""
    mu = np.asarray(mu, float)
    return np.sqrt(np.abs(mu)) * np.sign(mu)


@styled
def pole_map(t_s, poles, ax=None, height_in: float = 3.0, title: str | None = None,
             cmap: str = "plasma", xlim=None, max_times: int = 150):
    """Closed-loop poles along the flight in the complex plane, coloured by time.

    Parameters
    ----------
    t_s : (n,) array_like
        Scheduled times, s.
    poles : (n, k) array_like of complex
        Closed-loop poles at each time (NaN for missing).
    ax : Axes, optional
        Axes to draw into.
    height_in : float
        Height of a new figure, inches.
    title : str, optional
        Axes title.
    cmap : str
        Colour map.
    xlim : (float, float), optional
        Real-axis range, 1/s.
    max_times : int
        At most this many (evenly spread) times are drawn.

    Returns
    -------
    matplotlib.figure.Figure
    """
    t = np.asarray(t_s, float).ravel()
    p = np.asarray(poles, complex)
    if p.ndim == 1:
        p = p[:, None]
    if p.shape[0] != t.size:
        raise ValueError(f"poles must have one row per time ({t.size}), got {p.shape}")
    if t.size > max_times:  # thin out: a few hundred markers show the loci as well
        keep = np.unique(np.linspace(0, t.size - 1, max_times).round().astype(int))
        t, p = t[keep], p[keep]
    tt = np.repeat(t[:, None], p.shape[1], axis=1).ravel()
    pr, pi = p.real.ravel(), p.imag.ravel()
    ok = np.isfinite(tt) & np.isfinite(pr) & np.isfinite(pi)
    if not ok.any():
        raise EmptyFigureError("pole_map: no finite pole")
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    norm, sm = parameter_colours(tt[ok], cmap)
    ax.axvspan(0, max(1.0, np.nanmax(pr[ok]) * 1.1 + 0.5), color="#b0002014", lw=0)
    ax.scatter(pr[ok], pi[ok], c=tt[ok], cmap=cmap, norm=norm, s=5, lw=0)
    ax.axvline(0, color="#b00020", lw=0.8)
    unstable = pr[ok] >= 0
    if unstable.any():
        ax.scatter(pr[ok][unstable], pi[ok][unstable], s=18, facecolors="none",
                   edgecolors="#b00020", lw=0.8, label=f"unstable ({int(unstable.sum())})")
        ax.legend(loc="upper left")
    if xlim:
        ax.set_xlim(*xlim)
    else:
        lo = np.nanmin(pr[ok])
        ax.set_xlim(lo * 1.05 - 0.5, max(0.5, np.nanmax(pr[ok]) * 1.1 + 0.5))
    ax.set_xlabel("Real part (1/s)")
    ax.set_ylabel("Imaginary part (rad/s)")
    cb = fig.colorbar(sm, ax=ax, pad=0.01, fraction=0.04)
    cb.set_label("Flight time t (s)")
    if title:
        ax.set_title(title)
    return fig


#: Fig. 8a series: (schedule column, legend label, colour index).
_MU_SERIES = (("mu_alpha", "μ_α", 0), ("mu_f", "μ_f", 1), ("mu_alpha_prime", "μ_α′", 7),
              ("mu_c", "μ_c", 2), ("mu_t", "μ_t", 3))


def _column(sched, name, n):
    if name not in sched:
        return None
    a = np.asarray(sched[name], float).ravel()
    if a.size != n:
        raise ValueError(f"schedule column {name!r}: {a.size} values for {n} times")
    return a


def _shade(ax, phases, flags, label=False):
    from rlvstab.reporting.figures.timehistory import shade_phases
    shade_phases(ax, phases, label=label,
                 flags=[(a, b, r) for a, b, r in (flags or ())])


@styled
def effectiveness_panel(t_s, sched, ax=None, phases=None, flags=None, height_in=2.6,
                        label_phases=True):
    """Fig. 8a: ``sqrt(|mu|) sgn(mu)`` of mu_alpha, mu_f, mu_alpha', mu_c, mu_t vs time.

    Parameters
    ----------
    t_s : array_like
        Times, s.
    sched : mapping
        Columns ``mu_alpha, mu_f, mu_alpha_prime, mu_c, mu_t`` (1/s^2; missing ones
        skipped).
    ax : Axes, optional
    phases : list of (name, t0, t1), optional
        Shaded (and named above the axes with ``label_phases``).
    flags : list of (t0, t1, reason), optional
        Red bands.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from rlvstab.reporting.figures import COLOURS
    t = np.asarray(t_s, float).ravel()
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    n = 0
    for name, lab, ci in _MU_SERIES:
        v = _column(sched, name, t.size)
        if v is None:
            continue
        y = signed_sqrt(v)
        ok = np.isfinite(y)
        if not ok.any():
            continue
        ax.plot(t, np.where(ok, y, np.nan), color=COLOURS[ci], label=lab,
                lw=1.5 if name == "mu_alpha_prime" else 1.0,
                ls="--" if name == "mu_alpha" else "-", zorder=3 if name == "mu_alpha_prime" else 2)
        n += 1
    if n == 0:
        raise EmptyFigureError("effectiveness_panel: no effectiveness column")
    ax.axhline(0.0, color="#6b7480", lw=0.6)
    ax.set_xlim(float(np.nanmin(t)), float(np.nanmax(t)))
    _shade(ax, phases, flags, label=label_phases)
    ax.set_ylabel("√|μ|·sgn μ (rad/s)")
    ax.legend(loc="upper left", ncol=5, fontsize=7.5)
    return fig


@styled
def gains_panel(t_s, sched, ax=None, phases=None, flags=None, height_in=2.0,
                label_phases=False):
    """Fig. 8b: scheduled gains k_p (left axis, 1/s^2) and k_d (right axis, 1/s) vs time."""
    from rlvstab.reporting.figures import COLOURS
    t = np.asarray(t_s, float).ravel()
    kp, kd = _column(sched, "kp", t.size), _column(sched, "kd", t.size)
    if kp is None or not np.isfinite(kp).any():
        raise EmptyFigureError("gains_panel: no finite k_p")
    if ax is None:
        fig = new_figure(height_in)
        ax = fig.subplots()
    else:
        fig = ax.figure
    ax.plot(t, kp, color=COLOURS[0], label="k_p")
    ax.set_ylabel("k_p (1/s²)", color=COLOURS[0])
    ax.set_xlim(float(np.nanmin(t)), float(np.nanmax(t)))
    _shade(ax, phases, flags, label=label_phases)
    handles, labels = ax.get_legend_handles_labels()
    if kd is not None and np.isfinite(kd).any():
        ar = ax.twinx()
        ar.grid(False)
        ar.plot(t, kd, color=COLOURS[1], ls="--", label="k_d")
        lo, hi = float(np.nanmin(kd)), float(np.nanmax(kd))
        pad = max(0.5, 0.1 * (hi - lo))
        ar.set_ylim(min(0.0, lo - pad), hi + pad)
        ar.set_ylabel("k_d (1/s)", color=COLOURS[1])
        h2, l2 = ar.get_legend_handles_labels()
        handles, labels = handles + h2, labels + l2
    ax.legend(handles, labels, loc="upper left", fontsize=7.5)
    return fig


@styled
def margins_panels(t_s, sched, axes=None, phases=None, flags=None, thresholds=None,
                   height_in=3.2, gm_cap_db: float = 60.0):
    """|Gain margin| (dB) and phase margin (deg) vs time, thresholds dashed, flags shaded.

    The magnitude of the gain margin is drawn (as the flags of
    :func:`rlvstab.analysis.linear.linear_analysis` use it): with an open-loop unstable
    plant (mu_alpha' > 0) the margin is a gain *reduction* (negative dB).  Values are capped
    at ``gm_cap_db``; infinite margins (no phase crossover) are a marker row at the top.
    """
    from rlvstab.reporting.figures import COLOURS
    t = np.asarray(t_s, float).ravel()
    gm, pm = _column(sched, "gain_margin_db", t.size), _column(sched, "phase_margin_deg", t.size)
    if gm is None and pm is None:
        raise EmptyFigureError("margins_panels: no margin column")
    thr = dict(thresholds or {})
    if axes is None:
        fig = new_figure(height_in)
        axes = fig.subplots(2, 1, sharex=True)
    else:
        fig = axes[0].figure
    a1, a2 = axes
    g0 = thr.get("gain_margin_db", 6.0)
    if gm is not None:
        agm = np.abs(gm)
        fin = np.isfinite(agm)
        top = min(float(np.nanmax(agm[fin])) * 1.1, gm_cap_db) if fin.any() else 20.0
        top = max(top, 3.0 * g0)
        a1.plot(t, np.where(fin, np.minimum(agm, top), np.nan), color=COLOURS[0],
                label="|GM| (reduction margin where μ_α′ > 0)")
        inf = ~fin & ~np.isnan(agm)
        if inf.any():
            a1.plot(t[inf], np.full(inf.sum(), top * 0.97), "|", color=COLOURS[0], ms=4,
                    alpha=0.5, label="∞ (no crossover)")
        a1.set_ylim(0.0, top)
    g0 = thr.get("gain_margin_db", 6.0)
    a1.axhline(g0, color="#b00020", ls="--", lw=0.8, label=f"limit {g0:g} dB")
    a1.set_ylabel("|Gain margin| (dB)")
    if flags:
        a1.plot([], [], lw=6, color="#b00020", alpha=0.16, label="flagged")
    a1.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), fontsize=7.5, ncol=4,
              borderaxespad=0.1)
    if pm is not None:
        a2.plot(t, np.where(np.isfinite(pm), pm, np.nan), color=COLOURS[2],
                label="phase margin")
    p0 = thr.get("phase_margin_deg", 30.0)
    a2.axhline(p0, color="#b00020", ls="--", lw=0.8, label=f"limit {p0:g}°")
    a2.set_ylabel("Phase margin (deg)")
    a2.set_xlabel("Time t (s)")
    a2.legend(loc="lower right", fontsize=7.5, ncol=2)
    for a in (a1, a2):
        a.set_xlim(float(np.nanmin(t)), float(np.nanmax(t)))
        _shade(a, phases, flags)
    return fig


@styled
def stability_figure(gains, height_in: float = 7.6, title: str | None = None):
    """Fig. 8a (effectiveness), Fig. 8b (gains) and the margins in four stacked panels.

    Parameters
    ----------
    gains : GainsAnalysis
        :func:`rlvstab.analysis.gain_study.analyse` result (its ``schedule_columns()``,
        ``phases``, ``flags``, the thresholds of its ``linear`` analysis and the design).
    height_in : float
        Figure height, inches.
    title : str, optional
        Figure title (default: the design).

    Returns
    -------
    matplotlib.figure.Figure
    """
    sched = gains.schedule_columns()
    t = np.asarray(sched["t_s"], float)
    if not t.size:
        raise EmptyFigureError("stability_figure: no scheduled time")
    phases = [(str(p[0]), float(p[1]), float(p[2])) for p in gains.phases]
    flags = [(float(a), float(b), str(r)) for a, b, r in gains.flags]
    lin = gains.linear
    fig = new_figure(height_in)
    axes = fig.subplots(4, 1, sharex=True, height_ratios=[1.4, 1.0, 0.9, 0.9])
    effectiveness_panel(t, sched, ax=axes[0], phases=phases, flags=flags)
    gains_panel(t, sched, ax=axes[1], phases=phases, flags=flags)
    margins_panels(t, sched, axes=axes[2:], phases=phases, flags=flags,
                   thresholds={"gain_margin_db": lin.gm_min_db,
                               "phase_margin_deg": lin.pm_min_deg})
    axes[0].set_title("(a) effectiveness, Fig. 8a", loc="left", fontsize=8.5, pad=12)
    axes[1].set_title("(b) PD gains, Fig. 8b", loc="left", fontsize=8.5)
    if title is None:
        wn, z = gains.schedule.wn, gains.schedule.zeta
        title = f"Attitude control design ω_n = {wn:g} rad/s, ζ = {z:g}" if wn else None
    if title:
        fig.suptitle(title)
    return fig
