"""Closed-loop 6-DOF launch-and-recovery flight (Sec. IV, Sec. V.B, Fig. 13).

The mission of :mod:`rlvstab.missions.flight` (same guidance and sequencing: open-loop
ascent profile, MECO, separation, constant-rate flip-over, CTV recovery, terminal cut-off)
with the attitude no longer perfect: the guidance's ``theta_ref, psi_ref`` are tracked by the
PD law of Fig. 7 (:mod:`rlvstab.control.closed_loop_law`), the specific moments are
allocated to TVC, fins and cold-gas thrusters with Eqs. (54)-(55) in the modes of Table 3,
and every effector's force *and* moment enters the equations of motion.  The flight is the
one mission loop (:func:`rlvstab.missions.loop.fly_mission`) given the mission guidance and
the attitude mode :class:`~rlvstab.missions.closed_loop_attitude.ClosedLoopAttitude`.

Equations of motion (Eqs. 7-9, integrated in ECI as the paper)
-------------------------------------------------------------
State ``(r_i, v_i, q_b_i, w_b, m_prop)`` (14 floats)::

    dr_i/dt = v_i
    dv_i/dt = g_i + C_b_i^T (F_aero + F_TVC + F_fins + F_thr)_b / m          Eq. (7)
    dw_b/dt = J^-1 (M_aero + M_TVC + M_fins + M_thr - w_b x J w_b)           Eq. (8)
    dq_b_i/dt = 1/2 Xi(q) w_b                                                Eq. (9)
    dm_prop/dt = -T / (Isp g0)                                               Eq. (26)

:class:`~rlvstab.dynamics.rigid_body.RigidBody6DOF` (the right-hand side the NESC check
cases verify) with the booster model of :mod:`rlvstab.dynamics.booster`:
``J = diag(J_A, J_N, J_N)`` from the mass model (Eqs. 37-46), the body forces and
moments of :func:`rlvstab.vehicle.actuators.make_booster_model` (Eqs. 13-16, 21-23, 27-31,
34-35; deflections saturated at the vehicle's mechanical limits), gravity J2 analytic plus
the held EGM2008 residual (Eq. 5), the air velocity of Eq. (11) with the wind of Eq. (6).
The engine's RK4 with every input held over a control sample (zero-order hold); the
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
inversion, the reference model between guidance and PD law, slew-rate-limited PD, terminal
hold and tilt cap for the CTV laws, the RTLS boostback allocation mode, closed-loop DRL
pad, mode logic on the fins' authority) and the measurements behind them:
``docs/closed-loop-design.md``; the flight-quality indicators of the result
(``indicators["control"]["quality"]``): :mod:`rlvstab.missions.closed_loop_quality`.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from rlvstab import frames
from rlvstab.config.closed_loop import closed_loop_defaults
from rlvstab.control.allocation import AllocationConfig, Mode
from rlvstab.errors import ConfigError
from rlvstab.missions.closed_loop_attitude import (CONTROL_COLUMNS, ClosedLoopAttitude,
                                                  recovery_law_name)
from rlvstab.missions.closed_loop_attitude import control_rate_hz as control_rate_hz_used
from rlvstab.missions.closed_loop_quality import flight_quality
from rlvstab.missions.config import MissionConfig, load_mission, pad_at_impact_site
from rlvstab.missions.guidance import MissionGuidance
from rlvstab.missions.loop import fly_mission
from rlvstab.missions.runner import (apply_pad_offset, build_setup, make_wind, recovery_pad,
                                     reignition_state_ecef)
from rlvstab.missions.setup import wind_history_ecef
from rlvstab.vehicle.angles import aero_angles_array
from rlvstab.vehicle.mass import mass_model

__all__ = [
    "CONTROL_COLUMNS",
    "REFERENCE_SHAPER",
    "closed_loop_ballistic_pad",
    "simulate_closed_loop",
]

#: The closed loop's keyword defaults, in SI: ``rlvstab/data/control/closed_loop.toml``
#: (read and validated by :func:`rlvstab.config.closed_loop.closed_loop_defaults`).
_D = closed_loop_defaults()

#: Reference model between the guidance and the attitude loop after separation
#: (:class:`~rlvstab.control.closed_loop_law.ReferenceShaper`): natural frequency (rad/s),
#: damping, rate limit (rad/s), acceleration limit (rad/s^2); the options file's
#: ``[reference_shaper]`` (measured choice, ``docs/closed-loop-design.md``: 3 rad/s, 1,
#: 20 deg/s, 20 deg/s^2).
REFERENCE_SHAPER = _D["reference_shaper"]


def closed_loop_ballistic_pad(vehicle, mission, theta_end, schedule, alloc,
                              sigma_d_s=_D["sigma_d_s"], k_phi_s=_D["k_phi_s"],
                              control_rate_hz=None, alpha_limiter=_D["alpha_limiter"],
                              trim_margin=_D["trim_margin"],
                              slew_rate_radps=_D["slew_rate_radps"], *,
                              store=None, reference_shaper=REFERENCE_SHAPER):
    """Un-propelled impact site of the attitude-controlled stage (closed-loop DRL pad).

    The DRL pad is the stage's un-propelled impact site (Sec. III.A).  Under perfect
    attitude the stage is held at the flip-over's end pitch down to the ground and glides
    at angles of attack it could not trim; with the attitude dynamics and the limiter the
    stage comes down base-first, tens of km shorter.  This flies the closed loop without
    the recovery burn (no wind, nominal vehicle) and returns the impact point as a fixed
    pad, with the mission's pad offsets applied.  Memoised in ``store`` (if given) on the
    content of every input.  The options are :func:`simulate_closed_loop`'s (defaults: the
    options file ``rlvstab/data/control/closed_loop.toml``).

    Returns
    -------
    (Pad, dict)
        The pad and a summary ``{"latitude_rad", "longitude_rad", "impact_s",
        "mode": "closed-loop"}``.
    """
    args = (vehicle, mission, theta_end, schedule, alloc, sigma_d_s, k_phi_s,
            control_rate_hz, alpha_limiter, trim_margin, slew_rate_radps, reference_shaper)
    if store is None:
        return _closed_loop_ballistic_pad(*args)
    # the schedule enters the key by its gains (its arrays hash in one piece)
    key = (vehicle, mission, theta_end, schedule.t_s, schedule.kp, schedule.kd) + args[4:]
    return store.get("closed-loop-pad", key,
                     lambda: _closed_loop_ballistic_pad(*args, store=store))


def _closed_loop_ballistic_pad(vehicle, mission, theta_end, schedule, alloc, sigma_d_s,
                               k_phi_s, control_rate_hz, alpha_limiter, trim_margin,
                               slew_rate_radps, reference_shaper, store=None):
    from rlvstab.missions.config import Pad
    setup = build_setup(vehicle, mission, wind=None, pad=None)
    rec, _ = _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc,
                              sigma_d_s, k_phi_s, control_rate_hz, None, alpha_limiter,
                              trim_margin, burn_recovery=False,
                              slew_rate=slew_rate_radps, store=store,
                              shaper=reference_shaper)
    if rec.outcome != "impact":
        raise ConfigError("the closed-loop ballistic stage does not come down before t_f + "
                          "overrun; cannot place the recovery pad (give a fixed pad)",
                          source=mission.source, key="pad.mode")
    lat, lon, _ = frames.ecef_to_geodetic_scalar(*rec.state[-1, :3])
    info = {"latitude_rad": lat, "longitude_rad": lon, "impact_s": rec.events["impact"],
            "flip_end_theta_rad": theta_end, "mode": "closed-loop",
            "reignition": reignition_state_ecef(setup, rec)}
    if pad_at_impact_site(mission):
        lat, lon = apply_pad_offset(lat, lon, vehicle.site.azimuth_rad, mission.pad)
    else:  # reachable pad of the convex law, short of this impact site along the track
        info["reach"] = _reachable_offset(vehicle, mission, rec, Pad("fixed", lat, lon, 0.0))
        lat, lon = apply_pad_offset(lat, lon, vehicle.site.azimuth_rad, Pad(
            "ballistic", offset_downrange_m=info["reach"]["offset_downrange_m"],
            offset_crossrange_m=info["reach"]["offset_crossrange_m"]))
    return Pad("fixed", lat, lon, 0.0), info


def _reachable_offset(vehicle, mission, record, site) -> dict:
    """Offset of the convex law's ``reachable`` pad from the closed-loop impact ``site``:
    the mission's ``[pad] short_of_impact_m`` back along the closed-loop ground track, or
    the scan of :func:`rlvstab.missions.pads.reachable_pad_offset` from the closed-loop
    re-ignition state (the perfect-attitude flight comes down elsewhere)."""
    from rlvstab.missions import pads
    from rlvstab.missions.guidance import RECOVERY_LAWS
    setup = build_setup(vehicle, mission, pad=site)
    if math.isfinite(mission.pad.short_of_impact_m):
        return dict(pads.along_track_offset(setup, record, mission.pad.short_of_impact_m),
                    source="pad.short_of_impact_m (closed-loop ground track)")
    law = RECOVERY_LAWS["convex"](setup, mission.recovery)
    return dict(pads.reachable_pad_offset(setup, record, law, mission.pad),
                source="scan (closed-loop re-ignition state)")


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
                         *, wn: float = 4.0, zeta: float = 0.8,
                         sigma_d_s: float = _D["sigma_d_s"], k_phi_s: float = _D["k_phi_s"],
                         control_rate_hz: float | None = None,
                         allocation=None, pad=None,
                         reference_rate_limit_radps: float | None = None,
                         alpha_limiter: bool = _D["alpha_limiter"],
                         trim_margin: float = _D["trim_margin"],
                         pad_mode: str = "closed-loop",
                         slew_rate_radps: float | None = _D["slew_rate_radps"],
                         terminal_hold_s: float = _D["terminal_hold_s"],
                         aero_authority_blend: tuple | None = _D["aero_authority_blend"],
                         terminal_tilt_window_s: float = _D["terminal_tilt_window_s"],
                         terminal_tilt_max_rad: float = _D["terminal_tilt_max_rad"],
                         store=None, reference_shaper: tuple | None = REFERENCE_SHAPER,
                         pad_schedule=None, plan=None):
    """Fly a mission with the attitude dynamics and the attitude control in the loop.

    The defaults of the control options (``sigma_d_s`` to ``reference_shaper``, the
    values quoted below) are the options file ``rlvstab/data/control/closed_loop.toml``'s
    (:func:`rlvstab.config.closed_loop.closed_loop_defaults`, degrees there in ``*_deg``
    keys).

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
    reference_shaper : (float, float, float, float) or None
        After separation the guidance's direction passes through the second-order
        reference model :class:`~rlvstab.control.closed_loop_law.ReferenceShaper`
        ``(wn_radps, zeta, rate_max_radps, acc_max_radps2)`` before the PD law, so the
        reference is continuous with a continuous rate at guidance updates and re-plans
        (no proportional or derivative kick).  Default :data:`REFERENCE_SHAPER`; ``None``
        feeds the guidance's direction as it is (the previous behaviour).
    pad_mode : {'closed-loop', 'perfect'}
        For a mission whose pad is the stage's un-propelled impact site (DRL): place it
        where the attitude-controlled stage comes down without the recovery burn
        (:func:`closed_loop_ballistic_pad`, default), or where the perfect-attitude stage
        does (the pad of :func:`rlvstab.missions.simulate_mission`).  Ignored when ``pad``
        is given or the mission's pad is fixed.
    store : rlvstab.studies.Store, optional
        Memo of the pads (the ballistic runs), owned by the caller.
    pad_schedule : GainSchedule, optional
        Gains of the un-propelled closed-loop run that places the pad
        (:func:`closed_loop_ballistic_pad`; default ``schedule``).  The pad is a site
        chosen before the flight: :func:`rlvstab.studies.schedules.simulate_closed_loop`
        places it with the schedule designed on the perfect-attitude flight, so every
        flight of a gain iteration lands on the same pad, and its re-ignition state is
        the convex law's nominal start (one time-of-flight search; each flight re-plans
        from its own state).  Measured on the DRL: the pads of the 8 flights of a gain
        iteration placed with their own schedules lie within 80 m of each other along
        the track, and each searched its first plan again (8-14 s each).
    plan : RecoveryPlan, optional
        Pad, flip-over end pitch and ballistic summary planned beforehand on the nominal
        vehicle (a Monte-Carlo campaign's :func:`rlvstab.campaign.run.MissionRun.prepare`);
        its re-ignition state is the convex law's nominal start, so a run re-plans from
        the memoised first plan instead of searching.  Overrides ``pad`` and ``pad_mode``.

    Returns
    -------
    MissionResult
        Same shape as :func:`rlvstab.missions.simulate_mission` (``indicators["attitude"]
        == "closed-loop"``) with the extra columns :data:`CONTROL_COLUMNS`.
    """
    from rlvstab.missions.results import MissionResult, build_result
    from rlvstab.sim.trajectory import Trajectory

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
    if recovery_law_name(mission.recovery) == "convex":
        # the hold and the tilt cap are the CTV's terminal rules, keyed on the mission's
        # fixed t_f: the convex law chooses its own touchdown time and stops re-planning
        # before it (its follower's replan_min_t_go_s)
        terminal_hold_s, terminal_tilt_window_s = 0.0, 0.0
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
    if plan is not None:
        pad_c, theta_end, bal = plan
        pad = pad_c
    else:
        pad_c, theta_end, bal = recovery_pad(vehicle, mission, store)
    pad_given = pad
    if pad is None:
        pad = pad_c
        if pad_mode == "closed-loop" and mission.pad.mode != "fixed":
            pad, bal = closed_loop_ballistic_pad(vehicle, mission, theta_end,
                                                 schedule if pad_schedule is None
                                                 else pad_schedule, alloc,
                                                 sigma_d_s, k_phi_s, control_rate_hz,
                                                 alpha_limiter, trim_margin,
                                                 slew_rate_radps, store=store,
                                                 reference_shaper=reference_shaper)
    elif pad_mode not in ("closed-loop", "perfect"):
        raise ConfigError("pad_mode must be 'closed-loop' or 'perfect'", key="pad_mode",
                          value=pad_mode)
    wind_model = make_wind(wind, seed, mission.dt_s) if isinstance(wind, str) else wind
    setup = build_setup(vehicle, mission, wind=wind_model, pad=pad)
    # planning inputs of a law that plans at re-ignition (the convex law's first plan)
    setup.memo, setup.nominal_reignition = store, (bal or {}).get("reignition")
    setup.attitude = "closed-loop"   # the convex law's terminal flare (ConvexLaw)
    t_setup = _time.perf_counter() - wall0
    rec, ctl = _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc,
                                sigma_d_s, k_phi_s, control_rate_hz,
                                reference_rate_limit_radps, alpha_limiter, trim_margin,
                                slew_rate=slew_rate_radps,
                                terminal_hold_s=float(terminal_hold_s), store=store,
                                ap_blend=ap_blend, tilt_cap=tilt_cap,
                                shaper=reference_shaper)
    t_fly = _time.perf_counter() - wall0 - t_setup
    res = build_result(vehicle, mission, setup, rec, attitude="closed-loop", wind=wind_name,
                       seed=seed, pad=pad, ballistic=bal, flip_end_theta_rad=theta_end)
    tr = res.trajectory
    cols = dict(tr.columns)
    cols.update(_attitude_columns(setup, rec, ctl))
    cols.update(ctl)
    meta = dict(res.meta)
    meta.update(attitude="closed-loop",
                control_rate_hz=control_rate_hz_used(mission, control_rate_hz),
                wn=float(schedule.wn), zeta=float(schedule.zeta),
                sigma_d_s=float(sigma_d_s), k_phi_s=float(k_phi_s),
                allocation={k: getattr(alloc, k) for k in alloc.__dataclass_fields__},
                reference_rate_limit_radps=reference_rate_limit_radps,
                alpha_limiter=bool(alpha_limiter), trim_margin=float(trim_margin),
                slew_rate_radps=slew_rate_radps, terminal_hold_s=float(terminal_hold_s),
                aero_authority_blend=ap_blend, contact_height_m=mission.landing_contact_m,
                terminal_tilt_window_s=float(terminal_tilt_window_s),
                terminal_tilt_max_rad=float(terminal_tilt_max_rad),
                reference_shaper=(None if reference_shaper is None
                                  else [float(v) for v in reference_shaper]),
                wall_time_fly_s=t_fly, wall_time_total_s=_time.perf_counter() - wall0)
    traj = Trajectory(time_s=tr.time_s, columns=cols, events=tr.events, phases=tr.phases,
                      meta=meta)
    ind = dict(res.indicators)
    ind["control"] = _control_indicators(traj, mission)
    ind["control"]["quality"] = flight_quality(
        traj.columns, traj.time_s, mission.separation_s, alloc.fin_primary_max_rad,
        vehicle.engine.tvc_max_rad, allocation=alloc)
    pad_info = dict(res.pad)
    if mission.pad.mode != "fixed" and pad_given is None:
        pad_info["placement"] = pad_mode
    return MissionResult(trajectory=traj, indicators=ind, pad=pad_info, meta=meta)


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
    # tilt of the body axis from the recovery pad's vertical (touchdown attitude)
    up_l = np.asarray(setup.C_l_e) @ np.asarray(setup.C_r_e[2])
    tilt = np.arccos(np.clip(C_b_l[:, 0, :] @ up_l, -1.0, 1.0))
    v_e = rec.state[:, 3:6]
    w_e = wind_history_ecef(setup, rec.wind_ne)
    v_air_l = (v_e - w_e) @ np.asarray(setup.C_l_e).T
    vb = np.einsum("nij,nj->ni", C_b_l, v_air_l)
    alpha, beta, _ = aero_angles_array(vb)                   # Eq. (12)
    return {"phi_rad": phi, "theta_rad": theta, "psi_rad": psi, "alpha_rad": alpha,
            "beta_rad": beta, "tilt_pad_rad": tilt}


def _fly_closed_loop(vehicle, setup, mission, theta_end, schedule, alloc, sigma_d_s,
                     k_phi_s, control_rate_hz, rate_limit, use_limiter=_D["alpha_limiter"],
                     trim_margin=_D["trim_margin"], burn_recovery=True, slew_rate=None,
                     terminal_hold_s=0.0, ap_blend=None, tilt_cap=None, store=None,
                     shaper=None):
    """The mission guidance and the closed-loop attitude mode through the one flight loop.

    Returns
    -------
    (FlightRecord, dict)
        The record and the control columns.
    """
    attitude = ClosedLoopAttitude(vehicle, setup, mission, schedule, alloc, sigma_d_s,
                                  k_phi_s, control_rate_hz_used(mission, control_rate_hz),
                                  rate_limit=rate_limit, use_limiter=use_limiter,
                                  trim_margin=trim_margin, burn_recovery=burn_recovery,
                                  slew_rate=slew_rate, ap_blend=ap_blend, tilt_cap=tilt_cap,
                                  store=store, shaper=shaper)
    guidance = MissionGuidance(setup, burn_recovery, True, theta_end, 0.0, closed_loop=True)
    return fly_mission(setup, guidance, attitude, attitude.initial_state(vehicle), 0.0,
                       terminal_hold_s=terminal_hold_s)
