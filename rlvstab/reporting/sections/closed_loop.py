"""Closed-loop section (paper Fig. 13, Table 3): the mission flown with the attitude
dynamics, PD control and allocation in the loop."""

from __future__ import annotations

import math

import numpy as np

from rlvstab.control.allocation import Mode
from rlvstab.reporting.figures.closed_loop import actuator_limits, mode_label
from rlvstab.reporting.model import Cell, Section
from rlvstab.reporting.sections.common import (DEG, add_figure, column, event_caption,
                                               landed_cell,
                                               landing_caption, landing_cells, num, prefixed,
                                               start)
from rlvstab.reporting.sections.trajectories import flight_panels_xy
from rlvstab.validation import paper

__all__ = ["MODE_LABELS", "closed_loop_section"]

#: Allocation mode number (the trajectory's ``allocation_mode``, :class:`Mode`) -> name.
MODE_LABELS = {int(m): mode_label(m) for m in Mode}

#: Control indicators of the closed loop shown beside the paper's (key, label, unit).
_CONTROL_FACTS = (("tvc_peak_recovery_deg", "Peak TVC deflection during recovery", "deg"),
                  ("fin_peak_deg", "Peak fin deflection", "deg"),
                  ("thruster_peak", "Peak thruster command", "-"),
                  ("pointing_error_peak_ascent_deg", "Peak attitude error, ascent", "deg"),
                  ("pointing_error_peak_recovery_deg", "Peak attitude error, recovery",
                   "deg"))


def _specific_figures(sec: Section, result, vehicle=None) -> None:
    """The figures of :mod:`rlvstab.reporting.figures.closed_loop` (attitude tracking,
    pointing errors, control moments, every effector, modes)."""
    from rlvstab.reporting.figures import EmptyFigureError, fig_to_svg
    from rlvstab.reporting.figures.closed_loop import closed_loop_figures
    try:
        figs = closed_loop_figures(result, actuator_limits(vehicle))
    except EmptyFigureError as exc:
        sec.fail(f"figure not drawn: {exc}")
        return
    from rlvstab.reporting.figures.closed_loop import figure_events
    events = event_caption(figure_events(result.trajectory))
    for i, (caption, fig) in enumerate(figs):
        sec.figure(caption + events, fig_to_svg(fig), key=f"cl-specific-{i}")


def _max_recovery_q_alpha_time(traj, vehicle):
    """The max recovery Q-alpha design point of the trim section
    (:func:`rlvstab.analysis.trim_study.trajectory_times`: smoothed, away from transients
    and saturation), or None when the trajectory lacks its columns."""
    from rlvstab.analysis.gain_study import trajectory_columns
    from rlvstab.analysis.trim_study import trajectory_times
    try:
        t = trajectory_times(trajectory_columns(traj), dict(traj.events), vehicle)
    except (KeyError, ValueError, TypeError):
        return None
    return t.get("max_recovery_q_alpha_s")


def _fin_at_max_recovery_q_alpha(traj, meco_s: float, vehicle=None):
    """(t, largest |fin deflection| in deg) at the max recovery Q·alpha design point (the
    trim section's), else at the largest Q·alpha after MECO; None without fins."""
    qa = column(traj, "q_alpha_pa_rad")
    fins = prefixed(traj, "beta_fin_", "_rad")
    if qa is None or not fins:
        return None
    t = np.asarray(traj.time_s, float)
    t_star = _max_recovery_q_alpha_time(traj, vehicle)
    if t_star is not None and math.isfinite(t_star):
        i = int(np.argmin(np.abs(t - t_star)))
    else:
        after = np.where(t > (meco_s if math.isfinite(meco_s) else -np.inf), qa, np.nan)
        if not np.isfinite(after).any():
            return None
        i = int(np.nanargmax(after))
    return float(t[i]), max(abs(float(v[i])) for v in fins.values()) * DEG


def report_flags() -> dict:
    """The thresholds of ``rlvstab/data/report/flags.toml`` (saturation fraction,
    attitude-error bound)."""
    import tomllib
    from importlib import resources
    text = (resources.files("rlvstab") / "data" / "report" / "flags.toml").read_text("utf-8")
    return tomllib.loads(text)


