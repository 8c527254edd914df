"""Trim at one time of a trajectory (Eqs. 56-57, Figs. 14-16): the flight condition, the
trim analysis with the authorities checked against the vehicle, where the key points of
Fig. 15b lie in the (fin, TVC) plane, the figure panels and the Q-alpha wind sweep.

The physics is :mod:`rlvstab.analysis.trim` (closed forms, vectorised over the whole grid);
this module applies it to trajectory columns (:func:`rlvstab.analysis.gain_study.
trajectory_columns`).  Conventions: ``C_N`` from the aero table of the configuration flown
at ``t`` (Eq. 19) at the wind-perturbed angle of Eq. (57); ``x_CP`` is the simulated one at
``t`` (Eq. 56 as printed); the fin range of the curves is the vehicle's mechanical fin limit
(40 deg for the reference vehicle, the range of Fig. 15), the TVC range the gimbal limit
(15 deg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from rlvstab.errors import ConfigError
from rlvstab.units import DEG

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from rlvstab.analysis.trim import QAlphaSweep, TrimAnalysis
    from rlvstab.config.schema import Vehicle

__all__ = ["vehicle_limits_deg", "check_limits", "aero_callables", "DesignPointSettings",
           "KeyPointSettings", "key_point_settings",
           "design_point_settings", "saturated_samples", "transient_samples",
           "trajectory_times", "AT_TIMES", "time_at", "run_trim",
           "key_point_marks", "trim_plot_cases", "q_alpha_sweep"]


def vehicle_limits_deg(vehicle) -> tuple[float, float]:
    """The fin and TVC limits of the vehicle file (the one source of each), deg."""
    return (math.degrees(float(vehicle.fins.max_deflection_rad)),
            math.degrees(float(vehicle.engine.tvc_max_rad)))


def check_limits(vehicle, fin_max_deg: float | None = None, tvc_max_deg: float | None = None,
                 split_tvc_deg: float = 10.0) -> tuple[float, float]:
    """Authorities of the key points, checked against the vehicle's limits, deg.

    Parameters
    ----------
    fin_max_deg, tvc_max_deg : float, optional
        Authorities (``--fin-max``/``--tvc-max``); default: the vehicle file's limits.
    split_tvc_deg : float
        TVC deflection of the split point (2).

    Returns
    -------
    (float, float)
        ``(fin_max_deg, tvc_max_deg)``.

    Raises
    ------
    ConfigError
        ``--fin-max`` outside (0, fin limit], ``--tvc-max`` outside (0, gimbal limit],
        ``--split-tvc`` outside [0, --tvc-max].
    """
    fr, tr = vehicle_limits_deg(vehicle)
    fin_max_deg = fr if fin_max_deg is None else fin_max_deg
    tvc_max_deg = tr if tvc_max_deg is None else tvc_max_deg
    if not (math.isfinite(fin_max_deg) and 0 < fin_max_deg <= fr + 1e-9):
        raise ConfigError(f"fin authority must be in (0, {fr:g}] deg (the vehicle file's fin "
                          f"limit), got {fin_max_deg:g}", source="--fin-max",
                          value=fin_max_deg)
    if not (math.isfinite(tvc_max_deg) and 0 < tvc_max_deg <= tr + 1e-9):
        raise ConfigError(f"TVC authority must be in (0, {tr:g}] deg (the vehicle file's "
                          f"gimbal limit), got {tvc_max_deg:g}", source="--tvc-max",
                          value=tvc_max_deg)
    if not (math.isfinite(split_tvc_deg) and 0 <= split_tvc_deg <= tvc_max_deg + 1e-9):
        raise ConfigError(f"split TVC deflection must be in [0, {tvc_max_deg:g}] deg (the TVC "
                          f"authority), got {split_tvc_deg:g}", source="--split-tvc",
                          value=split_tvc_deg)
    return float(fin_max_deg), float(tvc_max_deg)


def aero_callables(vehicle, cond):
    """``c_n(alpha_eff, mach)`` of the configuration flown (Eq. 19)."""
    table = vehicle.aero.full_vehicle if cond.configuration == "full_vehicle" \
        else vehicle.aero.first_stage
    return table.c_n


#: Pitch-plane deflection columns checked for saturation: (column, "fin" or "tvc").
_DEFLECTIONS = (("beta_fin_1_rad", "fin"), ("beta_fin_2_rad", "fin"),
                ("beta_tvc_y_rad", "tvc"))


@dataclass(frozen=True)
class DesignPointSettings:
    """How the maximum recovery Q-alpha is found (``rlvstab/data/analysis/trim.toml``).

    Parameters
    ----------
    settle_s : float
        Seconds ignored after re-ignition and after each allocation-mode switch.
    smooth_s : float
        Running-median window of Q-alpha, s.
    rate_max_radps : float
        Body pitch/yaw rate above which the flight is a manoeuvre, not a trim, rad/s.
    limit_fraction : float
        Fraction of a vehicle limit from which a deflection counts as saturated.
    """

    settle_s: float
    smooth_s: float
    rate_max_radps: float
    limit_fraction: float


def design_point_settings() -> DesignPointSettings:
    """The ``[design_point]`` table of ``rlvstab/data/analysis/trim.toml`` (SI)."""
    d = _trim_file()["design_point"]
    return DesignPointSettings(settle_s=float(d["settle_s"]), smooth_s=float(d["smooth_s"]),
                               rate_max_radps=math.radians(float(d["rate_max_deg_s"])),
                               limit_fraction=float(d["limit_fraction"]))


@dataclass(frozen=True)
class KeyPointSettings:
    """Wind search of the key points (``[key_points]`` of ``rlvstab/data/analysis/trim.toml``).

    Parameters
    ----------
    wind_search_max_mps : float
        Largest wind magnitude searched, m/s (a key point there is a limit, not a result).
    wind_step_mps : float
        Scan step before the bisection, m/s.
    """

    wind_search_max_mps: float
    wind_step_mps: float


def _trim_file() -> dict:
    import tomllib
    from importlib import resources

    path = resources.files("rlvstab") / "data" / "analysis" / "trim.toml"
    return tomllib.loads(path.read_text(encoding="utf-8"))


def key_point_settings() -> KeyPointSettings:
    """The ``[key_points]`` table of ``rlvstab/data/analysis/trim.toml`` (m/s)."""
    d = _trim_file()["key_points"]
    return KeyPointSettings(wind_search_max_mps=float(d["wind_search_max_mps"]),
                            wind_step_mps=float(d["wind_step_mps"]))


def saturated_samples(columns: dict, vehicle, limit_fraction: float = 0.999
                      ) -> np.ndarray | None:
    """True where a pitch fin or the pitch TVC is at ``limit_fraction`` of the vehicle's
    limit or beyond (None if the trajectory has no deflection columns, e.g. perfect
    attitude)."""
    fin, tvc = (float(vehicle.fins.max_deflection_rad), float(vehicle.engine.tvc_max_rad))
    out = None
    for name, kind in _DEFLECTIONS:
        if name in columns:
            lim = fin if kind == "fin" else tvc
            hit = np.abs(np.asarray(columns[name], float)) >= lim * limit_fraction
            out = hit if out is None else (out | hit)
    return out


def transient_samples(columns: dict, vehicle=None,
                      settings: DesignPointSettings | None = None) -> np.ndarray | None:
    """True where the flight is not in trim: a body pitch or yaw rate above
    ``rate_max`` (a manoeuvre) or, with the ``vehicle``, an actuator at its limit (None
    when the trajectory has neither rate nor deflection columns)."""
    s = settings or design_point_settings()
    out = saturated_samples(columns, vehicle, s.limit_fraction) if vehicle is not None \
        else None
    for name in ("q_radps", "r_radps"):
        if name in columns:
            fast = np.abs(np.asarray(columns[name], float)) > s.rate_max_radps
            out = fast if out is None else (out | fast)
    return out


def trajectory_times(columns: dict, events: dict, vehicle=None) -> dict:
    """Re-ignition and max recovery Q-alpha times (:func:`default_trim_times` with the
    settings of ``rlvstab/data/analysis/trim.toml``: after the first seconds of the burn and
    of each allocation mode, away from manoeuvres and, with the ``vehicle``, from actuator
    saturation, on the median-smoothed Q-alpha)."""
    from rlvstab.analysis.effectiveness import q_alpha
    from rlvstab.analysis.trim import default_trim_times

    s = design_point_settings()
    qa = q_alpha(columns["q_pa"], columns["alpha_eff_rad"])
    return default_trim_times(columns["t_s"], qa, columns["thrust_n"], events,
                              mode=columns.get("allocation_mode"),
                              transient=transient_samples(columns, vehicle, s),
                              settle_s=s.settle_s, smooth_s=s.smooth_s)


#: ``--at`` names -> keys of :func:`trajectory_times`.
AT_TIMES = {"reignition": "reignition_s", "max-qalpha": "max_recovery_q_alpha_s"}


def time_at(name: str, columns: dict, events: dict, vehicle) -> float:
    """The time named by ``--at`` (``reignition`` or ``max-qalpha``) on a trajectory, s.

    Raises
    ------
    ConfigError
        Unknown name, or the trajectory has no such time (no recovery burn).
    """
    if name not in AT_TIMES:
        raise ConfigError(f"unknown time {name!r}; allowed: {', '.join(AT_TIMES)}",
                          source="--at", value=name)
    t = trajectory_times(columns, events, vehicle)[AT_TIMES[name]]
    if t is None:
        raise ConfigError("the trajectory has no recovery burn to take this time from; give "
                          "--t explicitly", source="--at", value=name)
    return float(t)


def run_trim(vehicle: Vehicle, columns: dict, events: dict, t_s: float, wind_mps: ArrayLike,
             fin_max_deg: float | None = None, tvc_max_deg: float | None = None,
             split_tvc_deg: float = 10.0, corners: bool = False,
             source: str = "--t") -> tuple[TrimAnalysis, Any]:
    """Condition at ``t_s`` and :func:`~rlvstab.analysis.trim.analyse_trim` on it; the
    curves span the vehicle's fin and TVC limits, the key points use the authorities
    (default: the same limits).

    Returns
    -------
    (TrimAnalysis, c_n callable)
    """
    from rlvstab.analysis.trim import analyse_trim, condition_at

    fin_max_deg, tvc_max_deg = check_limits(vehicle, fin_max_deg, tvc_max_deg, split_tvc_deg)
    fr, tr = vehicle_limits_deg(vehicle)
    cond = condition_at(columns, float(t_s), vehicle, source=source)
    c_n = aero_callables(vehicle, cond)
    search = key_point_settings()
    an = analyse_trim(cond, c_n, wind_mps, fin_max_rad=fin_max_deg * DEG,
                      tvc_max_rad=tvc_max_deg * DEG, split_tvc_rad=split_tvc_deg * DEG,
                      fin_range_rad=fr * DEG, tvc_range_rad=tr * DEG, corners=corners,
                      wind_search_max_mps=search.wind_search_max_mps,
                      wind_step_mps=search.wind_step_mps)
    return an, c_n


def key_point_marks(cond, c_n, kp) -> list:
    """Where the key points lie in the (fin, TVC) plane, degrees: ``[(label, fin, tvc)]``.

    (1) ``(fin_only, 0)``; (2) ``(split_fin, split_tvc)``; (3) the fin deflection trimming the
    limiting wind with no TVC; (4) the TVC deflection trimming the limiting wind with the fins
    at (2); (5) the corner of the authority box trimming the limiting wind.  Points that are
    not trimmable are left out.
    """
    from rlvstab.analysis.trim import fin_for_tvc, trim_residual, tvc_for_fin

    out = []
    if math.isfinite(kp.fin_only_no_wind_rad):
        out.append(("1", math.degrees(kp.fin_only_no_wind_rad), 0.0))
    if math.isfinite(kp.split_fin_rad):
        out.append(("2", math.degrees(kp.split_fin_rad), math.degrees(kp.split_tvc_rad)))

    def limiting(pos, neg):
        if not (math.isfinite(pos) and math.isfinite(neg)):
            return math.nan
        return pos if pos <= neg else -neg

    w3 = limiting(kp.max_wind_fins_only_pos_mps, kp.max_wind_fins_only_neg_mps)
    if math.isfinite(w3) and abs(w3) < kp.wind_search_max_mps:
        f = float(fin_for_tvc(cond, c_n, 0.0, w3, kp.fin_max_rad * (1 + 1e-9)))
        if math.isfinite(f):
            out.append((f"3: {abs(w3):.1f} m/s", math.degrees(f), 0.0))
    w4 = limiting(kp.max_wind_fixed_fin_tvc_pos_mps, kp.max_wind_fixed_fin_tvc_neg_mps)
    if math.isfinite(w4) and math.isfinite(kp.split_fin_rad) and abs(w4) < kp.wind_search_max_mps:
        tv = float(tvc_for_fin(cond, c_n, kp.split_fin_rad, w4, kp.tvc_max_rad * (1 + 1e-9)))
        if math.isfinite(tv):
            out.append((f"4: {abs(w4):.1f} m/s", math.degrees(kp.split_fin_rad),
                        math.degrees(tv)))
    w5 = limiting(kp.max_wind_both_pos_mps, kp.max_wind_both_neg_mps)
    if math.isfinite(w5) and abs(w5) < kp.wind_search_max_mps:
        fm, tm = kp.fin_max_rad, kp.tvc_max_rad
        corners = [(sf * fm, st * tm) for sf in (1, -1) for st in (1, -1)]
        res = [abs(float(trim_residual(cond, c_n, f, tv, w5))) for f, tv in corners]
        f, tv = corners[int(np.argmin(res))]
        out.append((f"5: {abs(w5):.1f} m/s", math.degrees(f), math.degrees(tv)))
    return out


def trim_plot_cases(an, c_n) -> list:
    """Panels for :func:`rlvstab.reporting.figures.trim.trim_figure`: the nominal case and,
    with corners, the paper's two named corner cases (Figs. 15b, 16a, 16b)."""
    kp = an.key_points
    cases = [{"title": f"nominal, t = {an.condition.t_s:.1f} s",
              "curves": an.curves.to_list(), "marks": key_point_marks(an.condition, c_n, kp),
              "fin_max_deg": math.degrees(kp.fin_max_rad),
              "tvc_max_deg": math.degrees(kp.tvc_max_rad),
              "fin_range_deg": math.degrees(an.curves.fin_grid_rad[-1]),
              "tvc_range_deg": math.degrees(an.curves.tvc_grid_rad[-1])}]
    for c in an.corners:
        if not c.label or c.curves is None:
            continue
        cond = an.condition.scaled(c.mu_alpha_scale, c.mu_f_scale)
        cases.append({"title": c.label, "curves": c.curves.to_list(),
                      "marks": key_point_marks(cond, c_n, c.key_points),
                      "fin_max_deg": math.degrees(c.key_points.fin_max_rad),
                      "tvc_max_deg": math.degrees(c.key_points.tvc_max_rad),
                      "fin_range_deg": cases[0]["fin_range_deg"],
                      "tvc_range_deg": cases[0]["tvc_range_deg"]})
    return cases


def q_alpha_sweep(columns: dict, events: dict, wind_mps: ArrayLike,
                  vehicle=None) -> QAlphaSweep:
    """Q-alpha histories under the wind grid (Fig. 14) on trajectory columns, launch and
    recovery split at the separation (the launch phase ends there; else the apogee, else the
    end of the trajectory); the peaks leave out the transients of
    :func:`transient_samples` (manoeuvres and, with the ``vehicle``, actuator saturation),
    as the design point does."""
    from rlvstab.analysis.trim import q_alpha_wind_sweep

    split = events.get("separation", events.get("apogee", float(columns["t_s"][-1])))
    return q_alpha_wind_sweep(columns["t_s"], columns["q_pa"], columns["alpha_rad"],
                              columns["speed_air_mps"], wind_mps, split,
                              columns.get("beta_rad", 0.0),
                              exclude=transient_samples(columns, vehicle))
