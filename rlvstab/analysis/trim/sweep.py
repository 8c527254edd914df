"""Q alpha along a trajectory under constant normal winds, Fig. 14 (Eq. 57)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rlvstab.analysis.trim.balance import perturbed_alpha
from rlvstab.analysis.trim.conditions import DEG
from rlvstab.analysis.trim.curves import _check_grid
from rlvstab.vehicle.angles import alpha_eff_from_angles

__all__ = ["QAlphaSweep", "q_alpha_wind_sweep"]

@dataclass(frozen=True)
class QAlphaSweep:
    """Q alpha histories under constant normal winds (Fig. 14).

    Parameters
    ----------
    t_s : numpy.ndarray
        Times, s (n_t).
    wind_mps : numpy.ndarray
        Winds (n_w).
    q_alpha_pa_rad : numpy.ndarray
        (n_w, n_t) ``Q alpha_eff`` with alpha perturbed by Eq. (57), first quadrant, Pa rad.
    launch_peak_pa_rad, recovery_peak_pa_rad : numpy.ndarray
        (n_w) peaks before / after ``split_time_s``.
    launch_peak_t_s, recovery_peak_t_s : numpy.ndarray
        (n_w) times of the peaks.
    split_time_s : float
        Time separating launch from recovery (e.g. apogee or separation).
    """

    t_s: np.ndarray
    wind_mps: np.ndarray
    q_alpha_pa_rad: np.ndarray
    launch_peak_pa_rad: np.ndarray
    launch_peak_t_s: np.ndarray
    recovery_peak_pa_rad: np.ndarray
    recovery_peak_t_s: np.ndarray
    split_time_s: float

    def to_dict(self) -> dict:
        """Peaks per wind (the histories are left out; use the arrays)."""
        return {"wind_mps": self.wind_mps.tolist(), "split_time_s": self.split_time_s,
                "launch_peak_pa_rad": self.launch_peak_pa_rad.tolist(),
                "launch_peak_t_s": self.launch_peak_t_s.tolist(),
                "recovery_peak_pa_rad": self.recovery_peak_pa_rad.tolist(),
                "recovery_peak_t_s": self.recovery_peak_t_s.tolist()}


def q_alpha_wind_sweep(t_s, q_pa, alpha_rad, airspeed_mps, wind_mps, split_time_s: float,
                       beta_rad=0.0, exclude=None) -> QAlphaSweep:
    """Q alpha along a trajectory for each constant normal wind (Fig. 14, Eq. 57).

    alpha is perturbed by Eq. (57) at every time; ``alpha_eff = arccos(cos(alpha) cos(beta))``
    (Eq. 14) is reduced to the first quadrant; Q is kept (the paper perturbs the angle only).

    Parameters
    ----------
    t_s, q_pa, alpha_rad, airspeed_mps : array_like
        Trajectory columns (n_t).
    wind_mps : array_like
        Winds (n_w), strictly increasing.
    split_time_s : float
        Launch peak searched at ``t < split``, recovery peak at ``t >= split``.
    beta_rad : array_like
        Sideslip column (default 0).
    exclude : array_like of bool, optional
        Samples left out of the peak searches (transients: a peak there is not a design
        point); the histories keep every sample.

    Returns
    -------
    QAlphaSweep
    """
    from rlvstab.analysis.effectiveness import q_alpha

    w = _check_grid(wind_mps, 40 * DEG, 15 * DEG)
    t = np.asarray(t_s, float)
    v = np.maximum(np.asarray(airspeed_mps, float), 1e-9)
    a = perturbed_alpha(np.asarray(alpha_rad, float)[None, :], v[None, :], w[:, None])
    aeff = alpha_eff_from_angles(a, beta_rad)
    qa = q_alpha(np.asarray(q_pa, float)[None, :], aeff)
    peaks = []
    keep = np.ones(t.size, bool) if exclude is None else ~np.asarray(exclude, bool)
    for sel in (keep & (t < split_time_s), keep & (t >= split_time_s)):
        if not np.any(sel):
            peaks.append((np.full(w.size, np.nan), np.full(w.size, np.nan)))
            continue
        sub = np.where(sel[None, :], qa, -np.inf)
        i = np.argmax(sub, axis=1)
        peaks.append((qa[np.arange(w.size), i], t[i]))
    return QAlphaSweep(t_s=t, wind_mps=w, q_alpha_pa_rad=qa,
                       launch_peak_pa_rad=peaks[0][0], launch_peak_t_s=peaks[0][1],
                       recovery_peak_pa_rad=peaks[1][0], recovery_peak_t_s=peaks[1][1],
                       split_time_s=float(split_time_s))
