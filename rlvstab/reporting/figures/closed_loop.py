"""Closed-loop DRL figures (Fig. 13): commanded vs actual attitude, every effector, modes.

Takes a :class:`~rlvstab.missions.results.MissionResult` of
:func:`rlvstab.missions.closed_loop.simulate_closed_loop` and returns ``(caption, Figure)``
pairs; matplotlib object API only (no pyplot), house style of
:mod:`rlvstab.reporting.figures`.
"""

from __future__ import annotations

import numpy as np

from rlvstab.control.allocation import Mode
from rlvstab.reporting.figures import styled
from rlvstab.reporting.figures.timehistory import time_history_panels

__all__ = ["mode_label", "actuator_limits", "figure_events", "closed_loop_figures",
           "GIMBAL_BAND_DEG"]


def mode_label(mode: Mode) -> str:
    """Reading name of an allocation mode (Table 3): ``FINS_THRUSTERS`` -> 'fins +
    thrusters', ``OPEN_LOOP`` -> 'open loop', ``TVC_FINS`` -> 'TVC + fins'."""
    words = Mode(mode).name.replace("OPEN_LOOP", "OPEN LOOP").split("_")
    return " + ".join(w if w == "TVC" else w.lower() for w in words)


def _deg_unwrapped(a):
    """Degrees, continuous through +-180 deg (no jump of 360 deg drawn across the axes)."""
    a = np.asarray(a, float)
    ok = np.isfinite(a)
    out = np.full(a.shape, np.nan)
    out[ok] = np.degrees(np.unwrap(a[ok]))
    return out


#: Half-width of the band around theta = +-90 deg where yaw and roll are not drawn, deg.
GIMBAL_BAND_DEG = 10.0


def _outside_gimbal_lock(theta_rad):
    """Mask of the times where the Euler yaw and roll are defined one by one: pitch farther
    than :data:`GIMBAL_BAND_DEG` from +-90 deg (at 90 deg only psi -+ phi is defined)."""
    return np.abs(np.cos(np.asarray(theta_rad, float))) > np.sin(np.radians(GIMBAL_BAND_DEG))


def _limit_lines(limit_deg):
    """Reference lines at +-limit, labelled once ("limit +-40 deg (vehicle file)")."""
    if limit_deg is None or not np.isfinite(limit_deg):
        return []
    return [(limit_deg, f"limit ±{limit_deg:g}° (vehicle file)"), (-limit_deg, None)]


def figure_events(tr) -> list:
    """``[(name, t_s)]`` of the events the closed-loop figures draw (dotted lines)."""
    keep = ("meco", "separation", "recovery_start", "terminal_start", "touchdown")
    return [(k, float(v)) for k, v in tr.events.items() if k in keep]


