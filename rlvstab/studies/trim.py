"""Trim studies on a flown mission: the report's trim cases at the paper's times and at
rlvstab's own re-ignition and maximum recovery Q-alpha (Figs. 15-16).  (The Q-alpha wind
sweep of Fig. 14 is :func:`rlvstab.analysis.trim_study.q_alpha_sweep` on the trajectory
columns.)

The analysis of one time is :func:`rlvstab.analysis.trim_study.run_trim`; this module picks
the times and collects the cases as typed results (:class:`TrimCase`, :class:`TrimStudy`,
``to_dict()`` for the report and JSON).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rlvstab.analysis.gain_study import trajectory_columns
from rlvstab.analysis.trim import signed_c_n
from rlvstab.analysis.trim_study import aero_callables, run_trim, trajectory_times
from rlvstab.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from numpy.typing import ArrayLike

    from rlvstab.analysis.trim import TrimAnalysis
    from rlvstab.config.schema import Vehicle
    from rlvstab.missions.results import MissionResult

__all__ = ["default_winds_mps", "TrimCase", "TrimStudy", "trim_at_times", "study_times",
           "trim_study"]


def default_winds_mps() -> np.ndarray:
    """The wind grid of the report and validation, -15 to 45 m/s by 5 m/s."""
    return np.arange(-15.0, 46.0, 5.0)


@dataclass
class TrimCase:
    """One trim analysis at one time, labelled (``rlvstab trim --corners`` at ``t_s``).

    ``source`` says whose time it is: ``"paper"`` (the paper's 288 s / 335 s, analysed on
    rlvstab's flight) or ``"rlvstab"`` (the re-ignition / max recovery Q-alpha found on
    rlvstab's own flight).
    """

    label: str
    analysis: TrimAnalysis
    source: str = "rlvstab"
    c_n: float = math.nan

    def moment_terms(self) -> dict:
        """The terms of Eq. (56) at the no-wind condition, m^3 (what explains the key
        points): the signed ``C_N`` at alpha0, the aerodynamic term
        ``S_ref (x_CP - x_CG) C_N``, the fin term's ``2 S_fin (x_fin - x_CG) C_fin_max`` and
        the TVC term's ``T/Q (x_CG - x_PVP)`` (per unit sine of the deflection)."""
        c = self.analysis.condition
        return {"c_n": self.c_n, "aero_m3": c.s_ref_m2 * (c.x_cp_m - c.x_cg_m) * self.c_n,
                "fin_m3": c.fin_coefficient_m3, "tvc_m3": c.tvc_coefficient_m3}

    def to_dict(self) -> dict:
        """``analysis.to_dict()`` with the label, the source, the fin/TVC ranges of the
        curves and the curves of the paper's two named corners (Fig. 16)."""
        an = self.analysis
        d = an.to_dict()
        d.update(label=self.label, source=self.source, moment_terms=self.moment_terms(),
                 fin_max_deg=math.degrees(float(an.curves.fin_grid_rad[-1])),
                 tvc_max_deg=math.degrees(float(an.curves.tvc_grid_rad[-1])),
                 corner_curves=[{"mu_alpha_scale": c.mu_alpha_scale,
                                 "mu_f_scale": c.mu_f_scale,
                                 "key_points": c.key_points.to_dict(),
                                 "curves": c.curves.to_list()}
                                for c in an.corners if c.label and c.curves is not None])
        return d


@dataclass
class TrimStudy:
    """Trim cases of one trajectory; ``skipped`` lists ``(label, reason)`` of the times
    where trim is impossible (Q ~ 0, outside the trajectory)."""

    cases: list = field(default_factory=list)
    skipped: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The report's ``trim`` mapping ``{"cases": [TrimCase.to_dict(), ...], "skipped"}``."""
        return {"cases": [c.to_dict() for c in self.cases],
                "skipped": [list(s) for s in self.skipped]}


def trim_at_times(vehicle: Vehicle, columns: dict, events: dict,
                  times: Sequence[tuple[str, float | None]], wind_mps: ArrayLike) -> list:
    """``[(label, TrimAnalysis or ConfigError)]``: :func:`run_trim` with corners at each
    ``(label, t_s)`` of ``times`` (``t_s`` None: skipped; an impossible trim: its error),
    with the vehicle file's fin and TVC limits as authorities."""
    out = []
    for label, t in times:
        if t is None:
            continue
        try:
            out.append((label, run_trim(vehicle, columns, events, t, wind_mps,
                                        corners=True)[0]))
        except ConfigError as exc:
            out.append((label, exc))
    return out


def study_times(columns: dict, events: dict, vehicle: Vehicle,
                paper_times: Mapping[str, float] | None = None) -> list:
    """``[(label, t_s, source)]``: the paper's trim times (if given) and rlvstab's own
    re-ignition and max recovery Q-alpha (:func:`trajectory_times`), labelled as such."""
    tt = trajectory_times(columns, events, vehicle)
    out = []
    names = {"reignition_s": "re-ignition", "max_recovery_q_alpha_s": "max recovery Q-alpha"}
    for key, name in names.items():
        if paper_times and key in paper_times:
            out.append((f"paper's {name} time ({paper_times[key]:g} s)",
                        float(paper_times[key]), "paper"))
    for key, name in names.items():
        t = tt[key]
        if t is not None:
            out.append((f"rlvstab {name} ({t:.1f} s)", float(t), "rlvstab"))
    return out


def trim_study(vehicle: Vehicle, mission_result: MissionResult,
               times_s: Sequence[float] | None = None,
               wind_mps: ArrayLike | None = None,
               paper_times: Mapping[str, float] | None = None) -> TrimStudy:
    """Trim with corners at the paper's times (``paper_times``, e.g. ``{"reignition_s": 288,
    "max_recovery_q_alpha_s": 335}``) and at the re-ignition and the maximum recovery
    Q-alpha found on the trajectory (or only at ``times_s``); a time where trim is
    impossible (Q ~ 0) is listed in ``skipped`` with the reason."""
    tr = mission_result.trajectory
    cols = trajectory_columns(tr)
    ev = dict(tr.events)
    w = default_winds_mps() if wind_mps is None else np.asarray(wind_mps, float)
    if times_s is None:
        times = study_times(cols, ev, vehicle, paper_times)
    else:
        times = [(f"t = {t:g} s", t, "rlvstab") for t in times_s]
    source = {label: src for label, _, src in times}
    study = TrimStudy()
    for label, an in trim_at_times(vehicle, cols, ev, [(lab, t) for lab, t, _ in times], w):
        if isinstance(an, ConfigError):
            study.skipped.append((label, str(an)))
            continue
        c = an.condition
        c_n = float(signed_c_n(aero_callables(vehicle, c), c.alpha0_rad, c.mach))
        study.cases.append(TrimCase(label, an, source[label], c_n))
    return study
