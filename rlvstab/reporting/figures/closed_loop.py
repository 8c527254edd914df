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

__all__ = ["mode_label", "closed_loop_figures"]


def mode_label(mode: Mode) -> str:
    """Reading name of an allocation mode (Table 3): ``FINS_THRUSTERS`` -> 'fins +
    thrusters', ``OPEN_LOOP`` -> 'open loop', ``TVC_FINS`` -> 'TVC + fins'."""
    words = Mode(mode).name.replace("OPEN_LOOP", "OPEN LOOP").split("_")
    return " + ".join(w if w == "TVC" else w.lower() for w in words)


def _deg_wrapped(a):
    """Degrees in (-180, 180]."""
    return np.degrees(np.angle(np.exp(1j * np.asarray(a, float))))


def _events(tr):
    keep = ("meco", "separation", "recovery_start", "terminal_start", "touchdown")
    return [(k, v) for k, v in tr.events.items() if k in keep]


def _attitude(tr, ph, ev):
    t = tr.time_s
    mode_ticks = [(int(m), f"{int(m)} {mode_label(m)}") for m in Mode]
    fig = time_history_panels([
        {"ylabel": "Pitch (deg)", "series": [
            (t, _deg_wrapped(tr["theta_ref_rad"]), "guidance theta_ref", "--"),
            (t, _deg_wrapped(tr["theta_cmd_rad"]), "shaped reference", ":"),
            (t, _deg_wrapped(tr["theta_rad"]), "actual theta", None)]},
        {"ylabel": "Yaw (deg)", "series": [
            (t, _deg_wrapped(tr["psi_ref_rad"]), "guidance psi_ref", "--"),
            (t, _deg_wrapped(tr["psi_rad"]), "actual psi", None)]},
        {"ylabel": "Roll (deg)", "series": [
            (t, _deg_wrapped(tr["phi_rad"]), "actual phi", None)]},
        {"ylabel": "Mode (-)", "series": [(t, tr["allocation_mode"].astype(float), None, None)],
         "yticks": mode_ticks, "ylim": (-0.5, len(Mode) - 0.5)},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: commanded (guidance and shaped reference) and actual "
            "attitude relative to the launch pad, and the Table 3 allocation mode. "
            "Near theta = 90 deg (lift-off, touchdown) yaw and roll are individually "
            "degenerate (gimbal lock of the Euler angles); the controller works on the "
            "body-axis pointing error, which is not.", fig)


def _pointing(tr, ph, ev):
    t, deg = tr.time_s, np.degrees
    fig = time_history_panels([
        {"ylabel": "Pointing error (deg)", "series": [
            (t, deg(np.hypot(tr["e_pitch_rad"], tr["e_yaw_rad"])), None, None)]},
        {"ylabel": "m_ctr (1/s^2)", "series": [
            (t, tr["m_ctr_pitch"], "pitch", None), (t, tr["m_ctr_yaw"], "yaw", None)]},
        {"ylabel": "k_p (1/s^2)", "series": [(t, tr["kp"], None, None)],
         "yscale": "log"},
        {"ylabel": "Alpha_eff (deg)", "series": [(t, deg(tr["alpha_eff_rad"]), None, None)],
         "hlines": [(90.0, None)]},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: pointing error (angle between the body axis and the "
            "shaped reference), specific control moments of Eq. (51), scheduled "
            "proportional gain and effective angle of attack.", fig)


def _limit_lines(lim_rad):
    """Dashed lines at the actuator limit (the vehicle file's, through the allocation)."""
    if lim_rad is None:
        return []
    d = float(np.degrees(lim_rad))
    return [(d, f"limit ±{d:g}°"), (-d, None)]


def _tvc(tr, ph, ev, lim=None):
    t, deg = tr.time_s, np.degrees
    fig = time_history_panels([
        {"ylabel": "beta_TVC (deg)", "series": [
            (t, deg(tr["beta_tvc_y_rad"]), "beta_TVC,y", None),
            (t, deg(tr["beta_tvc_z_rad"]), "beta_TVC,z", None)],
         "hlines": _limit_lines((lim or {}).get("tvc_max_rad"))},
        {"ylabel": "Thrust (kN)", "series": [(t, tr["thrust_n"] / 1e3, None, None)],
         "yscale": "log"},
    ], phases=ph, events=ev, panel_height_in=1.7)
    return ("Closed-loop DRL: TVC deflections (Eq. 21) and thrust.", fig)


def _tvc_ascent(tr, ph, ev):
    t, deg = tr.time_s, np.degrees
    sep = tr.events["separation"]
    asc = t <= sep
    fig = time_history_panels([
        {"ylabel": "beta_TVC (deg)", "series": [
            (t[asc], deg(tr["beta_tvc_y_rad"][asc]), "beta_TVC,y", None),
            (t[asc], deg(tr["beta_tvc_z_rad"][asc]), "beta_TVC,z", None)]},
        {"ylabel": "Pointing error (deg)", "series": [
            (t[asc], deg(np.hypot(tr["e_pitch_rad"][asc], tr["e_yaw_rad"][asc])), None,
             None)]},
    ], phases=[p for p in ph if p[1] < sep], events=[e for e in ev if e[1] <= sep],
        panel_height_in=1.7)
    return ("Closed-loop DRL, ascent: TVC deflections (mode 0, TVC only) and pointing "
            "error; the paper reports at most 2 deg of TVC.", fig)


def _fins(tr, ph, ev, lim=None):
    t, deg = tr.time_s, np.degrees
    fin_lim = _limit_lines((lim or {}).get("fin_max_rad"))
    fig = time_history_panels([
        {"ylabel": "Pitch fins (deg)", "series": [
            (t, deg(tr["beta_fin_1_rad"]), "beta_fin,1 = beta_fin,2", None)],
         "hlines": fin_lim},
        {"ylabel": "Yaw fins (deg)", "series": [
            (t, deg(tr["beta_fin_3_rad"]), "beta_fin,3", None),
            (t, deg(tr["beta_fin_4_rad"]), "beta_fin,4", "--")], "hlines": fin_lim},
        {"ylabel": "Fin 3 - fin 4 (deg)", "series": [
            (t, deg(tr["beta_fin_3_rad"] - tr["beta_fin_4_rad"]), None, None)]},
    ], phases=ph, events=ev, panel_height_in=1.5)
    return ("Closed-loop DRL: fin deflections (Eqs. 28-29); fins 3 and 4 differ by the "
            "roll-rate damping term 2 k_phi p of Eq. (53).", fig)


def _thrusters(tr, ph, ev):
    t, deg = tr.time_s, np.degrees
    fig = time_history_panels([
        {"ylabel": "Thruster command (-)", "series": [
            (t, tr["beta_thr_y"], "beta_thr,y", None),
            (t, tr["beta_thr_z"], "beta_thr,z", None)]},
        {"ylabel": "Body rates (deg/s)", "series": [
            (t, deg(tr["p_radps"]), "p", None), (t, deg(tr["q_radps"]), "q", None),
            (t, deg(tr["r_radps"]), "r", None)]},
    ], phases=ph, events=ev, panel_height_in=1.7)
    return ("Closed-loop DRL: cold-gas thruster commands (Eq. 34, normalised) and "
            "body rates relative to the launch pad.", fig)


@styled
def closed_loop_figures(result) -> list:
    """Figures of a closed-loop mission.

    Parameters
    ----------
    result : MissionResult
        Output of :func:`~rlvstab.missions.closed_loop.simulate_closed_loop` (needs the
        columns of :data:`~rlvstab.missions.closed_loop.CONTROL_COLUMNS`).

    Returns
    -------
    list of (str, matplotlib.figure.Figure)
        Captions and figures: attitude tracking, pointing errors and control moments, TVC
        (whole flight and ascent to separation), fins, cold-gas thrusters; the TVC and fin
        panels draw the actuator limits (``meta["allocation"]``, read from the vehicle).
    """
    tr = result.trajectory
    ph, ev = tr.phases, _events(tr)
    lim = (getattr(result, "meta", None) or {}).get("allocation")   # the vehicle's limits
    return [_attitude(tr, ph, ev), _pointing(tr, ph, ev), _tvc(tr, ph, ev, lim),
            _tvc_ascent(tr, ph, ev), _fins(tr, ph, ev, lim), _thrusters(tr, ph, ev)]
