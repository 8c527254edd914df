"""Corner cases of Fig. 16 and the whole trim analysis at one flight condition (Sec. V.B).

Corner cases (Fig. 16)
----------------------
``mu_alpha_scale`` multiplies the aerodynamic term (left side) and ``mu_f_scale`` the fin term.
Because mu_alpha (Eq. 17) is the alpha-derivative of that term times Q / J_N, and mu_f (Eq. 32)
the beta_fin-derivative of the fin term times Q / J_N (at ``beta_fin = 0``), the scaled model
has exactly ``mu_alpha_scale * mu_alpha`` and ``mu_f_scale * mu_f``; it is the same as scaling
S_ref (or C_N) and S_fin (or C_fin_max) of the paper's definitions, which is how the paper
describes the perturbations ("CP and CG travel, reference area and load coefficient of the
vehicle and fins").  The TVC term is not scaled.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from rlvstab.analysis.trim.conditions import DEG, CNCallable, FlightCondition
from rlvstab.analysis.trim.curves import TrimCurves, trim_curves
from rlvstab.analysis.trim.keypoints import KeyPoints, key_points

__all__ = ["NAMED_CORNERS", "CornerCase", "corner_cases", "TrimAnalysis", "analyse_trim"]

#: The paper's two named corner cases (Fig. 16): (mu_alpha_scale, mu_f_scale) -> label.
NAMED_CORNERS = {(1.0, 0.7): "Fig. 16a: mu_f -30 %", (1.3, 1.0): "Fig. 16b: mu_alpha +30 %"}


@dataclass(frozen=True)
class CornerCase:
    """Key points (and optionally curves) for one (mu_alpha, mu_f) scaling (Fig. 16)."""

    mu_alpha_scale: float
    mu_f_scale: float
    key_points: KeyPoints
    curves: TrimCurves | None = None
    label: str = ""

    def to_dict(self) -> dict:
        """``{"mu_alpha_scale", "mu_f_scale", "label", "key_points": {...}}``."""
        return {"mu_alpha_scale": self.mu_alpha_scale, "mu_f_scale": self.mu_f_scale,
                "label": self.label, "key_points": self.key_points.to_dict()}


def corner_cases(cond: FlightCondition, c_n: CNCallable, wind_mps=None,
                 scales: Sequence[float] = (0.7, 1.0, 1.3), with_curves: bool = True,
                 x_cp: CNCallable | None = None, curve_kwargs: Mapping | None = None,
                 **key_kwargs) -> list[CornerCase]:
    """Key points (and curves) on the grid ``scales x scales`` of (mu_alpha, mu_f) factors.

    The paper's two named cases (Fig. 16) are part of the default 3x3 grid and carry the
    labels of :data:`NAMED_CORNERS`.  Scales are absolute (they replace the condition's).

    Returns
    -------
    list of CornerCase
        Ordered by mu_alpha_scale, then mu_f_scale.
    """
    out = []
    for ka in scales:
        for kf in scales:
            c = cond.scaled(ka, kf)
            kp = key_points(c, c_n, x_cp=x_cp, **key_kwargs)
            cur = None
            if with_curves and wind_mps is not None:
                cur = trim_curves(c, c_n, wind_mps, x_cp=x_cp, **dict(curve_kwargs or {}))
            out.append(CornerCase(float(ka), float(kf), kp, cur,
                                  NAMED_CORNERS.get((round(ka, 6), round(kf, 6)), "")))
    return out


@dataclass(frozen=True)
class TrimAnalysis:
    """Nominal curves and key points plus the corner cases at one flight condition."""

    condition: FlightCondition
    curves: TrimCurves
    key_points: KeyPoints
    corners: tuple = ()

    def to_dict(self, include_corner_curves: bool = False) -> dict:
        """The JSON document of ``rlvstab trim --json`` (issue 6)."""
        corners = []
        for c in self.corners:
            d = c.to_dict()
            if include_corner_curves and c.curves is not None:
                d["curves"] = c.curves.to_list()
            corners.append(d)
        return {"t_s": self.condition.t_s, "condition": self.condition.to_dict(),
                "key_points": self.key_points.to_dict(), "corners": corners,
                "curves": self.curves.to_list()}


def analyse_trim(cond: FlightCondition, c_n: CNCallable, wind_mps, fin_max_rad: float,
                 tvc_max_rad: float, split_tvc_rad: float = 10 * DEG,
                 fin_range_rad: float | None = None, tvc_range_rad: float | None = None,
                 n_fin: int = 121, n_tvc: int = 61, corners: bool = False,
                 x_cp: CNCallable | None = None, residual_grid: bool = False,
                 wind_search_max_mps: float = 100.0, wind_step_mps: float = 0.25
                 ) -> TrimAnalysis:
    """Curves (ranges ``fin_range``/``tvc_range``, default the authorities), key points and
    optionally the 3x3 corners.

    Parameters
    ----------
    fin_max_rad, tvc_max_rad : float
        Authorities of the key points (the vehicle's fin and TVC limits, or less).
    fin_range_rad, tvc_range_rad : float, optional
        Ranges of the curves (the vehicle's limits; default: the authorities).
    wind_search_max_mps, wind_step_mps : float
        Wind search of the key points (:func:`~rlvstab.analysis.trim.keypoints.key_points`).

    Returns
    -------
    TrimAnalysis
    """
    ck = dict(fin_max_rad=fin_max_rad if fin_range_rad is None else fin_range_rad,
              tvc_max_rad=tvc_max_rad if tvc_range_rad is None else tvc_range_rad,
              n_fin=n_fin, n_tvc=n_tvc, residual_grid=residual_grid)
    kk = dict(fin_max_rad=fin_max_rad, tvc_max_rad=tvc_max_rad, split_tvc_rad=split_tvc_rad,
              wind_search_max_mps=wind_search_max_mps, wind_step_mps=wind_step_mps)
    curves = trim_curves(cond, c_n, wind_mps, x_cp=x_cp, **ck)
    kp = key_points(cond, c_n, x_cp=x_cp, **kk)
    cc = ()
    if corners:
        cc = tuple(corner_cases(cond, c_n, wind_mps, x_cp=x_cp, curve_kwargs=ck, **kk))
    return TrimAnalysis(condition=cond, curves=curves, key_points=kp, corners=cc)
