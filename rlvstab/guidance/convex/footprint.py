"""Where a base-first descent can land: a pad-offset scan with drag dispersions.

Base-first thrust can only shorten the range, so the pads a descent reaches lie short of
where the stage falls without thrust.  :func:`scan_pad_offsets` moves the pad along a
ground direction (e.g. uprange along the ground track) and plans the minimum-propellant
descent to each offset with the drag scaled by each factor (e.g. 0.9, 1.0, 1.1: the
planner's drag against a truth it does not know); :func:`choose_pad_offset` takes the
offset with the least nominal propellant among those every factor reaches (and, with
``margin_steps``, whose neighbours in the scan are reached too: not at the edge of the
reachable set).  With the stage's aerodynamic table (``coefficients``: lift and off-axis
drag, as the convex law plans) the factor scales the table's C_D, not its C_L.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rlvstab.guidance.convex.scvx import plan_free_time

__all__ = ["OffsetResult", "scan_pad_offsets", "choose_pad_offset", "scaled_drag"]


@dataclass(frozen=True)
class OffsetResult:
    """Minimum-propellant plans to one pad offset.

    Attributes
    ----------
    offset_m : float
        Pad displacement along the scan direction, m.
    propellant_kg : dict
        ``{drag_factor: propellant (kg) or inf (unreachable)}``.
    t_flight_s : dict
        ``{drag_factor: time of flight (s) or nan}``.
    """

    offset_m: float
    propellant_kg: dict
    t_flight_s: dict

    @property
    def reachable(self) -> bool:
        """Every drag factor reaches this pad."""
        return all(math.isfinite(p) for p in self.propellant_kg.values())


def scaled_drag(coefficients, factor: float):
    """``(alpha_eff, mach) -> (factor C_D, C_L, x_cp)`` of an aerodynamic table."""
    def scaled(alpha_eff, mach):
        cd, cl, xcp = coefficients(alpha_eff, mach)
        return factor * cd, cl, xcp
    return scaled


def scan_pad_offsets(socp, r0_m, v0_mps, m0_kg, g_mps2, atmosphere, cd_of_mach, offsets_m,
                     direction=(1.0, 0.0, 0.0), drag_factors=(0.9, 1.0, 1.1),
                     t_bounds_s=(40.0, 160.0), n_scan: int = 7, n_refine: int = 6,
                     progress=None, coefficients=None) -> list:
    """Minimum-propellant descents to pads moved along ``direction`` by each offset.

    Parameters
    ----------
    socp : DescentSOCP
        The parametrised subproblem.
    r0_m, v0_mps, m0_kg
        Start state in the nominal pad's frame.
    g_mps2, atmosphere, cd_of_mach
        As for :func:`~rlvstab.guidance.convex.scvx.plan_descent`.
    offsets_m : sequence of float
        Pad displacements along ``direction``, m (positive: towards the start when
        ``direction`` points from the pad towards the stage's ground position).
    direction : array_like, shape (3,)
        Horizontal scan direction in the pad frame (normalised here).
    drag_factors : sequence of float
        Multipliers of the planner's C_D.
    progress : callable, optional
        ``progress(done, total)`` after each plan search.
    coefficients : callable, optional
        ``(alpha_eff, mach) -> (cd, cl, xcp)``: plan with the table's lift and drag (its
        C_D scaled by each factor); default: ``cd_of_mach`` only.

    Returns
    -------
    list of OffsetResult
    """
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    r0 = np.asarray(r0_m, dtype=float)
    out = []
    total, done = len(offsets_m) * len(drag_factors), 0
    for off in offsets_m:
        prop, tf = {}, {}
        # the pad moves by +off along d: the start, seen from it, moves by -off
        r = r0 - float(off) * d
        for k in drag_factors:
            coef = None if coefficients is None else scaled_drag(coefficients, k)
            plan, _ = plan_free_time(socp, r, v0_mps, m0_kg, g_mps2, atmosphere,
                                     lambda mach, k=k: k * cd_of_mach(mach),
                                     t_bounds_s=t_bounds_s, n_scan=n_scan, n_refine=n_refine,
                                     coefficients=coef)
            prop[float(k)] = plan.propellant_kg if plan is not None else math.inf
            tf[float(k)] = float(getattr(plan, "t_flight_s", math.nan)) if plan else math.nan
            done += 1
            if progress is not None:
                progress(done, total)
        out.append(OffsetResult(float(off), prop, tf))
    return out


def choose_pad_offset(results: list, nominal_factor: float = 1.0, margin_steps: int = 0):
    """The reachable offset (every drag factor) with the least nominal propellant.

    Parameters
    ----------
    results : list of OffsetResult
        A scan (any order).
    nominal_factor : float
        The drag factor whose propellant is minimised.
    margin_steps : int
        The chosen offset's ``margin_steps`` neighbours on each side in the scan (sorted by
        offset) are reachable too: the pad is not at the edge of the reachable set.

    Returns
    -------
    OffsetResult or None
        ``None`` when no scanned offset qualifies.
    """
    rs = sorted(results, key=lambda r: r.offset_m)
    k = int(margin_steps)
    ok = [r for i, r in enumerate(rs)
          if i - k >= 0 and i + k < len(rs) and all(q.reachable for q in rs[i - k:i + k + 1])]
    if not ok:
        return None
    return min(ok, key=lambda r: r.propellant_kg[float(nominal_factor)])
