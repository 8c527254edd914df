"""Trim loci of Eq. (56) over a wind grid, Figs. 15-16 (closed forms, no iteration)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rlvstab.analysis.trim.balance import (
    _fin_solutions,
    aero_term,
    fin_term,
    perturbed_alpha,
    tvc_term,
)
from rlvstab.analysis.trim.conditions import DEG, CNCallable, FlightCondition
from rlvstab.errors import ConfigError

__all__ = ["TrimCurves", "trim_curves"]

@dataclass(frozen=True)
class TrimCurves:
    """Trim loci of Eq. (56) for a set of winds (Figs. 15-16).

    Parameters
    ----------
    condition : FlightCondition
    wind_mps : numpy.ndarray
        Winds, shape (n_w,).
    fin_grid_rad, tvc_grid_rad : numpy.ndarray
        Fin (n_f) and TVC (n_t) grids spanning ``+-fin_max`` and ``+-tvc_max``.
    tvc_of_fin_rad : numpy.ndarray
        (n_w, n_f): TVC trimming each fin grid value (NaN: beyond the TVC range).
    fin_of_tvc_rad : numpy.ndarray
        (n_w, n_t, k): every fin deflection trimming each TVC grid value (NaN-padded).
    residual_m3 : numpy.ndarray or None
        (n_w, n_f, n_t) residual of Eq. (56) on the full grid (for contour plots), if asked.
    """

    condition: FlightCondition
    wind_mps: np.ndarray
    fin_grid_rad: np.ndarray
    tvc_grid_rad: np.ndarray
    tvc_of_fin_rad: np.ndarray
    fin_of_tvc_rad: np.ndarray
    residual_m3: np.ndarray | None = None

    def curve(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Locus of wind ``i`` inside the ranges, ordered along the curve, NaN between the
        pieces where it leaves the box (never joined along a saturated edge).

        With thrust, ``beta_TVC(beta_fin)`` is single-valued (principal arcsin, range below
        90 deg), so the locus is that graph: the union of both parametrisations sorted by
        fin deflection, broken wherever a fin-grid value between two points has no TVC
        within the range.  With the engine off the TVC has no moment: the locus is the fin
        deflections that trim alone, at zero TVC (no TVC credited).

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            ``(fin_rad, tvc_rad)``, NaN pairs separating the pieces.
        """
        f1, t1 = self.fin_grid_rad, self.tvc_of_fin_rad[i]
        f2 = self.fin_of_tvc_rad[i]
        t2 = np.broadcast_to(self.tvc_grid_rad[:, None], f2.shape)
        if self.condition.tvc_coefficient_m3 == 0.0:
            j0 = int(np.argmin(np.abs(self.tvc_grid_rad)))
            f = np.sort(f2[j0][~np.isnan(f2[j0])])
            fin = np.full(2 * f.size, np.nan)
            fin[::2] = f
            tvc = np.where(np.isnan(fin), np.nan, 0.0)
            return fin[:-1] if fin.size else fin, tvc[:-1] if tvc.size else tvc
        k = ~np.isnan(t1)
        m = ~np.isnan(f2)
        fin = np.concatenate([f1[k], f2[m]])
        tvc = np.concatenate([t1[k], t2[m]])
        order = np.lexsort((tvc, fin))
        fin, tvc = fin[order], tvc[order]
        if fin.size < 2:
            return fin, tvc
        outside = np.sort(f1[~k])
        n_out = (np.searchsorted(outside, fin[1:], side="left")
                 - np.searchsorted(outside, fin[:-1], side="right"))
        cut = np.flatnonzero(n_out > 0) + 1
        return np.insert(fin, cut, np.nan), np.insert(tvc, cut, np.nan)

    def to_list(self) -> list[dict]:
        """``[{"wind_mps", "fin_deg": [...], "tvc_deg": [...]}, ...]`` (the JSON ``curves``)."""
        out = []
        for i, w in enumerate(self.wind_mps):
            f, t = self.curve(i)
            out.append({"wind_mps": float(w), "fin_deg": np.degrees(f).tolist(),
                        "tvc_deg": np.degrees(t).tolist()})
        return out


