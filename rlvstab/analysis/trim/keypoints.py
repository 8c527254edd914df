"""Key points (1)-(5) of a trim analysis, Fig. 15b (Sec. V.B).

(1) fin-only trim with no wind and no TVC; (2) the fin deflection left by a fixed TVC split;
(3)-(5) the largest normal winds tolerated by the fins alone, the fins held at (2) with TVC
free, and both free.  "Not trimmable" is NaN (``None`` in the JSON), never an error; a
wind that reaches the search limit is a bound (``None`` in the JSON with ``limited`` true,
"≥ 100 m/s (search limit)" as text, :func:`key_point_text`), never a number; with the engine
off the TVC key points are not applicable.
"""

from __future__ import annotations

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
from rlvstab.analysis.trim.curves import check_ranges
from rlvstab.errors import ConfigError

__all__ = ["KeyPoints", "key_points", "key_point_text", "WIND_FIELDS", "TVC_KEYS"]

def _nan_to_none(x):
    if isinstance(x, float) and math.isnan(x):
        return None
    return x


#: The wind key points (3)-(5) and their one-sign parts (fields of :class:`KeyPoints`).
WIND_FIELDS = tuple(f"max_wind_{n}{s}_mps" for n in ("fins_only", "fixed_fin_tvc", "both")
                    for s in ("", "_pos", "_neg"))

#: Key points that need thrust: (2) the split and (4), (5) with TVC (not applicable at T = 0).
TVC_KEYS = ("split_tvc_deg", "split_fin_deg", "max_wind_fixed_fin_tvc_mps",
            "max_wind_both_mps")


