"""Closed-loop 6-DOF launch-and-recovery flight (Sec. IV, Sec. V.B, Fig. 13).

The mission of :mod:`rlvstab.missions.flight` (same guidance and sequencing: open-loop
ascent profile, MECO, separation, constant-rate flip-over, CTV recovery, terminal cut-off)
with the attitude no longer perfect: the guidance's ``theta_ref, psi_ref`` are tracked by the
PD law of Fig. 7 (:mod:`rlvstab.control.closed_loop_law`), the specific moments are
allocated to TVC, fins and cold-gas thrusters with Eqs. (54)-(55) in the modes of Table 3,
and every effector's force *and* moment enters the equations of motion.

Equations of motion (Eqs. 7-9, integrated in ECI as the paper)
-------------------------------------------------------------
State ``(r_i, v_i, q_b_i, w_b, m_prop)`` (14 floats)::

    dr_i/dt = v_i
    dv_i/dt = g_i + C_b_i^T (F_aero + F_TVC + F_fins + F_thr)_b / m          Eq. (7)
    dw_b/dt = J^-1 (M_aero + M_TVC + M_fins + M_thr - w_b x J w_b)           Eq. (8)
    dq_b_i/dt = 1/2 Xi(q) w_b                                                Eq. (9)
    dm_prop/dt = -T / (Isp g0)                                               Eq. (26)

with ``J = diag(J_A, J_N, J_N)`` from the mass model (Eqs. 37-46), the body forces and
moments of :func:`rlvstab.vehicle.actuators.make_booster_model` (Eqs. 13-16, 21-23, 27-31,
34-35; deflections saturated at the vehicle's mechanical limits), gravity J2 analytic plus
the held EGM2008 residual (Eq. 5), the air velocity of Eq. (11) with the wind of Eq. (6).
Classical RK4 with every input held over a control sample (zero-order hold); the
quaternion is renormalised after each step.

Sampling
--------
Guidance at ``recovery.guidance_rate_hz`` (10 Hz), controller and allocation at
``control_rate_hz`` (default: the mission step, 10 Hz as the paper's ``f_sim``); the
integration step equals the control period.  Touchdown is located inside a step by cubic
Hermite interpolation of the pad-frame height, as under perfect attitude, when that height
reaches the mission's ``[landing] contact_height_m`` (gear stroke, 2 cm for the DRL).

Gain schedule
-------------
The flight is given its PD gain schedule (an object with ``at(t) -> (kp, kd)``, ``wn``,
``zeta``); designing one (pole placement, the closed-loop iteration of Sec. IV.A) is
design-time analysis and lives in :mod:`rlvstab.studies.schedules`, whose
``simulate_closed_loop`` takes the strings ``'iterated'``/``'perfect'`` as before.

Design choices beyond the paper (trim-feasible reference shaping, aero-propulsive
inversion, slew-rate-limited PD, terminal hold and tilt cap, closed-loop DRL pad, mode
logic on the fins' authority) and the measurements behind them: ``docs/closed-loop-design.md``.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from rlvstab import frames
from rlvstab.frames import quat_to_dcm_scalar
from rlvstab.control.allocation import AllocationConfig, Mode, select_mode
from rlvstab.control.closed_loop_law import (AlphaLimiter, ReferenceFilter, TrimLimits,
                                             aero_propulsive_reference, allocate_channel,
                                             direction_l, fin_effectiveness, pointing_error,
                                             turn_towards)
from rlvstab.guidance.ctv import thrust_direction_angles
from rlvstab.dynamics.translational import altitude_fast
from rlvstab.errors import ConfigError, SimulationError
from rlvstab.missions.config import MissionConfig, load_mission
from rlvstab.missions.flight import (PHASES, RECOVERY, FlightRecord, _hermite_root,
                                     _hermite_state, _Sequencer, update_wind)
from rlvstab.missions.runner import apply_pad_offset, build_setup, make_wind, recovery_pad
from rlvstab.vehicle.actuators import make_booster_model
from rlvstab.vehicle.mass import mass_model

__all__ = ["simulate_closed_loop", "closed_loop_ballistic_pad",
           "CONTROL_COLUMNS"]

#: Columns added to the mission trajectory by the closed loop.
CONTROL_COLUMNS = (
    "theta_ref_rad", "psi_ref_rad", "phi_ref", "theta_cmd_rad", "psi_cmd_rad",
    "alpha_limiter_active", "e_pitch_rad", "e_yaw_rad",
    "beta_tvc_y_rad", "beta_tvc_z_rad", "beta_fin_1_rad", "beta_fin_2_rad",
    "beta_fin_3_rad", "beta_fin_4_rad", "beta_thr_y", "beta_thr_z", "allocation_mode",
    "m_ctr_pitch", "m_ctr_yaw", "kp", "kd", "mu_c", "mu_f", "mu_f_yaw", "mu_t",
    "p_radps", "q_radps", "r_radps", "q_ref_radps", "r_ref_radps",
    "q1", "q2", "q3", "q4")

def closed_loop_ballistic_pad(vehicle, mission, theta_end, schedule, alloc, sigma_d_s=0.2,
                              k_phi_s=0.1, control_rate_hz=None, alpha_limiter=True,
                              trim_margin=0.8, slew_rate_radps=math.radians(3.0), *,
                              store=None):
    """Un-propelled impact site of the attitude-controlled stage (closed-loop DRL pad).

    The DRL pad is the stage's un-propelled impact site (Sec. III.A).  Under perfect
    attitude the stage is held at the flip-over's end pitch down to the ground and glides
    at angles of attack it could not trim; with the attitude dynamics and the limiter the
    stage comes down base-first, tens of km shorter.  This flies the closed loop without
    the recovery burn (no wind, nominal vehicle) and returns the impact point as a fixed
    pad, with the mission's pad offsets applied.  Memoised in ``store`` (if given) on the
    content of every input.

    Returns
    -------
    (Pad, dict)
        The pad and a summary ``{"latitude_rad", "longitude_rad", "impact_s",
        "mode": "closed-loop"}``.
    """
    args = (vehicle, mission, theta_end, schedule, alloc, sigma_d_s, k_phi_s,
            control_rate_hz, alpha_limiter, trim_margin, slew_rate_radps)
    if store is None:
        return _closed_loop_ballistic_pad(*args)
    return store.get("closed-loop-pad", args, lambda: _closed_loop_ballistic_pad(*args))


def _closed_loop_ballistic_pad(vehicle, mission, theta_end, schedule, alloc, sigma_d_s,
                               k_phi_s, control_rate_hz, alpha_limiter, trim_margin,
                               slew_rate_radps):
    from rlvstab.missions.config import Pad
    setup = build_setup(vehicle, mission, wind=None, pad=None)
    rec, _ = _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc,
                              sigma_d_s, k_phi_s, control_rate_hz, None, alpha_limiter,
                              trim_margin, burn_recovery=False,
                              slew_rate=slew_rate_radps)
    if rec.outcome != "impact":
        raise ConfigError("the closed-loop ballistic stage does not come down before t_f + "
                          "overrun; cannot place the recovery pad (give a fixed pad)",
                          source=mission.source, key="pad.mode")
    lat, lon, _ = frames.ecef_to_geodetic_scalar(*rec.state[-1, :3])
    lat, lon = apply_pad_offset(lat, lon, vehicle.site.azimuth_rad, mission.pad)
    return (Pad("fixed", lat, lon, 0.0),
            {"latitude_rad": lat, "longitude_rad": lon, "impact_s": rec.events["impact"],
             "flip_end_theta_rad": theta_end, "mode": "closed-loop"})


def _allocation_config(vehicle, allocation):
    """Allocation settings: given, else the vehicle's ``[control_allocation]``, with the
    fin-drop thresholds defaulted from the vehicle when the section does not set them.

    Default thresholds (closed loop): the fins are "dropped" (Table 3, mode 2 -> 3) when
    their authority at full deflection is below the thrusters', ``|mu_f| fin_max <
    |mu_t|``, i.e. ``mu_f_low = |mu_t| / fin_max`` with the dry (empty-tank) mass
    properties, and recovered at twice that (hysteresis).  With the reference booster:
    0.104 and 0.208 1/s^2; with the ~7 t of propellant left for the recovery (J_N ~ 78 700
    kg m^2) the mode logic's fin authority ``|mu_f|`` crosses them at Q ~ 190 and ~390 Pa.
    """
    if isinstance(allocation, AllocationConfig):
        return allocation
    section = dict(allocation if allocation is not None else
                   getattr(vehicle, "options", {}).get("control_allocation") or {})
    cfg = AllocationConfig.from_mapping(section, source=getattr(vehicle, "source", None))
    if "mu_f_low_per_s2" not in section and "mu_f_recover_per_s2" not in section:
        import dataclasses
        mm = mass_model(vehicle)
        _, xcg, _, jn = mm(0.0, False)
        mu_t = abs(vehicle.thrusters.x_thr_m - xcg) * vehicle.thrusters.thrust_n \
            * vehicle.thrusters.max_command / jn
        low = mu_t / cfg.fin_primary_max_rad
        cfg = dataclasses.replace(cfg, mu_f_low_per_s2=low, mu_f_recover_per_s2=2.0 * low)
    return cfg


def simulate_closed_loop(vehicle=None, mission="drl", wind="none", seed=None, schedule=None,
                         *, wn: float = 4.0, zeta: float = 0.8, sigma_d_s: float = 0.2,
                         k_phi_s: float = 0.1, control_rate_hz: float | None = None,
                         allocation=None, pad=None,
                         reference_rate_limit_radps: float | None = None,
                         alpha_limiter: bool = True, trim_margin: float = 0.8,
                         pad_mode: str = "closed-loop",
                         slew_rate_radps: float | None = math.radians(3.0),
                         terminal_hold_s: float = 1.0,
                         aero_authority_blend: tuple | None = (0.05, 0.2),
                         terminal_tilt_window_s: float = 3.0,
                         terminal_tilt_max_rad: float = math.radians(4.0), store=None):
    """Fly a mission with the attitude dynamics and the attitude control in the loop.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Default: the embedded reference booster.
    mission : str or MissionConfig
        ``'drl'``, ``'rtls'``, a TOML path or a loaded mission.
    wind : str or object
        Wind level (``'none'``, ``'light'``, ``'moderate'``, ``'severe'``) or a wind model.
    seed : int, optional
        Seed of the gust generator.
    schedule : GainSchedule
        PD gains vs time for both channels (required: ``at(t) -> (kp, kd)``, ``wn``,
        ``zeta``).  :func:`rlvstab.studies.schedules.simulate_closed_loop` takes
        ``'iterated'`` (default) or ``'perfect'`` and designs it.
    wn, zeta : float
        Accepted for the callers that pass the design; the schedule carries its own.
    sigma_d_s : float
        Time constant of the reference-rate filter, s (Eq. 52's ``sigma_d``).
    k_phi_s : float
        Roll-rate damping gain of Eq. (53), s.
    control_rate_hz : float, optional
        Controller/allocation rate (default ``1 / mission.dt_s``, 10 Hz); must be a
        multiple of the guidance rate.
    allocation : AllocationConfig or mapping, optional
        Allocation thresholds/authorities (default: the vehicle TOML's
        ``[control_allocation]`` section, else the documented defaults of
        :class:`~rlvstab.control.allocation.AllocationConfig`).
    pad : Pad, optional
        Overrides the mission's recovery pad.
    reference_rate_limit_radps : float, optional
        If given, the reference direction fed to the controller turns towards the
        guidance's at most at this rate (a rate limiter on theta_ref/psi_ref); default off.
    alpha_limiter : bool
        After separation, project the guidance's attitude reference onto the statically
        trimmable angles of attack (:class:`~rlvstab.control.closed_loop_law.AlphaLimiter`)
        and the thrust magnitude onto the direction flown (default True; False tracks the
        guidance's reference as it is).
    trim_margin : float
        Fraction of the control authority the limiter lets trim use, in (0, 1].
    slew_rate_radps : float or None
        In the exo-atmospheric allocation modes (2, 3: fins/thrusters, no thrust) the PD
        law is written as a rate command ``q_c = q_ref + (k_p / k_d) e`` saturated at this
        rate, ``m_ctr = k_d (q_c - q)`` (identical to the linear law while unsaturated):
        the aerodynamically assisted flip-over is then flown at a controlled rate instead
        of a swing the thrusters cannot stop.  Default 3 deg/s; ``None``: linear law.
    terminal_hold_s : float
        The guidance command (thrust and attitude) is held over the last
        ``terminal_hold_s`` before ``t_f`` (the mission's own cut-off is 0.2 s).  With the
        attitude dynamics the small residual errors make the ``1/t_go^2`` terms of Eq. (47)
        blow up in the last second (maximum thrust, attitude reversal); 1 s (default) avoids
        it.  0 uses the mission's cut-off only.  Measured: 0.9-1.2 s land (with and
        without gusts), 0.5 s and 2 s do not.
    aero_authority_blend : (float, float) or None
        ``(lo, hi)`` bounds of ``r = Q S_ref |C_N_alpha| / T`` (aerodynamic normal-force
        gradient over the guidance thrust) between which the aero-propulsive reference of
        the recovery burn is blended linearly into the guidance's own thrust vector
        (direction and magnitude); below ``lo`` the guidance's vector is flown as it is.
        Default ``(0.05, 0.2)``: gust-robust landings (see the module notes); ``None``
        keeps the inversion down to touchdown (the earlier behaviour).
    terminal_tilt_window_s, terminal_tilt_max_rad : float
        Over the last ``terminal_tilt_window_s`` before ``t_f`` the commanded thrust axis
        is kept within ``terminal_tilt_max_rad`` of the pad vertical, its thrust scaled so
        that the vertical thrust component of the command is unchanged (default 3 s,
        4 deg; a window of 0 turns the cap off).  Measured on seeds 1-12 (light,
        moderate, severe): the cap is reached in 4 of 36 runs (moderate and severe 11,
        12), whose touchdown ``|v_z|`` drops from 0.8-1.2 to 0.4-0.7 m/s and ``|v_xy|``
        from <= 1.85 to <= 1.37 m/s; it also lands severe seed 21 (``|v_xy|`` 2.23 ->
        1.58 m/s).  3-5 deg and 2-4 s give the same landings.
    pad_mode : {'closed-loop', 'perfect'}
        For a mission whose pad is the stage's un-propelled impact site (DRL): place it
        where the attitude-controlled stage comes down without the recovery burn
        (:func:`closed_loop_ballistic_pad`, default), or where the perfect-attitude stage
        does (the pad of :func:`rlvstab.missions.simulate_mission`).  Ignored when ``pad``
        is given or the mission's pad is fixed.
    store : rlvstab.studies.Store, optional
        Memo of the pads (the ballistic runs), owned by the caller.

    Returns
    -------
    MissionResult
        Same shape as :func:`rlvstab.missions.simulate_mission` (``indicators["attitude"]
        == "closed-loop"``) with the extra columns :data:`CONTROL_COLUMNS`.
    """
    from rlvstab.missions.results import build_result
    from rlvstab.sim.trajectory import Trajectory
    from rlvstab.missions.results import MissionResult

    wall0 = _time.perf_counter()
    if vehicle is None:
        from rlvstab.config.loader import load_vehicle
        vehicle = load_vehicle()
    if not isinstance(mission, MissionConfig):
        mission = load_mission(mission)
    if not (math.isfinite(sigma_d_s) and sigma_d_s > 0.0):
        raise ConfigError(f"sigma_d must be a finite number > 0 s, got {sigma_d_s!r}",
                          key="sigma_d_s", value=sigma_d_s)
    if not (math.isfinite(k_phi_s) and k_phi_s >= 0):
        raise ConfigError(f"k_phi must be a finite number >= 0 s, got {k_phi_s!r}",
                          key="k_phi_s", value=k_phi_s)
    alloc = _allocation_config(vehicle, allocation)
    ap_blend = None
    if aero_authority_blend is not None:
        try:
            lo, hi = (float(v) for v in aero_authority_blend)
        except (TypeError, ValueError):
            lo = hi = float("nan")
        if not (0.0 <= lo < hi):
            raise ConfigError("aero_authority_blend must be None or (lo, hi) with 0 <= lo "
                              f"< hi, got {aero_authority_blend!r}",
                              key="aero_authority_blend", value=aero_authority_blend)
        ap_blend = (lo, hi)
    tilt_cap = None
    if terminal_tilt_window_s > 0.0:
        if not (0.0 < terminal_tilt_max_rad < 0.5 * math.pi):
            raise ConfigError("terminal_tilt_max_rad must be in (0, pi/2), got "
                              f"{terminal_tilt_max_rad!r}", key="terminal_tilt_max_rad",
                              value=terminal_tilt_max_rad)
        tilt_cap = (float(terminal_tilt_window_s), float(terminal_tilt_max_rad))
    if not callable(getattr(schedule, "at", None)):
        raise ConfigError("the closed-loop flight needs a gain schedule object (design one "
                          "with rlvstab.studies.schedules, or call its simulate_closed_loop "
                          "with schedule='iterated' or 'perfect')", key="schedule",
                          value=repr(schedule))
    wind_name = wind if isinstance(wind, str) else type(wind).__name__
    pad_c, theta_end, bal = recovery_pad(vehicle, mission, store)
    pad_given = pad
    if pad is None:
        pad = pad_c
        if mission.pad.mode == "ballistic" and pad_mode == "closed-loop":
            pad, bal = closed_loop_ballistic_pad(vehicle, mission, theta_end, schedule, alloc,
                                                 sigma_d_s, k_phi_s, control_rate_hz,
                                                 alpha_limiter, trim_margin,
                                                 slew_rate_radps, store=store)
    elif pad_mode not in ("closed-loop", "perfect"):
        raise ConfigError("pad_mode must be 'closed-loop' or 'perfect'", key="pad_mode",
                          value=pad_mode)
    wind_model = make_wind(wind, seed, mission.dt_s) if isinstance(wind, str) else wind
    setup = build_setup(vehicle, mission, wind=wind_model, pad=pad)
    t_setup = _time.perf_counter() - wall0
    rec, ctl = _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc,
                                sigma_d_s, k_phi_s, control_rate_hz,
                                reference_rate_limit_radps, alpha_limiter, trim_margin,
                                slew_rate=slew_rate_radps,
                                terminal_hold_s=float(terminal_hold_s),
                                ap_blend=ap_blend, tilt_cap=tilt_cap)
    t_fly = _time.perf_counter() - wall0 - t_setup
    res = build_result(vehicle, mission, setup, rec, attitude="closed-loop", wind=wind_name,
                       seed=seed, pad=pad, ballistic=bal, flip_end_theta_rad=theta_end)
    tr = res.trajectory
    cols = dict(tr.columns)
    cols.update(_attitude_columns(setup, rec, ctl))
    cols.update(ctl)
    meta = dict(res.meta)
    meta.update(attitude="closed-loop", control_rate_hz=ctl_rate(mission, control_rate_hz),
                wn=float(schedule.wn), zeta=float(schedule.zeta),
                sigma_d_s=float(sigma_d_s), k_phi_s=float(k_phi_s),
                allocation={k: getattr(alloc, k) for k in alloc.__dataclass_fields__},
                reference_rate_limit_radps=reference_rate_limit_radps,
                alpha_limiter=bool(alpha_limiter), trim_margin=float(trim_margin),
                slew_rate_radps=slew_rate_radps, terminal_hold_s=float(terminal_hold_s),
                aero_authority_blend=ap_blend, contact_height_m=mission.landing_contact_m,
                terminal_tilt_window_s=float(terminal_tilt_window_s),
                terminal_tilt_max_rad=float(terminal_tilt_max_rad),
                wall_time_fly_s=t_fly, wall_time_total_s=_time.perf_counter() - wall0)
    traj = Trajectory(time_s=tr.time_s, columns=cols, events=tr.events, phases=tr.phases,
                      meta=meta)
    ind = dict(res.indicators)
    ind["control"] = _control_indicators(traj, mission)
    pad_info = dict(res.pad)
    if mission.pad.mode == "ballistic" and pad_given is None:
        pad_info["placement"] = pad_mode
    return MissionResult(trajectory=traj, indicators=ind, pad=pad_info, meta=meta)


def ctl_rate(mission, control_rate_hz):
    """Controller rate actually used, Hz."""
    return float(control_rate_hz) if control_rate_hz else 1.0 / mission.dt_s


def _mode_sequence(t, mode):
    out = []
    for i in range(len(t)):
        m = int(mode[i])
        if not out or out[-1][0] != m:
            out.append((m, float(t[i])))
    return out


def _control_indicators(traj, mission) -> dict:
    """Peak deflections per phase, mode sequence, peak errors (JSON-ready)."""
    t = traj.time_s
    asc = t < mission.meco_s
    rec = t >= mission.separation_s
    deg = math.degrees

    def peak(name, sel):
        a = np.abs(traj[name][sel])
        return float(deg(np.max(a))) if a.size else 0.0

    err = np.hypot(traj["e_pitch_rad"], traj["e_yaw_rad"])
    seq = _mode_sequence(t, traj["allocation_mode"])
    return {
        "tvc_peak_ascent_deg": max(peak("beta_tvc_y_rad", asc), peak("beta_tvc_z_rad", asc)),
        "tvc_peak_recovery_deg": max(peak("beta_tvc_y_rad", rec), peak("beta_tvc_z_rad", rec)),
        "fin_peak_deg": max(peak(f"beta_fin_{i}_rad", rec) for i in (1, 2, 3, 4)),
        "thruster_peak": float(np.max(np.abs(np.concatenate(
            [traj["beta_thr_y"][rec], traj["beta_thr_z"][rec]])), initial=0.0)),
        "pointing_error_peak_ascent_deg": float(deg(np.max(err[asc]))) if asc.any() else 0.0,
        "pointing_error_peak_recovery_deg": float(deg(np.max(err[rec]))) if rec.any()
        else 0.0,
        "mode_sequence": [{"mode": Mode(m).name, "code": m, "t_s": round(ts, 6)}
                          for m, ts in seq],
    }


def _attitude_columns(setup, rec, ctl) -> dict:
    """Actual Euler angles and aerodynamic angles from the quaternion history."""
    t = rec.t
    q = np.column_stack([ctl["q1"], ctl["q2"], ctl["q3"], ctl["q4"]])
    C_b_i = frames.quat_to_dcm(q)
    C_b_l = np.einsum("nij,nkj,lk->nil", C_b_i, frames.C_e_i(t), np.asarray(setup.C_l_e))
    phi, theta, psi = frames.euler_from_C_b_l(C_b_l)
    v_e = rec.state[:, 3:6]
    w_e = (rec.wind_ne[:, :1] * np.asarray(setup.wind_n_e)
           + rec.wind_ne[:, 1:2] * np.asarray(setup.wind_e_e))
    v_air_l = (v_e - w_e) @ np.asarray(setup.C_l_e).T
    vb = np.einsum("nij,nj->ni", C_b_l, v_air_l)
    speed = np.linalg.norm(vb, axis=1)
    alpha = np.arctan2(vb[:, 2], vb[:, 0])
    beta = np.arcsin(np.clip(vb[:, 1] / np.where(speed > 0, speed, 1.0), -1.0, 1.0))
    return {"phi_rad": phi, "theta_rad": theta, "psi_rad": psi, "alpha_rad": alpha,
            "beta_rad": beta}


def _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc, sigma_d_s,
                     k_phi_s, control_rate_hz, rate_limit, use_limiter=True,
                     trim_margin=0.8, thrust_gate_rad=math.radians(30.0),
                     burn_recovery=True, engine_off_rejected=True, aero_steer=True,
                     slew_rate=None, max_tilt=math.pi, terminal_hold_s=0.0,
                     ap_blend=None, tilt_cap=None):
    """The step loop (scalar floats on the hot path).  Returns (FlightRecord, columns)."""
    env = setup.env
    rec_cfg = mission.recovery
    W = env.omega
    sin, cos, sqrt, atan2, asin = math.sin, math.cos, math.sqrt, math.atan2, math.asin
    gm, re_j2, j2 = env.gm, env.radius_m, env.j2
    a_m, b_m = env.a_m, env.b_m
    h_aero_max = env.h_aero_max_m
    density_sound = env.density_sound
    inv_isp_g0 = env.inv_isp_g0
    mm = mass_model(vehicle)
    booster = make_booster_model(vehicle, apply_limits=True)
    lim_tvc = vehicle.engine.tvc_max_rad
    lim_fin = vehicle.fins.max_deflection_rad
    lim_thr = vehicle.thrusters.max_command
    fins = vehicle.fins
    x_pvp = vehicle.engine.x_pvp_m
    x_thr, t_thr = vehicle.thrusters.x_thr_m, vehicle.thrusters.thrust_n
    Cle = np.asarray(setup.C_l_e)
    L = setup.C_l_e
    meco, sep = mission.meco_s, mission.separation_s

    def rhs(t, s, T, ty, tz, f1, f2, f3, f4, hy, hz, wex, wey, wez, grx, gry, grz, payload,
            coeffs):
        rx, ry, rz, vx, vy, vz, q1, q2, q3, q4, p, q, r, mp = s
        ang = W * t
        c, sn = cos(ang), sin(ang)
        xe = c * rx + sn * ry
        ye = -sn * rx + c * ry
        ze = rz
        # gravity: J2 analytic (ECEF) + held residual, Eq. (5)
        r2 = xe * xe + ye * ye + ze * ze
        rr = sqrt(r2)
        mu_r3 = gm / (r2 * rr)
        k = 1.5 * j2 * re_j2 * re_j2 / r2
        zr2 = ze * ze / r2
        fxy = mu_r3 * (1.0 + k * (1.0 - 5.0 * zr2))
        gxe = -fxy * xe + grx
        gye = -fxy * ye + gry
        gze = -mu_r3 * (1.0 + k * (3.0 - 5.0 * zr2)) * ze + grz
        gix = c * gxe - sn * gye
        giy = sn * gxe + c * gye
        # air-relative velocity, Eq. (11), in ECI then body
        vax = vx + W * ry - (c * wex - sn * wey)
        vay = vy - W * rx - (sn * wex + c * wey)
        vaz = vz - wez
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = quat_to_dcm_scalar(q1, q2, q3, q4)
        ub = c00 * vax + c01 * vay + c02 * vaz
        vb = c10 * vax + c11 * vay + c12 * vaz
        wb = c20 * vax + c21 * vay + c22 * vaz
        mass, xcg, ja, jn = mm(mp, payload)
        h = altitude_fast(xe, ye, ze, a_m, b_m)
        v2 = ub * ub + vb * vb + wb * wb
        if h < h_aero_max and v2 > 0.0:
            rho, a_snd = density_sound(h)
            qd = 0.5 * rho * v2
            cd, cl, xcp = coeffs(atan2(sqrt(vb * vb + wb * wb), ub), sqrt(v2) / a_snd)
        else:
            qd, cd, cl, xcp = 0.0, 0.0, 0.0, xcg
        fx, fy, fz, mx, my, mz = booster(cd, cl, xcp, qd, ub, vb, wb, xcg, T, ty, tz, f1,
                                         f2, f3, f4, hy, hz)
        im = 1.0 / mass
        ax = gix + (c00 * fx + c10 * fy + c20 * fz) * im
        ay = giy + (c01 * fx + c11 * fy + c21 * fz) * im
        az = gze + (c02 * fx + c12 * fy + c22 * fz) * im
        return (vx, vy, vz, ax, ay, az,
                0.5 * (q4 * p - q3 * q + q2 * r), 0.5 * (q3 * p + q4 * q - q1 * r),
                0.5 * (-q2 * p + q1 * q + q4 * r), 0.5 * (-q1 * p - q2 * q - q3 * r),
                mx / ja, (my - (ja - jn) * p * r) / jn, (mz - (jn - ja) * p * q) / jn,
                -T * inv_isp_g0)

    def rk4(t, s, dt, u):
        k1 = rhs(t, s, *u)
        h = 0.5 * dt
        k2 = rhs(t + h, tuple(a + h * b for a, b in zip(s, k1)), *u)
        k3 = rhs(t + h, tuple(a + h * b for a, b in zip(s, k2)), *u)
        k4 = rhs(t + dt, tuple(a + dt * b for a, b in zip(s, k3)), *u)
        d6 = dt / 6.0
        out = [a + d6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
               for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)]
        n = 1.0 / sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
        out[6] *= n
        out[7] *= n
        out[8] *= n
        out[9] *= n
        if out[13] < 0.0:
            out[13] = 0.0
        return tuple(out)

    def to_ecef(t, s):
        ang = W * t
        c, sn = cos(ang), sin(ang)
        rx, ry, rz, vx, vy, vz = s[0:6]
        vrx, vry = vx + W * ry, vy - W * rx
        return (c * rx + sn * ry, -sn * rx + c * ry, rz, c * vrx + sn * vry,
                -sn * vrx + c * vry, vz, s[13])

    # ---- initial state: on the pad, Earth-fixed, Eq. (3), w_b(0) = C_b_i(0) Omega
    r0 = setup.r_launch_e
    q0 = frames.quat_b_i_from_pad_euler(math.pi, math.pi / 2.0, 0.0, Cle, 0.0)
    C0 = frames.quat_to_dcm(q0)
    w0 = C0 @ np.array([0.0, 0.0, W])
    s = (float(r0[0]), float(r0[1]), float(r0[2]), -W * float(r0[1]), W * float(r0[0]), 0.0,
         *(float(v) for v in q0), *(float(v) for v in w0),
         float(vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg))

    seq = _Sequencer(setup, burn_recovery, True, theta_end, 0.0)
    dt = 1.0 / ctl_rate(mission, control_rate_hz)
    n_guid = max(1, int(round((1.0 / rec_cfg.guidance_rate_hz) / dt)))
    if abs(n_guid * dt - 1.0 / rec_cfg.guidance_rate_hz) > 1e-9:
        raise ConfigError("control_rate_hz must be a multiple of the guidance rate "
                          f"({rec_cfg.guidance_rate_hz} Hz)", key="control_rate_hz",
                          value=1.0 / dt)
    t_end = rec_cfg.t_final_s + mission.overrun_s
    n_steps = int(math.ceil(t_end / dt - 1e-9))
    C_r = setup.C_r_e
    rp = setup.r_pad_e
    up_r = C_r[2]
    filt = ReferenceFilter(sigma_d_s, dt)
    limiter = None
    if use_limiter:
        if not (0.0 < trim_margin <= 1.0):
            raise ConfigError(f"trim_margin must be in (0, 1], got {trim_margin!r}",
                              key="trim_margin", value=trim_margin)
        m_prop_sep = float(vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg
                           - mission.ascent.impulse_ns(meco) * env.inv_isp_g0)
        x_cg_sep = mm(max(m_prop_sep, 0.0), False)[1]
        limiter = AlphaLimiter(TrimLimits(vehicle.aero.first_stage, vehicle, x_cg_sep,
                                          alloc.fin_primary_max_rad, trim_margin))
    sin_tvc_lim = math.sin(alloc.tvc_primary_high_thrust_rad)
    cos_gate = math.cos(thrust_gate_rad)
    stage_table = vehicle.aero.first_stage
    s_ref = vehicle.aero.s_ref_m2
    mu_f_max_k = 2.0 * fins.area_m2 * fins.c_fin_max
    t_min = setup.thrust_min_n
    x_cmd = None  # rate-limited reference direction (optional)

    up_pad_e = C_r[2]
    # touchdown when the pad-frame height reaches the mission's gear stroke, as under
    # perfect attitude (flight.fly): a stage brought to rest a centimetre above the deck
    # has landed (with z = 0 it would climb away on the held hover thrust)
    contact_m = mission.landing_contact_m
    # recovery-pad vertical in L (the pads' verticals differ by the Earth's curvature)
    up_l = tuple(float(v) for v in Cle @ np.asarray(C_r)[2])
    cos_tilt_cap = math.cos(tilt_cap[1]) if tilt_cap is not None else 1.0

    def vz_up(se_):
        return se_[3] * up_pad_e[0] + se_[4] * up_pad_e[1] + se_[5] * up_pad_e[2]

    rows_t, rows_s, rows_e = [0.0], [s], [to_ecef(0.0, s)]
    rows_u, rows_c = [], []
    events = {}
    g_res = (0.0, 0.0, 0.0)
    t_next_grav = 0.0
    thrust, th_ref, ps_ref, phase = 0.0, math.pi / 2.0, 0.0, 0
    wind_e = (0.0, 0.0, 0.0)
    wne = (0.0, 0.0)
    mode = None
    held = (0.0,) * 9  # ty, tz, f1..f4, hy, hz + placeholder
    outcome = "timeout"
    depleted = False
    prev_phase = None
    t = 0.0
    for k in range(n_steps):
        t = k * dt
        se = rows_e[-1]
        stage_only = t >= sep - 1e-9
        if stage_only and "separation" not in events:
            events["separation"] = sep
        payload = not stage_only
        coeffs = setup.stage_coefficients if stage_only else setup.full_coefficients
        if setup.gravity_residual is not None and t >= t_next_grav - 1e-9:
            g_res = setup.gravity_residual(se[0], se[1], se[2])
            t_next_grav = t + setup.gravity_update_s
        mass, xcg, ja, jn = mm(s[13], payload)
        q1, q2, q3, q4 = s[6:10]
        # body axes in ECI (rows of C_b_i) -> ECEF -> L
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = quat_to_dcm_scalar(q1, q2, q3, q4)
        ang = W * t
        ca, sa = cos(ang), sin(ang)
        axes_e = []
        axes_l = []
        for (u0, u1, u2) in ((c00, c01, c02), (c10, c11, c12), (c20, c21, c22)):
            e0, e1, e2 = ca * u0 + sa * u1, -sa * u0 + ca * u1, u2
            axes_e.append((e0, e1, e2))
            axes_l.append((L[0][0] * e0 + L[0][1] * e1 + L[0][2] * e2,
                           L[1][0] * e0 + L[1][1] * e1 + L[1][2] * e2,
                           L[2][0] * e0 + L[2][1] * e1 + L[2][2] * e2))
        hold = (terminal_hold_s > 0.0 and seq.phase == RECOVERY
                and rec_cfg.t_final_s - t <= terminal_hold_s + 1e-9)
        if k % n_guid == 0 and not hold:
            thrust, th_ref, ps_ref, phase = seq.command(t, se, mass, g_res, wind_e,
                                                        axes_e[0], coeffs)
            if phase != prev_phase:
                events.setdefault(PHASES[phase] + "_start", t)
                prev_phase = phase
            wne, wind_e = update_wind(setup, t, se, wind_e)
        if s[13] <= 0.0 and thrust > 0.0:
            thrust = 0.0
            if not depleted:
                depleted = True
                events["propellant_depleted"] = t
        # rates relative to the pad frame: w_b - C_b_i Omega_i
        p_r = s[10] - c02 * W
        q_r = s[11] - c12 * W
        r_r = s[12] - c22 * W
        # air data in body axes (Eq. 11) for the effectiveness coefficients
        vax = s[3] + W * s[1] - (ca * wind_e[0] - sa * wind_e[1])
        vay = s[4] - W * s[0] - (sa * wind_e[0] + ca * wind_e[1])
        vaz = s[5] - wind_e[2]
        ub = c00 * vax + c01 * vay + c02 * vaz
        vb = c10 * vax + c11 * vay + c12 * vaz
        wb = c20 * vax + c21 * vay + c22 * vaz
        v2 = ub * ub + vb * vb + wb * wb
        h = altitude_fast(se[0], se[1], se[2], a_m, b_m)
        if h < h_aero_max and v2 > 0.0:
            rho_k, a_snd_k = density_sound(h)
            qd = 0.5 * rho_k * v2
            alpha = atan2(wb, ub)
            sb = vb / sqrt(v2)
            beta = asin(1.0 if sb > 1.0 else (-1.0 if sb < -1.0 else sb))
        else:
            qd = alpha = beta = 0.0
        # reference direction (optionally rate limited) and the PD law
        x_ref = direction_l(th_ref, ps_ref)
        lim_on = 0
        thrust_app = thrust
        if stage_only and qd > 0.0:
            vn = 1.0 / sqrt(v2)
            u_air = tuple((ub * axes_l[0][i] + vb * axes_l[1][i] + wb * axes_l[2][i]) * vn
                          for i in range(3))
            if (not burn_recovery and limiter is not None and t > sep + 1.0
                    and h <= rec_cfg.ignition_altitude_m and vz_up(se) < 0.0):
                # pad run: below the ignition altitude the un-propelled stage is held
                # base-first into the air flow (the guidance's zero-effort model)
                x_ref = (-u_air[0], -u_air[1], -u_air[2])
        if limiter is not None and stage_only and qd > 0.0:
            m_extra = (abs(x_thr - xcg) * t_thr * lim_thr
                       + max(xcg - x_pvp, 0.0) * thrust * sin_tvc_lim)
            mach_k = sqrt(v2) / a_snd_k
            x_req = x_ref
            x_ref, cdel = limiter.shape(x_ref, u_air, mach_k, qd, m_extra,
                                        atan2(sqrt(vb * vb + wb * wb), ub))
            lim_on = 1 if limiter.active else 0
            if aero_steer and limiter.base_side and thrust > 0.0 and phase >= RECOVERY:
                a_n, a_b = limiter.limits.limits(mach_k, qd, m_extra)
                cna = abs(stage_table.c_n_alpha(math.pi - 0.1, mach_k))
                a_req = tuple(x_req[i] * thrust / mass for i in range(3))
                x_ref, thrust_app = aero_propulsive_reference(
                    a_req, u_air, t_min, setup.thrust_max_n, mass, qd, s_ref, cna,
                    min(math.pi - a_b, max_tilt))
                lim_on = 2
                # low aerodynamic authority (Q S |C_N_alpha| << T, the last few hundred
                # metres): the inversion about -u_air is replaced, progressively, by the
                # guidance's own thrust vector.  Near touchdown the airspeed is a few m/s
                # and the air-relative direction is set by the gusts, not by the flight
                # path, while the normal force it would compensate is negligible.
                r_ap = qd * s_ref * cna / thrust
                if ap_blend is not None and r_ap < ap_blend[1]:
                    bb = max(0.0, (r_ap - ap_blend[0]) / (ap_blend[1] - ap_blend[0]))
                    xx = tuple((1.0 - bb) * x_req[i] + bb * x_ref[i] for i in range(3))
                    nx = 1.0 / sqrt(xx[0] ** 2 + xx[1] ** 2 + xx[2] ** 2)
                    x_ref = (xx[0] * nx, xx[1] * nx, xx[2] * nx)
                    thrust_app = (1.0 - bb) * thrust + bb * thrust_app
                    lim_on = 3
            elif lim_on and thrust > 0.0 and phase >= RECOVERY:
                # thrust along the axis flown: the guidance's magnitude projected on it,
                # the engine floor when the reference had to be moved by more than
                # thrust_gate (the side force would then dominate)
                thrust_app = (max(t_min, thrust * cdel) if cdel >= cos_gate
                              else (0.0 if engine_off_rejected else t_min))
        if (tilt_cap is not None and seq.phase == RECOVERY and thrust_app > 0.0
                and rec_cfg.t_final_s - t <= tilt_cap[0]):
            # terminal tilt cap: in the last seconds the thrust axis stays within
            # tilt_cap[1] of the pad vertical, with the thrust's vertical component kept
            cu = x_ref[0] * up_l[0] + x_ref[1] * up_l[1] + x_ref[2] * up_l[2]
            if cu < cos_tilt_cap:
                t_vert = thrust_app * max(cu, 0.0)
                x_ref = turn_towards(up_l, x_ref, tilt_cap[1])
                thrust_app = t_vert / cos_tilt_cap
        if rate_limit is not None:
            if x_cmd is None:
                x_cmd = x_ref
            else:
                x_cmd = turn_towards(x_cmd, x_ref, rate_limit * dt)
            x_ref = x_cmd
        mu_c = (xcg - x_pvp) * thrust_app / jn                                   # Eq. (24)
        mu_f = fin_effectiveness(fins.x_fin_m, xcg, qd, fins.area_m2, fins.c_fin_max,
                                 -alpha, jn)                                  # (28), (32)
        mu_fy = fin_effectiveness(fins.x_fin_m, xcg, qd, fins.area_m2, fins.c_fin_max,
                                  -beta, jn)                                  # (29), (32)
        mu_t = (x_thr - xcg) * t_thr / jn                                    # Eq. (36)
        # mode logic on the fins' authority |mu_f| at alpha_fin = 0 (a function of Q): a
        # transient alpha through 90 deg in the flip-over does not count as a "drop"
        mu_f_auth = mu_f_max_k * abs(fins.x_fin_m - xcg) * qd / jn
        mode = int(select_mode(mode, t, mu_f_auth, thrust_app, meco, sep, alloc))
        kp, kd = schedule.at(t)
        e_p, e_y = pointing_error(axes_l[0], axes_l[1], axes_l[2], x_ref)
        w_ref = filt.rate(x_ref)
        q_ref = w_ref[0] * axes_l[1][0] + w_ref[1] * axes_l[1][1] + w_ref[2] * axes_l[1][2]
        r_ref = w_ref[0] * axes_l[2][0] + w_ref[1] * axes_l[2][1] + w_ref[2] * axes_l[2][2]
        filt.advance(x_ref)
        if slew_rate is None or mode not in (Mode.FINS_THRUSTERS, Mode.THRUSTERS):
            m_p = kp * e_p + kd * (q_ref - q_r)
            m_y = kp * e_y + kd * (r_ref - r_r)
        else:
            # same law written as a rate command, saturated for large errors (slews)
            kr = kp / kd
            qc, rc = q_ref + kr * e_p, r_ref + kr * e_y
            nrm = sqrt(qc * qc + rc * rc)
            if nrm > slew_rate:
                qc, rc = qc * slew_rate / nrm, rc * slew_rate / nrm
            m_p = kd * (qc - q_r)
            m_y = kd * (rc - r_r)
        if mode == Mode.OPEN_LOOP:
            # Table 3: open loop from MECO to separation, controls held
            ty, tz, f1, f2, f3, f4, hy, hz = held[:8]
            m_p = m_y = 0.0
        else:
            ty, fy_, hy = allocate_channel(m_p, mode, mu_c, mu_f, mu_t, alloc)
            tz, fz_, hz = allocate_channel(m_y, mode, mu_c, mu_fy, mu_t, alloc)
            droll = k_phi_s * p_r                                             # Eq. (53)
            f1 = f2 = fy_
            f3, f4 = fz_ + droll, fz_ - droll
            # the applied values (the force model saturates at the mechanical limits)
            ty = max(-lim_tvc, min(lim_tvc, ty))
            tz = max(-lim_tvc, min(lim_tvc, tz))
            f1 = f2 = max(-lim_fin, min(lim_fin, f1))
            f3 = max(-lim_fin, min(lim_fin, f3))
            f4 = max(-lim_fin, min(lim_fin, f4))
            hy = max(-lim_thr, min(lim_thr, hy))
            hz = max(-lim_thr, min(lim_thr, hz))
            held = (ty, tz, f1, f2, f3, f4, hy, hz, 0.0)
        u = (thrust_app, ty, tz, f1, f2, f3, f4, hy, hz, wind_e[0], wind_e[1], wind_e[2],
             g_res[0], g_res[1], g_res[2], payload, coeffs)
        step = dt
        for tb in (meco, sep):
            if t < tb - 1e-9 < t + step:
                step = tb - t
        s1 = rk4(t, s, step, u)
        t1 = t + step
        if not all(math.isfinite(v) for v in s1):
            raise SimulationError("non-finite state in the closed-loop flight", time_s=t1,
                                  phase=PHASES[phase], quantity="state")
        se1 = to_ecef(t1, s1)
        rows_u.append((thrust_app, th_ref, ps_ref, phase, 0 if payload else 1, wne[0], wne[1]))
        th_c, ps_c = thrust_direction_angles(*x_ref)
        rows_c.append((th_ref, ps_ref, math.pi, th_c, ps_c, lim_on, e_p, e_y, ty, tz, f1, f2,
                       f3, f4, hy, hz,
                       mode, m_p, m_y, kp, kd, mu_c, mu_f, mu_fy, mu_t, p_r, q_r, r_r,
                       q_ref, r_ref))
        if seq.phase == RECOVERY or seq.frozen is not None:
            z0 = sum(up_r[i] * (se[i] - rp[i]) for i in range(3)) - contact_m
            z1 = sum(up_r[i] * (se1[i] - rp[i]) for i in range(3)) - contact_m
            name = "touchdown"
        else:
            z0 = altitude_fast(se[0], se[1], se[2], a_m, b_m)
            z1 = altitude_fast(se1[0], se1[1], se1[2], a_m, b_m)
            name = "impact"
        if t > meco and z0 > 0.0 >= z1:
            dz0 = sum(up_r[i] * se[3 + i] for i in range(3))
            dz1 = sum(up_r[i] * se1[3 + i] for i in range(3))
            frac = _hermite_root(z0, dz0, z1, dz1, step)
            se_c = _hermite_state(se, se[3:6], se1, se1[3:6], step, frac)
            s_c = tuple(a + frac * (b - a) for a, b in zip(s, s1))
            n = 1.0 / sqrt(sum(v * v for v in s_c[6:10]))
            s_c = s_c[:6] + tuple(v * n for v in s_c[6:10]) + s_c[10:]
            t = t + frac * step
            rows_t.append(t)
            rows_s.append(s_c)
            rows_e.append(se_c)
            events[name] = t
            outcome = name
            break
        s = s1
        t = t1
        rows_t.append(t)
        rows_s.append(s)
        rows_e.append(se1)
    rows_u.append(rows_u[-1])
    rows_c.append(rows_c[-1])
    u = np.array(rows_u, dtype=float)
    record = FlightRecord(t=np.array(rows_t), state=np.array(rows_e), thrust_n=u[:, 0],
                          theta_rad=u[:, 1], psi_rad=u[:, 2], phase=u[:, 3].astype(int),
                          stage_only=u[:, 4].astype(int), wind_ne=u[:, 5:7], events=events,
                          outcome=outcome, depleted=depleted)
    c = np.array(rows_c, dtype=float)
    si = np.array(rows_s, dtype=float)
    # the record carries the actual attitude (derive_columns computes alpha_eff, C_D, ...)
    C_b_l = np.einsum("nij,nkj,lk->nil", frames.quat_to_dcm(si[:, 6:10]),
                      frames.C_e_i(record.t), Cle)
    _, th_act, ps_act = frames.euler_from_C_b_l(C_b_l)
    record.theta_rad = th_act
    record.psi_rad = ps_act
    names = CONTROL_COLUMNS[:-4]
    ctl = {n: c[:, i] for i, n in enumerate(names)}
    ctl["allocation_mode"] = c[:, names.index("allocation_mode")].astype(int)
    # body rates: the state's (rates relative to ECI would differ by ~7e-5 rad/s)
    for i, n in enumerate(("q1", "q2", "q3", "q4")):
        ctl[n] = si[:, 6 + i]
    return record, ctl
