"""Key points (1)-(5) of a trim analysis, Fig. 15b (Sec. V.B).

(1) fin-only trim with no wind and no TVC; (2) the fin deflection left by a fixed TVC split;
(3)-(5) the largest normal winds tolerated by the fins alone, the fins held at (2) with TVC
free, and both free.  "Not trimmable" is NaN (``None`` in the JSON), never an error.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from rlvstab.analysis.trim.balance import (
    aero_term,
    fin_for_tvc,
    fin_term,
    perturbed_alpha,
)
from rlvstab.analysis.trim.conditions import DEG, CNCallable, FlightCondition
from rlvstab.errors import ConfigError

__all__ = ["KeyPoints", "key_points"]

def _nan_to_none(x):
    if isinstance(x, float) and math.isnan(x):
        return None
    return x


@dataclass(frozen=True)
class KeyPoints:
    """Key points of a trim analysis (Fig. 15b), radians and m/s; NaN = not trimmable.

    Parameters
    ----------
    fin_only_no_wind_rad : float
        (1) fin deflection trimming with no TVC and no wind (smallest magnitude within the
        fin range).
    split_tvc_rad, split_fin_rad : float
        (2) the TVC deflection (``+-split_tvc``, the sign that needs the smaller fin
        deflection) and the fin deflection it leaves, no wind.
    max_wind_fins_only_mps : float
        (3) largest wind magnitude tolerated in both directions by the fins alone within
        ``|beta_fin| <= fin_max`` (``min`` of the ``_pos``/``_neg`` values).
    max_wind_fixed_fin_tvc_mps : float
        (4) same with the fins held at ``split_fin_rad`` and the TVC free within
        ``|beta_TVC| <= tvc_max``.
    max_wind_both_mps : float
        (5) same with fins (``fin_max``) and TVC (``tvc_max``) both free.
    max_wind_*_pos_mps, max_wind_*_neg_mps : float
        The tolerated magnitude for positive and for negative v_w separately: every wind of
        ``[0, v]`` (resp. ``[-v, 0]``) is trimmable.  Capped at ``wind_search_max_mps``.
    fin_max_rad, tvc_max_rad, fin_range_rad : float
        Authorities used for (3)-(5) and the fin range used for (1)-(2).
    wind_search_max_mps : float
        Search bound of the wind magnitudes.
    notes : tuple of str
        Remarks (e.g. a bound reached).
    """

    fin_only_no_wind_rad: float
    split_tvc_rad: float
    split_fin_rad: float
    max_wind_fins_only_mps: float
    max_wind_fixed_fin_tvc_mps: float
    max_wind_both_mps: float
    max_wind_fins_only_pos_mps: float
    max_wind_fins_only_neg_mps: float
    max_wind_fixed_fin_tvc_pos_mps: float
    max_wind_fixed_fin_tvc_neg_mps: float
    max_wind_both_pos_mps: float
    max_wind_both_neg_mps: float
    fin_max_rad: float
    tvc_max_rad: float
    fin_range_rad: float
    wind_search_max_mps: float
    notes: tuple = ()

    def to_dict(self) -> dict:
        """The ``key_points`` block of ``rlvstab trim --json`` (degrees; NaN -> None)."""
        d = {
            "fin_only_no_wind_deg": math.degrees(self.fin_only_no_wind_rad),
            "split_tvc_deg": math.degrees(self.split_tvc_rad),
            "split_fin_deg": math.degrees(self.split_fin_rad),
        }
        for f in dataclasses.fields(self):
            if f.name.startswith("max_wind"):
                d[f.name] = getattr(self, f.name)
        d.update({"fin_max_deg": math.degrees(self.fin_max_rad),
                  "tvc_max_deg": math.degrees(self.tvc_max_rad),
                  "fin_range_deg": math.degrees(self.fin_range_rad),
                  "wind_search_max_mps": self.wind_search_max_mps,
                  "notes": list(self.notes)})
        return {k: _nan_to_none(v) if isinstance(v, float) else v for k, v in d.items()}


def _fin_range_bounds(alpha, fin_coef, fin_max):
    """Min and max of the fin term over ``|beta| <= fin_max`` (closed form), m^3."""
    lo_u, hi_u = -2 * fin_max - alpha, 2 * fin_max - alpha
    s_lo, s_hi = np.sin(lo_u), np.sin(hi_u)
    g_max = np.maximum(s_lo, s_hi)
    g_min = np.minimum(s_lo, s_hi)
    # interior extrema of sin(u): maxima at pi/2 + 2k pi, minima at -pi/2 + 2k pi
    k_max = np.ceil((lo_u - math.pi / 2) / (2 * math.pi))
    g_max = np.where(math.pi / 2 + 2 * math.pi * k_max <= hi_u, 1.0, g_max)
    k_min = np.ceil((lo_u + math.pi / 2) / (2 * math.pi))
    g_min = np.where(-math.pi / 2 + 2 * math.pi * k_min <= hi_u, -1.0, g_min)
    a = 0.5 * fin_coef * (g_min - np.sin(alpha))
    b = 0.5 * fin_coef * (g_max - np.sin(alpha))
    return np.minimum(a, b), np.maximum(a, b)


def _margins(cond, c_n, x_cp, wind, split_fin, fin_max, tvc_max):
    """Trimmability margins (>= 0: trimmable) of points (3), (4), (5) at the given winds."""
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, wind)
    aero = aero_term(cond, c_n, alpha, x_cp)
    f_lo, f_hi = _fin_range_bounds(alpha, cond.fin_coefficient_m3, fin_max)
    t_auth = abs(cond.tvc_coefficient_m3) * math.sin(tvc_max)
    h3 = np.minimum(aero - f_lo, f_hi - aero)
    if math.isnan(split_fin):
        h4 = np.full(np.shape(aero), np.nan)
    else:
        h4 = t_auth - np.abs(aero - fin_term(cond, split_fin, alpha))
    h5 = np.minimum(aero - f_lo + t_auth, f_hi + t_auth - aero)
    return np.stack([h3, h4, h5])


def _tolerated_winds(cond, c_n, x_cp, split_fin, fin_max, tvc_max, v_max, step):
    """Tolerated wind magnitude per criterion (3, 4, 5) and per sign: array (3, 2).

    Scan ``[0, v_max]`` with ``step``, then refine the first loss of trimmability by the
    Illinois (modified regula falsi) method, vectorised over the six brackets, to 1e-9 m/s.
    """
    n = int(math.ceil(v_max / step)) + 1
    mags = np.linspace(0.0, v_max, n)
    out = np.full((3, 2), np.nan)
    lo, hi = np.zeros((3, 2)), np.ones((3, 2))
    h_lo, h_hi = np.ones((3, 2)), -np.ones((3, 2))
    todo = np.zeros((3, 2), bool)
    for j, sgn in enumerate((1.0, -1.0)):
        h = _margins(cond, c_n, x_cp, sgn * mags, split_fin, fin_max, tvc_max)   # (3, n)
        for i in range(3):
            hi_ = h[i]
            if np.isnan(hi_[0]) or hi_[0] < 0:
                continue
            bad = np.flatnonzero(~(hi_ >= 0))
            if bad.size == 0:
                out[i, j] = v_max
                continue
            k = bad[0]
            lo[i, j], hi[i, j] = mags[k - 1], mags[k]
            h_lo[i, j] = hi_[k - 1]
            h_hi[i, j] = hi_[k] if np.isfinite(hi_[k]) else -1.0
            todo[i, j] = True
    if np.any(todo):
        signs = np.array([1.0, -1.0])[None, :]
        side = np.zeros((3, 2), int)
        for it in range(100):
            # Illinois step (falls back to bisection every 8th iteration for robustness)
            den = h_lo - h_hi
            mid = np.where((den > 0) & (it % 8 != 7),
                           lo + h_lo * (hi - lo) / np.where(den > 0, den, 1.0),
                           0.5 * (lo + hi))
            mid = np.clip(mid, lo, hi)
            w = (signs * mid).ravel()                                       # (6,)
            hm = _margins(cond, c_n, x_cp, w, split_fin, fin_max, tvc_max)  # (3, 6)
            hm = np.stack([hm[i].reshape(3, 2)[i] for i in range(3)])       # (3, 2)
            ok = hm >= 0
            hm = np.where(np.isfinite(hm), hm, -1.0)
            upd_lo = todo & ok
            upd_hi = todo & ~ok
            # Illinois: halve the retained end's value when the same end is kept twice
            h_hi = np.where(upd_lo & (side == 1), 0.5 * h_hi, h_hi)
            h_lo = np.where(upd_hi & (side == -1), 0.5 * h_lo, h_lo)
            lo, h_lo = np.where(upd_lo, mid, lo), np.where(upd_lo, hm, h_lo)
            hi, h_hi = np.where(upd_hi, mid, hi), np.where(upd_hi, hm, h_hi)
            side = np.where(upd_lo, 1, np.where(upd_hi, -1, side))
            if np.all(~todo | (hi - lo < 1e-9)):
                break
        out = np.where(todo, lo, out)
    return out


def key_points(cond: FlightCondition, c_n: CNCallable, fin_max_rad: float = 30 * DEG,
               tvc_max_rad: float = 15 * DEG, split_tvc_rad: float = 10 * DEG,
               fin_range_rad: float = 40 * DEG, x_cp: CNCallable | None = None,
               wind_search_max_mps: float = 100.0, wind_step_mps: float = 0.25) -> KeyPoints:
    """Key points (1)-(5) of Fig. 15b (exact, from the closed forms + bisection in wind).

    Parameters
    ----------
    cond : FlightCondition
    c_n : callable
        ``c_n(alpha_eff_rad, mach)``.
    fin_max_rad : float
        Fin authority for (3)-(5) (``--fin-max``, default 30 deg).
    tvc_max_rad : float
        TVC authority for (4)-(5) (``--tvc-max``, default 15 deg).
    split_tvc_rad : float
        TVC deflection of the split point (2) (``--split-tvc``, default 10 deg).
    fin_range_rad : float
        Fin range searched for (1)-(2) (the plot range, default 40 deg); ``fin_max_rad`` must
        not exceed it.
    x_cp : callable, optional
        ``x_cp(alpha_eff_rad, mach)``.
    wind_search_max_mps : float
        Largest wind magnitude searched (result capped there, with a note).
    wind_step_mps : float
        Step of the scan before the bisection (features narrower than this can be missed).

    Returns
    -------
    KeyPoints
    """
    if not (0 < fin_range_rad <= math.pi / 2):
        raise ConfigError("fin range must be in (0, 90] deg", source="fin_range",
                          value=math.degrees(fin_range_rad))
    if not (0 < fin_max_rad <= fin_range_rad * (1 + 1e-12)):
        raise ConfigError(f"fin authority must be in (0, {math.degrees(fin_range_rad):g}] deg "
                          f"(the trim-curve fin range), got {math.degrees(fin_max_rad):g} deg",
                          source="--fin-max", value=math.degrees(fin_max_rad))
    if not (0 < tvc_max_rad < math.pi / 2):
        raise ConfigError(f"TVC authority must be in (0, 90) deg, got "
                          f"{math.degrees(tvc_max_rad):g} deg", source="--tvc-max",
                          value=math.degrees(tvc_max_rad))
    if not (0 <= split_tvc_rad <= tvc_max_rad * (1 + 1e-12)):
        raise ConfigError(f"split TVC deflection must be in [0, {math.degrees(tvc_max_rad):g}]"
                          f" deg (the TVC authority), got {math.degrees(split_tvc_rad):g} deg",
                          source="--split-tvc", value=math.degrees(split_tvc_rad))
    if not (wind_search_max_mps > 0 and wind_step_mps > 0):
        raise ConfigError("wind search bound and step must be > 0", source="wind_search",
                          value=(wind_search_max_mps, wind_step_mps))
    notes = []
    p1 = float(fin_for_tvc(cond, c_n, 0.0, 0.0, fin_range_rad, x_cp))
    cands = fin_for_tvc(cond, c_n, np.array([split_tvc_rad, -split_tvc_rad]), 0.0,
                        fin_range_rad, x_cp)
    mag = np.where(np.isnan(cands), np.inf, np.abs(cands))
    j = int(np.argmin(mag))
    if np.isinf(mag[j]):
        split_tvc, split_fin = math.nan, math.nan
        notes.append("split point: no fin deflection within the fin range trims with "
                     f"+-{math.degrees(split_tvc_rad):g} deg of TVC")
    else:
        split_tvc = split_tvc_rad if j == 0 else -split_tvc_rad
        split_fin = float(cands[j])
    if math.isnan(p1):
        notes.append("not trimmable by fins alone without wind within the fin range")
    tol = _tolerated_winds(cond, c_n, x_cp, split_fin, fin_max_rad, tvc_max_rad,
                           wind_search_max_mps, wind_step_mps)
    names = ("fins only", "fixed fin + TVC", "fins + TVC")
    for i in range(3):
        for j, s in enumerate(("+", "-")):
            if tol[i, j] >= wind_search_max_mps:
                notes.append(f"{names[i]}: trimmable up to the search bound "
                             f"{s}{wind_search_max_mps:g} m/s")
    both_sides = np.where(np.any(np.isnan(tol), axis=1), np.nan, np.min(tol, axis=1))
    return KeyPoints(
        fin_only_no_wind_rad=p1, split_tvc_rad=split_tvc, split_fin_rad=split_fin,
        max_wind_fins_only_mps=float(both_sides[0]),
        max_wind_fixed_fin_tvc_mps=float(both_sides[1]),
        max_wind_both_mps=float(both_sides[2]),
        max_wind_fins_only_pos_mps=float(tol[0, 0]), max_wind_fins_only_neg_mps=float(tol[0, 1]),
        max_wind_fixed_fin_tvc_pos_mps=float(tol[1, 0]),
        max_wind_fixed_fin_tvc_neg_mps=float(tol[1, 1]),
        max_wind_both_pos_mps=float(tol[2, 0]), max_wind_both_neg_mps=float(tol[2, 1]),
        fin_max_rad=float(fin_max_rad), tvc_max_rad=float(tvc_max_rad),
        fin_range_rad=float(fin_range_rad), wind_search_max_mps=float(wind_search_max_mps),
        notes=tuple(notes))