@dataclass(frozen=True)
class KeyPoints:
    """Key points of a trim analysis (Fig. 15b), radians and m/s; NaN = not trimmable.

    Parameters
    ----------
    fin_only_no_wind_rad : float
        (1) fin deflection trimming with no TVC and no wind (smallest magnitude within the
        fin authority).
    split_tvc_rad, split_fin_rad : float
        (2) the TVC deflection (``+-split_tvc``, the sign that needs the smaller fin
        deflection) and the fin deflection it leaves, no wind, within the fin authority (so
        that (4) is a subset of (5): the fins held at (2) are one of the deflections (5)
        may use).
    max_wind_fins_only_mps : float
        (3) largest wind magnitude tolerated in both directions by the fins alone within
        ``|beta_fin| <= fin_max`` (``min`` of the ``_pos``/``_neg`` values).
    max_wind_fixed_fin_tvc_mps : float
        (4) same with the fins held at ``split_fin_rad`` and the TVC free within
        ``|beta_TVC| <= tvc_max``.
    max_wind_both_mps : float
        (5) same with fins (``fin_max``) and TVC (``tvc_max``) both free; never below (3)
        or (4).
    max_wind_*_pos_mps, max_wind_*_neg_mps : float
        The tolerated magnitude for positive and for negative v_w separately: every wind of
        ``[0, v]`` (resp. ``[-v, 0]``) is trimmable.  A value equal to
        ``wind_search_max_mps`` is the search limit, not a result (:attr:`limited`).
    fin_max_rad, tvc_max_rad : float
        Authorities used for (1)-(5).
    wind_search_max_mps : float
        Search bound of the wind magnitudes.
    tvc_available : bool
        False when the engine is off (T = 0): the TVC has no moment and the key points
        that use it, (2), (4) and (5), are not applicable (NaN, listed as such).
    notes : tuple of str
        Remarks (e.g. a bound reached, the engine off).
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
    wind_search_max_mps: float
    tvc_available: bool = True
    notes: tuple = ()

    @property
    def limited(self) -> dict:
        """``{wind field name: True if it stopped at the search limit}`` (a bound, not a
        result: printed "≥ 100 m/s (search limit)", written as null)."""
        return {n: bool(getattr(self, n) >= self.wind_search_max_mps) for n in WIND_FIELDS}

    def to_dict(self) -> dict:
        """The ``key_points`` block of ``rlvstab trim --json`` (degrees).

        NaN (not trimmable, or not applicable) and values at the search limit are written
        as ``None``; ``limited`` maps each wind key to whether it reached the search limit,
        ``not_applicable`` lists the keys that need thrust when the engine is off.
        """
        lim = self.limited
        d = {
            "fin_only_no_wind_deg": math.degrees(self.fin_only_no_wind_rad),
            "split_tvc_deg": math.degrees(self.split_tvc_rad),
            "split_fin_deg": math.degrees(self.split_fin_rad),
        }
        for n in WIND_FIELDS:
            d[n] = math.nan if lim[n] else getattr(self, n)
        d = {k: _nan_to_none(v) for k, v in d.items()}
        d.update({"limited": {k: lim[k] for k in WIND_FIELDS},
                  "not_applicable": [] if self.tvc_available else list(TVC_KEYS),
                  "tvc_available": bool(self.tvc_available),
                  "fin_max_deg": math.degrees(self.fin_max_rad),
                  "tvc_max_deg": math.degrees(self.tvc_max_rad),
                  "wind_search_max_mps": self.wind_search_max_mps,
                  "notes": list(self.notes)})
        return d


def key_point_text(kp: dict, key: str, digits: int = 1) -> str:
    """One key point of :meth:`KeyPoints.to_dict` as text: the value, "≥ 100 m/s (search
    limit)", "n/a (engine off)" or "not trimmable".

    Parameters
    ----------
    kp : dict
        ``KeyPoints.to_dict()``.
    key : str
        A key of it (``"max_wind_both_mps"``, ``"fin_only_no_wind_deg"``, ...).
    digits : int
        Decimals of a value.
    """
    if (kp.get("limited") or {}).get(key):
        return f"≥ {kp['wind_search_max_mps']:g} m/s (search limit)"
    if key in (kp.get("not_applicable") or ()):
        return "n/a (engine off)"
    v = kp.get(key)
    if v is None or not math.isfinite(v):
        return "not trimmable"
    return f"{v:.{digits}f}"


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


def _check_authorities(fin_max_rad, tvc_max_rad, split_tvc_rad, wind_search_max_mps,
                       wind_step_mps):
    check_ranges(fin_max_rad, tvc_max_rad, "authority")
    if not (0 <= split_tvc_rad <= tvc_max_rad * (1 + 1e-12)):
        raise ConfigError(f"split TVC deflection must be in [0, {math.degrees(tvc_max_rad):g}]"
                          f" deg (the TVC authority), got {math.degrees(split_tvc_rad):g} deg",
                          source="--split-tvc", value=math.degrees(split_tvc_rad))
    if not (wind_search_max_mps > 0 and wind_step_mps > 0):
        raise ConfigError("wind search bound and step must be > 0", source="wind_search",
                          value=(wind_search_max_mps, wind_step_mps))


def _split_point(cond, c_n, x_cp, split_tvc_rad, fin_max_rad, notes):
    """(2): ``(tvc, fin)`` of the sign of ``split_tvc`` needing the smaller fin (NaN: none)."""
    cands = fin_for_tvc(cond, c_n, np.array([split_tvc_rad, -split_tvc_rad]), 0.0,
                        fin_max_rad, x_cp)
    mag = np.where(np.isnan(cands), np.inf, np.abs(cands))
    j = int(np.argmin(mag))
    if np.isinf(mag[j]):
        notes.append("split point: no fin deflection within the fin authority trims with "
                     f"+-{math.degrees(split_tvc_rad):g} deg of TVC")
        return math.nan, math.nan
    return (split_tvc_rad if j == 0 else -split_tvc_rad), float(cands[j])


def key_points(cond: FlightCondition, c_n: CNCallable, fin_max_rad: float,
               tvc_max_rad: float, split_tvc_rad: float = 10 * DEG,
               x_cp: CNCallable | None = None, wind_search_max_mps: float = 100.0,
               wind_step_mps: float = 0.25) -> KeyPoints:
    """Key points (1)-(5) of Fig. 15b (exact, from the closed forms + bisection in wind).

    Every key point uses the same authorities (the vehicle file's fin and TVC limits unless
    a smaller authority is asked), so (5) is never below (3) or (4).  With the engine off
    (T = 0) the TVC key points (2), (4), (5) are not applicable.

    Parameters
    ----------
    cond : FlightCondition
    c_n : callable
        ``c_n(alpha_eff_rad, mach)``.
    fin_max_rad : float
        Fin authority for (1)-(5), rad.
    tvc_max_rad : float
        TVC authority for (4)-(5), rad.
    split_tvc_rad : float
        TVC deflection of the split point (2) (``--split-tvc``, default 10 deg, the paper's).
    x_cp : callable, optional
        ``x_cp(alpha_eff_rad, mach)``.
    wind_search_max_mps : float
        Largest wind magnitude searched (a value there is the limit, :attr:`KeyPoints.limited`).
    wind_step_mps : float
        Step of the scan before the bisection (features narrower than this can be missed).

    Returns
    -------
    KeyPoints
    """
    _check_authorities(fin_max_rad, tvc_max_rad, split_tvc_rad, wind_search_max_mps,
                       wind_step_mps)
    notes = []
    tvc_on = cond.tvc_coefficient_m3 != 0.0
    p1 = float(fin_for_tvc(cond, c_n, 0.0, 0.0, fin_max_rad, x_cp))
    if math.isnan(p1):
        notes.append("not trimmable by fins alone without wind within the fin authority")
    if tvc_on:
        split_tvc, split_fin = _split_point(cond, c_n, x_cp, split_tvc_rad, fin_max_rad,
                                            notes)
    else:
        split_tvc, split_fin = math.nan, math.nan
        notes.append(f"engine off (T = {cond.thrust_n:g} N): the TVC has no moment, key "
                     "points (2), (4) and (5) are not applicable")
    tol = _tolerated_winds(cond, c_n, x_cp, split_fin, fin_max_rad, tvc_max_rad,
                           wind_search_max_mps, wind_step_mps)
    if not tvc_on:
        tol[1:] = np.nan
    names = ("fins only", "fixed fin + TVC", "fins + TVC")
    for i in range(3):
        for j, s in enumerate(("+", "-")):
            if tol[i, j] >= wind_search_max_mps:
                notes.append(f"{names[i]}: trimmable up to the search limit "
                             f"{s}{wind_search_max_mps:g} m/s (a bound, not a result)")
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
        wind_search_max_mps=float(wind_search_max_mps), tvc_available=bool(tvc_on),
        notes=tuple(notes))
