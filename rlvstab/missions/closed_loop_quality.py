"""Flight-quality indicators of a closed-loop flight, computed from its trajectory columns.

What a GNC engineer checks before signing a recovery (issue 13's acceptance), from the
columns a closed-loop CSV holds (so the same function reads a flight back from its CSV):

- **base first**: the angle off base-first ``pi - alpha_eff`` (a) while ``Q > 2 kPa`` in the
  descent after separation (``v_vertical < 0``) and (b) above 30 m/s airspeed in the
  recovery phase (re-ignition to touchdown);
- **actuators at their limits**: the fraction of the recovery time after its first
  ``settle_s`` during which a fin is at its Table-3 authority (``fin_primary_max``) or a TVC
  axis at its gimbal limit (a deflection within 0.5 % of it), and the number of
  limit-to-opposite-limit reversals of one actuator command (pitch fins, yaw fins 3 and 4,
  TVC pitch and yaw) within ``reversal_window_s`` after separation;
- **allocation margin** (given the allocation and the ``allocation_mode`` column): the
  fraction of the same recovery time during which, in the pitch or the yaw channel, the
  mode's *primary* effector sits at its Table-3 authority of that mode (e.g. the TVC at 3
  deg in mode 5, ``primary_at_authority_pct``: the daisy chain of Eq. 55 then passes the
  rest of the demand to the secondary), and during which the secondary is at its limit
  too, or the mode has none (``saturated_pct``: no moment left in that channel).  The
  at-limit count above compares with the mechanical limits only (a TVC pinned at its
  mode-5 authority of 3 deg is not at its 15 deg gimbal limit);
- **touchdown**: the tilt of the body axis from the recovery pad's vertical
  (``tilt_pad_rad``) and the pitch/yaw body rate.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.missions.setup import RECOVERY

__all__ = ["ACTUATORS", "allocation_margin", "flight_quality", "limit_reversals"]

#: Actuator columns and the limit each is compared with (``'fin'`` or ``'tvc'``); the pitch
#: fins 1 and 2 take one command (Sec. IV), so fin 2 is not counted again.
ACTUATORS = (("beta_fin_1_rad", "fin"), ("beta_fin_3_rad", "fin"), ("beta_fin_4_rad", "fin"),
             ("beta_tvc_y_rad", "tvc"), ("beta_tvc_z_rad", "tvc"))

_AT_LIMIT = 0.995


def limit_reversals(t_s, beta, limit, window_s: float) -> int:
    """Number of times ``beta`` goes from one limit to the opposite one within ``window_s``.

    A sample is "at a limit" when ``|beta| >= 0.995 limit``; each change of sign between two
    consecutive at-limit samples less than ``window_s`` apart counts once.
    """
    side = np.where(beta >= _AT_LIMIT * limit, 1, np.where(beta <= -_AT_LIMIT * limit, -1, 0))
    idx = np.flatnonzero(side)
    if idx.size < 2:
        return 0
    flip = (side[idx[1:]] != side[idx[:-1]]) & (t_s[idx[1:]] - t_s[idx[:-1]] <= window_s)
    return int(np.count_nonzero(flip))


def _mode_limits(allocation, gimbal_rad: float) -> dict:
    """``{mode: ((primary kind, its authority), (secondary kind, its limit) or None)}`` of
    Table 3 as :mod:`rlvstab.control.allocation` applies it (kinds ``'tvc'``, ``'fin'``,
    ``'thr'``); the modes without a primary (open loop) are left out."""
    from rlvstab.control.allocation import MODE_EFFECTORS, Mode
    a = allocation
    primary = {Mode.TVC: a.tvc_max_rad, Mode.FINS_THRUSTERS: a.fin_primary_max_rad,
               Mode.THRUSTERS: a.thruster_max, Mode.FINS_TVC: a.fin_primary_max_rad,
               Mode.TVC_FINS: a.tvc_primary_high_thrust_rad, Mode.BOOSTBACK: gimbal_rad}
    secondary = {"tvc": a.tvc_max_rad, "fin": a.fin_max_rad, "thr": a.thruster_max}
    out = {}
    for mode, (p, s) in MODE_EFFECTORS.items():
        if p is None:
            continue
        out[int(mode)] = ((p, min(primary[mode], gimbal_rad) if p == "tvc" else primary[mode]),
                          None if s is None else (s, min(secondary[s], gimbal_rad)
                                                  if s == "tvc" else secondary[s]))
    return out


def allocation_margin(columns, allocation, gimbal_rad: float) -> tuple:
    """Per sample: ``(primary at its mode's authority, saturated)`` in pitch or yaw (module
    docstring), two boolean arrays.

    Parameters
    ----------
    columns : Mapping
        ``allocation_mode`` and the actuator columns (``beta_tvc_y_rad``, ``beta_tvc_z_rad``,
        ``beta_fin_1_rad``, ``beta_fin_3_rad``, ``beta_fin_4_rad``, ``beta_thr_y``,
        ``beta_thr_z``); ``thrust_n``, if there, for mode 5's TVC authority below
        ``high_thrust_n`` (``tvc_primary_low_thrust_rad``).
    allocation : AllocationConfig
        The authorities of Table 3.
    gimbal_rad : float
        The TVC's mechanical limit, rad.
    """
    from rlvstab.control.allocation import Mode
    mode = np.asarray(columns["allocation_mode"]).astype(int)
    col = {name: np.abs(np.asarray(columns[name], float)) for name in (
        "beta_tvc_y_rad", "beta_tvc_z_rad", "beta_fin_1_rad", "beta_fin_3_rad",
        "beta_fin_4_rad", "beta_thr_y", "beta_thr_z")}
    channel = {"pitch": {"tvc": col["beta_tvc_y_rad"], "fin": col["beta_fin_1_rad"],
                         "thr": col["beta_thr_y"]},
               "yaw": {"tvc": col["beta_tvc_z_rad"],
                       "fin": np.maximum(col["beta_fin_3_rad"], col["beta_fin_4_rad"]),
                       "thr": col["beta_thr_z"]}}
    at_primary = np.zeros(mode.shape, bool)
    saturated = np.zeros(mode.shape, bool)
    thrust = columns.get("thrust_n") if hasattr(columns, "get") else None
    for m, ((p, p_lim), sec) in _mode_limits(allocation, gimbal_rad).items():
        sel = mode == m
        if not sel.any():
            continue
        if m == Mode.TVC_FINS and thrust is not None:
            # below high_thrust_n mode 5's TVC has its low-thrust authority
            low = np.asarray(thrust, float) < allocation.high_thrust_n
            p_lim = np.where(low, min(allocation.tvc_primary_low_thrust_rad, gimbal_rad),
                             p_lim)
        for eff in channel.values():
            prim = sel & (eff[p] >= _AT_LIMIT * p_lim)
            at_primary |= prim
            saturated |= prim if sec is None else prim & (eff[sec[0]] >= _AT_LIMIT * sec[1])
    return at_primary, saturated


def flight_quality(columns, time_s, separation_s: float, fin_limit_rad: float,
                   tvc_limit_rad: float, *, q_base_first_pa: float = 2000.0,
                   airspeed_min_mps: float = 30.0, settle_s: float = 3.0,
                   reversal_window_s: float = 1.0, allocation=None) -> dict:
    """Indicators of the module docstring (degrees and percent, JSON-ready).

    Parameters
    ----------
    columns : Mapping
        Trajectory columns by name (``alpha_eff_rad``, ``q_pa``, ``speed_air_mps``,
        ``v_vertical_mps``, ``phase``, the actuator columns, ``tilt_pad_rad``,
        ``q_radps``, ``r_radps``).
    time_s : array
        Sample times, s.
    separation_s : float
        Payload separation, s.
    fin_limit_rad, tvc_limit_rad : float
        Fin authority and TVC gimbal limit, rad.
    allocation : AllocationConfig, optional
        Table 3's authorities: adds ``primary_at_authority_pct`` and ``saturated_pct``
        (:func:`allocation_margin`; needs the ``allocation_mode`` and thruster columns).

    Returns
    -------
    dict
    """
    t = np.asarray(time_s, float)
    off = np.degrees(math.pi - np.asarray(columns["alpha_eff_rad"], float))
    post = t >= separation_s
    rec = np.asarray(columns["phase"]) >= RECOVERY
    descent = post & (np.asarray(columns["v_vertical_mps"]) < 0.0)
    m_q = descent & (np.asarray(columns["q_pa"]) > q_base_first_pa)
    m_v = rec & (np.asarray(columns["speed_air_mps"]) > airspeed_min_mps)
    out = {"off_base_first_q_deg": float(np.max(off[m_q])) if m_q.any() else 0.0,
           "off_base_first_q_t_s": float(t[m_q][np.argmax(off[m_q])]) if m_q.any() else None,
           "off_base_first_airspeed_deg": float(np.max(off[m_v])) if m_v.any() else 0.0}
    limits = {"fin": fin_limit_rad, "tvc": tvc_limit_rad}
    at = np.zeros(t.shape, bool)
    reversals = 0
    for name, kind in ACTUATORS:
        b = np.asarray(columns[name], float)
        at |= np.abs(b) >= _AT_LIMIT * limits[kind]
        reversals += limit_reversals(t[post], b[post], limits[kind], reversal_window_s)
    dt = np.diff(t, append=t[-1])
    win = rec & (t >= t[rec][0] + settle_s) if rec.any() else rec
    total = float(np.sum(dt[win]))

    def pct(mask):
        return 100.0 * float(np.sum(dt[win & mask])) / total if total else 0.0

    out["at_limit_pct"] = pct(at)
    if allocation is not None:
        at_primary, saturated = allocation_margin(columns, allocation, tvc_limit_rad)
        out["primary_at_authority_pct"] = pct(at_primary)
        out["saturated_pct"] = pct(saturated)
    out["limit_reversals"] = reversals
    out["touchdown_tilt_deg"] = float(np.degrees(columns["tilt_pad_rad"][-1]))
    out["touchdown_rate_dps"] = float(np.degrees(np.hypot(columns["q_radps"][-1],
                                                          columns["r_radps"][-1])))
    return out
