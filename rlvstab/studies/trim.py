"""Trim studies on a flown mission: the report's trim cases at the re-ignition and the
maximum recovery Q-alpha (Figs. 15-16).  (The Q-alpha wind sweep of Fig. 14 is
:func:`rlvstab.analysis.trim_study.q_alpha_sweep` on the trajectory columns.)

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
from rlvstab.analysis.trim_study import run_trim, trajectory_times
from rlvstab.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from numpy.typing import ArrayLike

    from rlvstab.analysis.trim import TrimAnalysis
    from rlvstab.config.schema import Vehicle
    from rlvstab.missions.results import MissionResult

__all__ = ["default_winds_mps", "TrimCase", "TrimStudy", "trim_at_times", "trim_study"]


def default_winds_mps() -> np.ndarray:
    """The wind grid of the report and validation, -15 to 45 m/s by 5 m/s."""
    return np.arange(-15.0, 46.0, 5.0)


@dataclass
class TrimCase:
    """One trim analysis at one time, labelled (``rlvstab trim --corners`` at ``t_s``)."""

    label: str
    analysis: TrimAnalysis

    def to_dict(self) -> dict:
        """``analysis.to_dict()`` with the label, the fin/TVC ranges of the curves and the
        curves of the paper's two named corners (Fig. 16)."""
        an = self.analysis
        d = an.to_dict()
        d.update(label=self.label, fin_max_deg=math.degrees(float(an.curves.fin_grid_rad[-1])),
                 tvc_max_deg=math.degrees(float(an.curves.tvc_grid_rad[-1])),
                 corner_curves=[{"mu_alpha_scale": c.mu_alpha_scale,
                                 "mu_f_scale": c.mu_f_scale,
                                 "key_points": c.key_points.to_dict(),
                                 "curves": c.curves.to_list()}
                                for c in an.corners if c.label and c.curves is not None])
        return d


@dataclass
class TrimStudy:
    """Trim cases of one trajectory (the times where trim is impossible are left out)."""

    cases: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """The report's ``trim`` mapping ``{"cases": [TrimCase.to_dict(), ...]}``."""
        return {"cases": [c.to_dict() for c in self.cases]}


def trim_at_times(vehicle: Vehicle, columns: dict, events: dict,
                  times: Sequence[tuple[str, float | None]], wind_mps: ArrayLike) -> list:
    """``[(label, TrimAnalysis or ConfigError)]``: :func:`run_trim` with corners at each
    ``(label, t_s)`` of ``times`` (``t_s`` None: skipped; an impossible trim: its error)."""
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


def trim_study(vehicle: Vehicle, mission_result: MissionResult,
               times_s: Sequence[float] | None = None,
               wind_mps: ArrayLike | None = None) -> TrimStudy:
    """Trim with corners at the re-ignition and the maximum recovery Q-alpha found on the
    trajectory (or at ``times_s``); a time where trim is impossible (Q ~ 0) is skipped."""
    tr = mission_result.trajectory
    cols = trajectory_columns(tr)
    ev = dict(tr.events)
    w = default_winds_mps() if wind_mps is None else np.asarray(wind_mps, float)
    if times_s is None:
        tt = trajectory_times(cols, ev)
        times = [("re-ignition", tt["reignition_s"]),
                 ("max recovery Q-alpha", tt["max_recovery_q_alpha_s"])]
    else:
        times = [(f"t = {t:g} s", t) for t in times_s]
    cases = [TrimCase(label, an) for label, an in trim_at_times(vehicle, cols, ev, times, w)
             if not isinstance(an, ConfigError)]
    return TrimStudy(cases)
