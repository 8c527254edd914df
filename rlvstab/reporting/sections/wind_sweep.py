"""Q-alpha wind sweep section (paper Fig. 14): Q·alpha histories per normal wind and their
launch and recovery peaks (computed by :func:`rlvstab.analysis.trim.q_alpha_wind_sweep`)."""

from __future__ import annotations

import math

import numpy as np

from rlvstab.reporting.model import Section
from rlvstab.reporting.sections.common import DEG, add_figure, start

__all__ = ["wind_sweep_section"]

#: Pa·rad -> kPa·deg
_KPA_DEG = 1e-3 * DEG


def _peak(value_pa_rad, t_s):
    v = float(value_pa_rad)
    return (None, None) if not math.isfinite(v) else (v * _KPA_DEG, float(t_s))


def wind_sweep_section(wind_sweep) -> Section | None:
    """Q-alpha wind sweep (Fig. 14): Q·alpha histories per wind and the peaks.

    Parameters
    ----------
    wind_sweep : WindSweep or Failure or None
        ``sweep`` (a QAlphaSweep: histories, peaks before / after ``split_time_s``) and
        the ``phases`` of the trajectory.
    """
    from rlvstab.reporting.figures.family import family_curves
    sec = start("wind_sweep", "Q-alpha wind sweep", wind_sweep)
    if sec is None or sec.status == "failed":
        return sec
    sw = wind_sweep.sweep
    w = np.asarray(sw.wind_mps, float).ravel()
    qa = np.atleast_2d(np.asarray(sw.q_alpha_pa_rad, float)) * _KPA_DEG
    sec.paragraph("Q·α along the closed-loop DRL for normal wind speeds v_w applied through "
                  "the angle-of-attack perturbation of Eq. (57) around the no-wind trajectory "
                  "(α reduced to the first quadrant).")
    add_figure(sec, f"Q·α against time for v_w from {w.min():g} to {w.max():g} m/s (colour); "
               "black: no wind (cf. paper Fig. 14).",
               lambda: family_curves(np.asarray(sw.t_s, float), w, qa, "Time t (s)",
                                     "Q·α (kPa·deg)", "Wind speed v_w (m/s)", highlight=0.0,
                                     highlight_label="v_w = 0 m/s",
                                     phases=list(wind_sweep.phases)),
               key="wind-qalpha")
    rows = [[float(w[k]), *_peak(sw.launch_peak_pa_rad[k], sw.launch_peak_t_s[k]),
             *_peak(sw.recovery_peak_pa_rad[k], sw.recovery_peak_t_s[k])]
            for k in np.argsort(w)]
    sec.table("Q·α peaks per wind speed (the peaks leave out manoeuvres and actuator "
              "saturation, as the design point of the trim analysis does).",
              ["v_w (m/s)", "Launch peak (kPa·deg)", "at t (s)", "Recovery peak (kPa·deg)",
               "at t (s)"], rows, key="wind-peaks")
    return sec