def check_ranges(fin_max_rad, tvc_max_rad, what: str = "range") -> None:
    """``0 < fin <= 90 deg`` and ``0 < TVC < 90 deg`` (the closed forms' domain).

    Raises
    ------
    ConfigError
        Naming ``--fin-max`` / ``--tvc-max`` and ``what`` ("range" or "authority").
    """
    if not (0 < fin_max_rad <= math.pi / 2):
        raise ConfigError(f"fin {what} must be in (0, 90] deg, got "
                          f"{math.degrees(fin_max_rad):g} deg", source="--fin-max",
                          value=math.degrees(fin_max_rad))
    if not (0 < tvc_max_rad < math.pi / 2):
        raise ConfigError(f"TVC {what} must be in (0, 90) deg, got "
                          f"{math.degrees(tvc_max_rad):g} deg", source="--tvc-max",
                          value=math.degrees(tvc_max_rad))


def _check_grid(wind_mps, fin_max_rad, tvc_max_rad):
    w = np.asarray(wind_mps, float).ravel()
    if w.size == 0:
        raise ConfigError("the wind grid is empty; give start:stop:step with start <= stop, "
                          "e.g. -15:45:5", source="--wind", value=list(w))
    if not np.all(np.isfinite(w)) or np.any(np.diff(w) <= 0):
        raise ConfigError("the wind grid must be finite and strictly increasing",
                          source="--wind", value=w.tolist())
    check_ranges(fin_max_rad, tvc_max_rad)
    return w


def trim_curves(cond: FlightCondition, c_n: CNCallable, wind_mps,
                fin_max_rad: float = 40 * DEG, tvc_max_rad: float = 15 * DEG,
                n_fin: int = 121, n_tvc: int = 61, x_cp: CNCallable | None = None,
                residual_grid: bool = False) -> TrimCurves:
    """Trim curves of Eq. (56) over a wind grid (vectorised; closed forms, no iteration).

    Parameters
    ----------
    cond : FlightCondition
    c_n : callable
        ``c_n(alpha_eff_rad, mach)`` (e.g. ``AeroTable.c_n``), vectorised in alpha.
    wind_mps : array_like
        Winds v_w of Eq. (57), strictly increasing.
    fin_max_rad, tvc_max_rad : float
        Ranges ``|beta_fin| <= fin_max``, ``|beta_TVC| <= tvc_max`` (defaults 40 and 15 deg).
    n_fin, n_tvc : int
        Grid sizes (defaults 121 and 61).
    x_cp : callable, optional
        ``x_cp(alpha_eff_rad, mach)``; default: the condition's constant x_cp_m.
    residual_grid : bool
        Also evaluate the residual on the full n_w x n_fin x n_tvc grid.

    Returns
    -------
    TrimCurves
    """
    w = _check_grid(wind_mps, fin_max_rad, tvc_max_rad)
    fins = np.linspace(-fin_max_rad, fin_max_rad, int(n_fin))
    tvcs = np.linspace(-tvc_max_rad, tvc_max_rad, int(n_tvc))
    alpha = perturbed_alpha(cond.alpha0_rad, cond.airspeed_mps, w)          # (n_w,)
    aero = aero_term(cond, c_n, alpha, x_cp)                                # (n_w,)
    # TVC for each fin value
    rest = aero[:, None] - fin_term(cond, fins[None, :], alpha[:, None])
    c = cond.tvc_coefficient_m3
    lim = math.sin(tvc_max_rad)
    if c != 0:
        s = rest / c
        tvc_of_fin = np.where(np.abs(s) <= lim, np.arcsin(np.clip(s, -1, 1)), np.nan)
    else:
        tvc_of_fin = np.full(rest.shape, np.nan)
    # fins for each TVC value
    req = aero[:, None] - tvc_term(cond, tvcs)[None, :]
    cand = _fin_solutions(req, np.broadcast_to(alpha[:, None], req.shape),
                          cond.fin_coefficient_m3, fin_max_rad)
    keep = ~np.all(np.isnan(cand), axis=(0, 1))
    cand = cand[..., keep] if np.any(keep) else cand[..., :1]
    res = None
    if residual_grid:
        res = (aero[:, None, None] - tvc_term(cond, tvcs)[None, None, :]
               - fin_term(cond, fins[None, :, None], alpha[:, None, None]))
    return TrimCurves(condition=cond, wind_mps=w, fin_grid_rad=fins, tvc_grid_rad=tvcs,
                      tvc_of_fin_rad=tvc_of_fin, fin_of_tvc_rad=cand, residual_m3=res)
