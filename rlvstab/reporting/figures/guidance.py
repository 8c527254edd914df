"""Recovery guidance laws compared (issue 12): altitude against airspeed, thrust and
alpha_eff against time, one line per law, for one mission.

Takes ``{law: histories}`` with the histories of
:func:`rlvstab.validation.guidance_comparison.recovery_histories` (SI; alpha_eff in
degrees) and returns a Figure; matplotlib object API only (no pyplot), house style of
:mod:`rlvstab.reporting.figures`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from rlvstab.reporting.figures import (COLOURS, EmptyFigureError, TEXT_WIDTH_IN, masked_xy,
                                       new_figure, styled)

__all__ = ["guidance_figure", "guidance_caption", "save_guidance_figures"]

#: Line style of each law (the paper's law dashed).
_STYLES = {"ctv": "--", "ctv-drag": "-.", "convex": "-"}


def _line(ax, x, y, law, k):
    xs, ys, _ = masked_xy(x, y)
    ax.plot(xs, ys, color=COLOURS[k % len(COLOURS)], linestyle=_STYLES.get(law, "-"),
            label=law)


@styled
def guidance_figure(histories: Mapping[str, Mapping], mission: str):
    """Three panels: altitude against airspeed (from separation), thrust and alpha_eff
    against time (180 deg: base first) from 10 s before the first re-ignition to the end
    of each law's flight.

    Raises
    ------
    EmptyFigureError
        No law has a finite sample.
    """
    if not histories or not any(np.isfinite(np.asarray(h["altitude_m"], float)).any()
                                for h in histories.values()):
        raise EmptyFigureError(f"no recovery history to draw for {mission}")
    fig = new_figure(2.6, TEXT_WIDTH_IN)
    ax_h, ax_t, ax_a = fig.subplots(1, 3)
    for k, (law, h) in enumerate(histories.items()):
        t = np.asarray(h["t_s"], float)
        _line(ax_h, h["speed_mps"], np.asarray(h["altitude_m"], float) / 1e3, law, k)
        _line(ax_t, t, np.asarray(h["thrust_n"], float) / 1e3, law, k)
        _line(ax_a, t, h["alpha_eff_deg"], law, k)
    starts = [h.get("reignition_s") for h in histories.values()]
    starts = [float(t) for t in starts if t is not None and np.isfinite(t)]
    if starts:  # the laws differ from re-ignition on; before it: the same flip-over
        for ax in (ax_t, ax_a):
            ax.set_xlim(left=min(starts) - 10.0)
    ax_h.set_xlabel("Airspeed (m/s)")
    ax_h.set_ylabel("Altitude (km)")
    ax_t.set_xlabel("Time t (s)")
    ax_t.set_ylabel("Thrust (kN)")
    ax_a.set_xlabel("Time t (s)")
    ax_a.set_ylabel("alpha_eff (deg)")
    ax_a.axhline(160.0, color="#6b7480", lw=0.7, ls=":")
    ax_a.set_ylim(0.0, 185.0)
    ax_h.set_title(f"{mission.upper()}: altitude-airspeed")
    ax_t.set_title("thrust")
    ax_a.set_title("alpha_eff (180: base first)")
    ax_h.legend(loc="upper left")
    return fig


def guidance_caption(mission: str) -> str:
    """Caption of :func:`guidance_figure`."""
    return (f"{mission.upper()}, perfect attitude, no wind: altitude against airspeed, "
            "thrust and effective angle of attack against time through the recovery, for the "
            "paper's CTV (Eqs. 47-49, dashed), the drag-aware CTV (dash-dot) and the convex "
            "law (solid).  Dotted: alpha_eff = 160 deg, 20 deg off base first (issue 12's "
            "bound while Q > 2 kPa).")


def save_guidance_figures(histories: Mapping[str, Mapping], folder) -> list:
    """Write ``guidance-<mission>.png`` of each mission of ``{mission: {law: histories}}``
    into ``folder`` (created); returns the paths written."""
    from pathlib import Path

    from rlvstab.reporting.figures import save_figure
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [save_figure(guidance_figure(h, m), folder / f"guidance-{m}.png", flag="--out")
            for m, h in histories.items()]