def _limit_of(key: str, limits: dict):
    """The actuator limit that bounds control indicator ``key`` (None: none)."""
    if key.startswith("tvc_"):
        return limits.get("tvc_deg")
    if key.startswith("fin_"):
        return limits.get("fin_deg")
    if key.startswith("thruster_"):
        return limits.get("thruster_command")
    return None


def _judged(key: str, value: float, limits: dict, flags: dict) -> Cell:
    """A control indicator, marked 'warn' at its actuator limit (saturation) or, for an
    attitude error, above the tracking bound."""
    lim = _limit_of(key, limits)
    if lim and math.isfinite(value) and abs(value) >= flags["saturation_fraction"] * lim:
        return Cell(f"{value:.3g} (at limit {lim:g})", "warn")
    if key.startswith("pointing_error") and value > flags["attitude_error_max_deg"]:
        return Cell(f"{value:.3g} (> {flags['attitude_error_max_deg']:g})", "warn")
    return Cell(float(f"{value:.3g}"))


def _facts_table(sec: Section, result, limits: dict, vehicle=None) -> None:
    ind = result.indicators
    ctl = ind.get("control") or {}
    flags = report_flags()
    facts = []
    if ctl.get("tvc_peak_ascent_deg") is not None:
        facts.append(["Peak TVC deflection during ascent", "deg",
                      _judged("tvc_peak_ascent_deg", num(ctl["tvc_peak_ascent_deg"]), limits,
                              flags),
                      f"{paper.CLOSED_LOOP['tvc_peak_ascent_deg']:g} (max)"])
    fin = _fin_at_max_recovery_q_alpha(result.trajectory,
                                       num((ind.get("events") or {}).get("meco_s")), vehicle)
    if fin is not None:
        facts.append([f"Fin deflection at max recovery Qα (t = {fin[0]:.1f} s)", "deg",
                      _judged("fin_at_max_q_alpha", fin[1], limits, flags),
                      f"about {paper.CLOSED_LOOP['fin_at_max_recovery_q_alpha_deg']:g}"])
    facts += [[lab, unit, _judged(k, num(ctl[k]), limits, flags), "–"]
              for k, lab, unit in _CONTROL_FACTS if ctl.get(k) is not None]
    if facts:
        sec.table("Closed-loop key numbers beside the paper's; marked: an actuator at its "
                  "limit (the vehicle file's) or an attitude error above "
                  f"{flags['attitude_error_max_deg']:g}° (data/report/flags.toml).",
                  ["Quantity", "Unit", "rlvstab", "Paper"], facts, key="cl-facts")


#: Flight-quality rows (indicator of ``indicators["control"]["quality"]``, label, unit, its
#: bound in ``[quality]`` of data/report/flags.toml or None: shown, not judged).
_QUALITY_ROWS = (
    ("off_base_first_q_deg", "Largest angle off base first while Q > 2 kPa", "deg",
     "off_base_first_q_max_deg"),
    ("off_base_first_airspeed_deg", "Largest angle off base first above 30 m/s airspeed",
     "deg", "off_base_first_airspeed_max_deg"),
    ("at_limit_pct", "Fins or TVC at their mechanical limits (recovery)", "%",
     "at_limit_max_pct"),
    ("primary_at_authority_pct", "Primary effector at its Table-3 authority (recovery)", "%",
     None),
    ("saturated_pct", "No moment left in a channel (primary and secondary at limit)", "%",
     "saturated_max_pct"),
    ("limit_reversals", "Limit-to-opposite-limit reversals within 1 s", "-",
     "limit_reversals_max"),
    ("touchdown_tilt_deg", "Tilt from the pad's vertical at touchdown", "deg",
     "touchdown_tilt_max_deg"),
    ("touchdown_rate_dps", "Pitch/yaw body rate at touchdown", "deg/s",
     "touchdown_rate_max_dps"),
)