def _attitude(tr, ph, ev, limits):
    t = tr.time_s
    mode_ticks = [(int(m), f"{int(m)} {mode_label(m)}") for m in Mode]
    keep = _outside_gimbal_lock(tr["theta_rad"])
    keep_ref = _outside_gimbal_lock(tr["theta_ref_rad"])

    def masked(name, mask):
        return np.where(mask, _deg_unwrapped(tr[name]), np.nan)
    theta = _deg_unwrapped(tr["theta_rad"])

    def beside_theta(name):
        """A reference on the branch of the actual pitch (never drawn 360 deg away); the
        line breaks where it is 180 deg from the actual (a tumble), not joined across."""
        ref = theta + np.degrees(np.angle(np.exp(1j * (tr[name] - tr["theta_rad"]))))
        jump = np.abs(np.diff(ref, prepend=ref[:1])) > 180.0
        return np.where(jump, np.nan, ref)
    fig = time_history_panels([
        {"ylabel": "Pitch θ (deg)", "series": [
            (t, beside_theta("theta_ref_rad"), "guidance θ_ref", "--"),
            (t, beside_theta("theta_cmd_rad"), "shaped reference", ":"),
            (t, theta, "actual θ", None)],
         "hlines": [(90.0, "θ = 90° (vertical)")]},
        {"ylabel": "Yaw ψ (deg)", "series": [
            (t, masked("psi_ref_rad", keep_ref), "guidance ψ_ref", "--"),
            (t, masked("psi_rad", keep), "actual ψ", None)]},
        {"ylabel": "Roll φ (deg)", "series": [(t, masked("phi_rad", keep), "actual φ", None)]},
        {"ylabel": "Mode (-)", "series": [(t, tr["allocation_mode"].astype(float), None, None)],
         "yticks": mode_ticks, "ylim": (-0.5, len(Mode) - 0.5), "legend": False},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: commanded (guidance and shaped reference) and actual "
            "attitude relative to the launch pad (pitch continuous through ±180°, the "
            "references drawn within ±180° of it, broken where they are 180° away), and the "
            "Table 3 allocation mode. Yaw and roll are left out where the pitch is within "
            f"{GIMBAL_BAND_DEG:g}° of 90° (lift-off, touchdown): there the Euler angles are "
            "degenerate (gimbal lock, only ψ ∓ φ is defined); the body-axis pointing error "
            "of the next figure, which the controller works on, is defined at every time.",
            fig)


def _pointing(tr, ph, ev, limits):
    t, deg = tr.time_s, np.degrees
    fig = time_history_panels([
        {"ylabel": "Pointing error (deg)", "series": [
            (t, deg(np.hypot(tr["e_pitch_rad"], tr["e_yaw_rad"])), None, None)]},
        {"ylabel": "m_ctr (1/s²)", "series": [
            (t, tr["m_ctr_pitch"], "pitch", None), (t, tr["m_ctr_yaw"], "yaw", None)]},
        {"ylabel": "k_p (1/s²)", "series": [(t, tr["kp"], None, None)],
         "yscale": "log", "legend": False},
        {"ylabel": "α_eff (deg)", "series": [(t, deg(tr["alpha_eff_rad"]), None, None)],
         "hlines": [(90.0, "α_eff = 90° (broadside)")]},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: pointing error (angle between the body axis and the "
            "shaped reference), specific control moments of Eq. (51), scheduled "
            "proportional gain and effective angle of attack.", fig)


def _tvc(tr, ph, ev, limits):
    t, deg = tr.time_s, np.degrees
    fig = time_history_panels([
        {"ylabel": "β_TVC (deg)", "series": [
            (t, deg(tr["beta_tvc_y_rad"]), "β_TVC,y", None),
            (t, deg(tr["beta_tvc_z_rad"]), "β_TVC,z", None)],
         "hlines": _limit_lines(limits.get("tvc_deg"))},
        {"ylabel": "Thrust (kN)", "series": [(t, tr["thrust_n"] / 1e3, None, None)],
         "yscale": "log"},
    ], phases=ph, events=ev, panel_height_in=1.7)
    return ("Closed-loop DRL: TVC deflections (Eq. 21) and thrust.", fig)


def _tvc_ascent(tr, ph, ev, limits):
    t, deg = tr.time_s, np.degrees
    sep = tr.events["separation"]
    asc = t <= sep
    fig = time_history_panels([
        {"ylabel": "β_TVC (deg)", "series": [
            (t[asc], deg(tr["beta_tvc_y_rad"][asc]), "β_TVC,y", None),
            (t[asc], deg(tr["beta_tvc_z_rad"][asc]), "β_TVC,z", None)]},
        {"ylabel": "Pointing error (deg)", "series": [
            (t[asc], deg(np.hypot(tr["e_pitch_rad"][asc], tr["e_yaw_rad"][asc])), None,
             None)]},
    ], phases=[p for p in ph if p[1] < sep], events=[e for e in ev if e[1] <= sep],
        panel_height_in=1.7)
    return ("Closed-loop DRL, ascent: TVC deflections (mode 0, TVC only) and pointing "
            "error; the paper reports at most 2 deg of TVC.", fig)


def _fins(tr, ph, ev, limits):
    t, deg = tr.time_s, np.degrees
    lim = _limit_lines(limits.get("fin_deg"))
    fig = time_history_panels([
        {"ylabel": "Pitch fins (deg)", "series": [
            (t, deg(tr["beta_fin_1_rad"]), "β_fin,1 = β_fin,2", None)], "hlines": lim},
        {"ylabel": "Yaw fins (deg)", "series": [
            (t, deg(tr["beta_fin_3_rad"]), "β_fin,3", None),
            (t, deg(tr["beta_fin_4_rad"]), "β_fin,4", "--")], "hlines": lim},
        {"ylabel": "Fin 3 - fin 4 (deg)", "series": [
            (t, deg(tr["beta_fin_3_rad"] - tr["beta_fin_4_rad"]), None, None)]},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: fin deflections (Eqs. 28-29); fins 3 and 4 differ by the "
            "roll-rate damping term 2 k_phi p of Eq. (53).", fig)


def _thrusters(tr, ph, ev, limits):
    t, deg = tr.time_s, np.degrees
    cmd = limits.get("thruster_command")
    fig = time_history_panels([
        {"ylabel": "Thruster command (-)", "series": [
            (t, tr["beta_thr_y"], "β_thr,y", None),
            (t, tr["beta_thr_z"], "β_thr,z", None)],
         "hlines": ([(cmd, f"limit ±{cmd:g} (vehicle file)"), (-cmd, None)] if cmd else [])},
        {"ylabel": "Body rates (deg/s)", "series": [
            (t, deg(tr["p_radps"]), "p", None), (t, deg(tr["q_radps"]), "q", None),
            (t, deg(tr["r_radps"]), "r", None)]},
    ], phases=ph, events=ev, panel_height_in=1.7)
    return ("Closed-loop DRL: cold-gas thruster commands (Eq. 34, normalised) and "
            "body rates relative to the launch pad.", fig)


def actuator_limits(vehicle) -> dict:
    """The actuator limits the plots draw, from the vehicle file (the one source the
    allocation uses): ``{"tvc_deg", "fin_deg", "thruster_command"}`` (empty without a
    vehicle)."""
    if vehicle is None:
        return {}
    return {"tvc_deg": float(np.degrees(vehicle.engine.tvc_max_rad)),
            "fin_deg": float(np.degrees(vehicle.fins.max_deflection_rad)),
            "thruster_command": float(vehicle.thrusters.max_command)}


def _flight_limits(result, limits: dict) -> dict:
    """The limits drawn: those the flight's allocation used (``meta["allocation"]``, read
    from the vehicle), else the vehicle's (:func:`actuator_limits`)."""
    out = dict(limits or {})
    alloc = (getattr(result, "meta", None) or {}).get("allocation") or {}
    for key, name in (("tvc_max_rad", "tvc_deg"), ("fin_max_rad", "fin_deg")):
        if alloc.get(key) is not None:
            out[name] = float(np.degrees(alloc[key]))
    return out


@styled
def closed_loop_figures(result, limits: dict | None = None) -> list:
    """Figures of a closed-loop mission.

    Parameters
    ----------
    result : MissionResult
        Output of :func:`~rlvstab.missions.closed_loop.simulate_closed_loop` (needs the
        columns of :data:`~rlvstab.missions.closed_loop.CONTROL_COLUMNS`).
    limits : dict, optional
        :func:`actuator_limits` of the vehicle flown, drawn as reference lines.

    Returns
    -------
    list of (str, matplotlib.figure.Figure)
        Captions and figures: attitude tracking, pointing errors and control moments, TVC
        (whole flight and ascent to separation), fins, cold-gas thrusters; the TVC and fin
        panels draw the actuator limits (``meta["allocation"]``, read from the vehicle).
    """
    tr = result.trajectory
    ph, ev = tr.phases, figure_events(tr)
    lim = _flight_limits(result, limits)
    return [draw(tr, ph, ev, lim)
            for draw in (_attitude, _pointing, _tvc, _tvc_ascent, _fins, _thrusters)]