def _quality_table(sec: Section, result) -> None:
    """What a GNC engineer checks before signing the recovery (base first, actuators off
    their limits, allocation margin, touchdown attitude), each against its bound."""
    quality = (result.indicators.get("control") or {}).get("quality") or {}
    bounds = report_flags().get("quality", {})
    rows = []
    for key, label, unit, bound_key in _QUALITY_ROWS:
        if quality.get(key) is None:
            continue
        value = num(quality[key])
        bound = bounds.get(bound_key) if bound_key else None
        if bound is None:
            rows.append([label, unit, Cell(float(f"{value:.3g}")), "–"])
            continue
        over = math.isfinite(value) and value > bound
        rows.append([label, unit, Cell(float(f"{value:.3g}"), "warn" if over else "pass"),
                     f"≤ {bound:g}"])
    if rows:
        sec.table("Closed-loop flight quality: the recovery flown base first, the actuators "
                  "off their limits and the touchdown attitude, each against its bound "
                  "(marked when above it; data/report/flags.toml, [quality]).  The primary "
                  "effector at its Table-3 authority is not a fault: Eq. (55) passes the "
                  "rest of the demand to the secondary.",
                  ["Quantity", "Unit", "rlvstab", "Bound"], rows, key="cl-quality")


def _mode_table(sec: Section, result) -> None:
    seq = (result.indicators.get("control") or {}).get("mode_sequence") or []
    if not seq:
        return
    t_end = float(np.asarray(result.trajectory.time_s, float)[-1])
    ends = [float(m["t_s"]) for m in seq[1:]] + [t_end]
    rows = [[int(m["code"]), MODE_LABELS.get(int(m["code"]), "?"), float(m["t_s"]), b,
             b - float(m["t_s"])] for m, b in zip(seq, ends)]
    sec.table("Allocation mode sequence (Table 3 order: TVC, open loop, fins with "
              "thrusters, thrusters, then fins with TVC or TVC with fins).",
              ["Mode", "Primary / secondary", "From t (s)", "To t (s)", "Duration (s)"],
              rows, key="cl-modes-t")


def closed_loop_section(result, mission=None, vehicle=None) -> Section | None:
    """Closed-loop 6-DOF flight (Fig. 13): landing against the mission's criteria, flight
    envelope, attitude tracking and effectors, key numbers, mode sequence (Table 3).

    Parameters
    ----------
    result : MissionResult or Failure or None
        Closed-loop flight with the control columns and ``indicators["control"]``.
    mission : MissionConfig, optional
        The mission flown: its ``[landing]`` criteria judge the touchdown.
    vehicle : Vehicle, optional
        The vehicle flown: its actuator limits are drawn on the actuator plots.
    """
    from rlvstab.reporting.figures.xy import xy_panels
    sec = start("closed_loop", "Closed-loop DRL", result)
    if sec is None or sec.status == "failed":
        return sec
    ind = result.indicators
    rec = ind.get("recovery") or {}
    sec.paragraph("The DRL mission with the attitude dynamics integrated (Eq. 8), the PD "
                  "controller with the scheduled gains and the control allocation of "
                  "Eqs. 54-55 in the loop.")
    if rec:
        sec.table("Closed-loop DRL touchdown against the landing criteria.",
                  ["Case", "|v_z| (m/s)", "|v_xy| (m/s)", "|r_xy| (m)", "Margin (%)", "Result"],
                  [["DRL, closed loop"] + landing_cells(rec, mission) + [landed_cell(ind)]],
                  notes=[landing_caption([mission])] if mission is not None else (),
                  key="cl-landing")
    pxy = flight_panels_xy(result.trajectory, use_phases=False)
    if pxy:
        add_figure(sec, "Closed-loop DRL: velocity components against altitude, aerothermal "
                   "loads against Mach number (cf. paper Fig. 13, left).",
                   lambda: xy_panels(pxy, ncols=2, height_in=2.9), key="cl-xy")
    _specific_figures(sec, result, vehicle)
    _facts_table(sec, result, actuator_limits(vehicle), vehicle)
    _quality_table(sec, result)
    _mode_table(sec, result)
    return sec
