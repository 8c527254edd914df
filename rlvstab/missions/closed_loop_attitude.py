"""Closed-loop attitude control (Sec. IV, V.B) as an attitude mode of the flight loop.

:class:`ClosedLoopAttitude` tracks the guidance's thrust direction with the PD law of
Fig. 7 (:mod:`rlvstab.control.closed_loop_law`), allocates the specific moments to TVC,
fins and cold-gas thrusters with Eqs. (54)-(55) in the modes of Table 3, and integrates
the booster's 6-DOF equations (:func:`rlvstab.dynamics.booster.booster_6dof`, the
:class:`~rlvstab.dynamics.rigid_body.RigidBody6DOF` the NESC check cases verify) with the
engine's RK4, every input held over a control sample, the quaternion renormalised after
each step.  The reference shaping after separation (trim-feasible limiter,
aero-propulsive inversion and its blend, terminal tilt cap, then the second-order
reference model), the slew-rate-limited PD and the RTLS boostback mode 6 are described in
``docs/closed-loop-design.md``.  A recovery law that plans with the stage's aerodynamics
(``convex``) is tracked as it commands in the recovery burn.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab import frames
from rlvstab.config.closed_loop import closed_loop_defaults
from rlvstab.control.allocation import Mode, select_mode
from rlvstab.control.closed_loop_law import (
    AlphaLimiter,
    ChannelAllocator,
    ReferenceFilter,
    ReferenceShaper,
    TrimLimits,
    aero_propulsive_reference,
    direction_l,
    pointing_error,
    turn_onto,
    turn_towards,
)
from rlvstab.control.pd import pd_moment, roll_damping, trim_feedforward
from rlvstab.dynamics.booster import BoosterInput, booster_6dof
from rlvstab.dynamics.translational import altitude_fast
from rlvstab.errors import ConfigError
from rlvstab.frames import quat_to_dcm_scalar
from rlvstab.guidance.ctv import thrust_direction_angles
from rlvstab.guidance.flip import boostback_schedule
from rlvstab.missions.setup import RECOVERY
from rlvstab.sim.engine import unrolled_rk4_step
from rlvstab.vehicle.angles import aero_angles
from rlvstab.vehicle.fins import mu_f as fin_mu_f
from rlvstab.vehicle.mass import mass_model
from rlvstab.vehicle.thrusters import mu_t as thruster_mu_t
from rlvstab.vehicle.tvc import mu_c as tvc_mu_c

__all__ = ["CONTROL_COLUMNS", "STATE_NAMES", "ClosedLoopAttitude", "boostback_window",
           "recovery_law_name"]

#: Columns added to the mission trajectory by the closed loop.
CONTROL_COLUMNS = (
    "theta_ref_rad", "psi_ref_rad", "phi_ref", "theta_cmd_rad", "psi_cmd_rad",
    "alpha_limiter_active", "e_pitch_rad", "e_yaw_rad",
    "beta_tvc_y_rad", "beta_tvc_z_rad", "beta_fin_1_rad", "beta_fin_2_rad",
    "beta_fin_3_rad", "beta_fin_4_rad", "beta_thr_y", "beta_thr_z", "allocation_mode",
    "m_ctr_pitch", "m_ctr_yaw", "kp", "kd", "mu_c", "mu_f", "mu_f_yaw", "mu_t",
    "p_radps", "q_radps", "r_radps", "q_ref_radps", "r_ref_radps",
    "q1", "q2", "q3", "q4")

#: Names of the 14 plant states (ECI position/velocity, quaternion, body rates, propellant).
STATE_NAMES = ("r_i_x", "r_i_y", "r_i_z", "v_i_x", "v_i_y", "v_i_z", "q1", "q2", "q3", "q4",
               "p", "q", "r", "propellant")

_RK4_14 = unrolled_rk4_step(14)

#: Defaults of the options (``use_limiter``, ``trim_margin``, ``thrust_gate_rad``) in SI:
#: ``rlvstab/data/control/closed_loop.toml``.
_D = closed_loop_defaults()


def control_rate_hz(mission, rate_hz):
    """Controller rate actually used, Hz (default: the mission step, 10 Hz)."""
    return float(rate_hz) if rate_hz else 1.0 / mission.dt_s


def boostback_window(mission):
    """RTLS: ``(t_flip, t_burn_end)``, the window of the allocation mode 6 (the guidance's
    own closed-loop schedule, :func:`rlvstab.guidance.flip.boostback_schedule`: the fast
    flip from the ascent's MECO pitch to the boostback pitch, then the burn, or with
    ``[boostback] closed_loop_flip_rate_deg_s`` the burn from the start of the flip);
    ``None`` for a mission without a boostback.
    """
    bb = mission.boostback
    if bb is None:
        return None
    t0 = mission.separation_s + mission.flip_delay_s
    theta_sep = mission.ascent.reference(mission.meco_s)[0]
    sched = boostback_schedule(t0, theta_sep, bb.theta_rad, bb.flip_rate(True),
                               bb.duration_s, bb.burn_in_flip(True))
    return (sched[0], sched[3])


def recovery_law_name(recovery):
    """The mission's recovery guidance name (``guidance``, or its alias ``terminal_law``)."""
    return getattr(recovery, "guidance", None) or recovery.terminal_law


class ClosedLoopAttitude:
    """PD attitude control, allocation and actuators on the booster's 6-DOF.

    Parameters are those of :func:`rlvstab.missions.closed_loop.simulate_closed_loop`
    (``rate_limit`` is its ``reference_rate_limit_radps``, ``use_limiter`` its
    ``alpha_limiter``); ``burn_recovery=False`` flies the pad run (below the ignition
    altitude the stage is held base-first into the air flow); ``store`` memoises the
    trim limits of the reference shaping (they depend on the vehicle only);
    ``compiled=True`` integrates with the numba-compiled step of
    :mod:`rlvstab.missions.booster_kernel` when numba is installed (bit-identical to the
    Python RK4, which ``compiled=False`` or a missing numba uses).
    """

    name = "closed-loop"
    state_names = STATE_NAMES
    refine_terminal_step = False

    def __init__(self, vehicle, setup, mission, schedule, alloc, sigma_d_s, k_phi_s,
                 control_rate, rate_limit=None, use_limiter=_D["alpha_limiter"],
                 trim_margin=_D["trim_margin"], thrust_gate_rad=_D["thrust_gate_rad"],
                 burn_recovery=True,
                 engine_off_rejected=True, aero_steer=True, slew_rate=None,
                 max_tilt=math.pi, ap_blend=None, tilt_cap=None, store=None, compiled=True,
                 shaper=None):
        env = setup.env
        rec = mission.recovery
        self.setup, self.mission, self.env = setup, mission, env
        self.schedule, self.alloc, self.k_phi_s = schedule, alloc, k_phi_s
        self._allocator = ChannelAllocator(alloc)
        self.rate_limit, self.burn_recovery = rate_limit, burn_recovery
        self.engine_off_rejected, self.aero_steer = engine_off_rejected, aero_steer
        self.slew_rate, self.max_tilt, self.ap_blend = slew_rate, max_tilt, ap_blend
        self.tilt_cap = tilt_cap
        # a recovery law that plans with the stage's aerodynamics (convex) is tracked as it
        # commands: no trim projection, no aero-propulsive inversion on top of its own
        self.track_recovery = recovery_law_name(rec) == "convex"
        convex = rec.convex
        #: Dynamic pressure above which the convex law's unpowered descent is held base
        #: first into the flow, Pa (the mission's ``descent_base_first_q_kpa``).
        self.descent_base_first_q_pa = convex.descent_base_first_q_pa
        #: Dynamic pressure above which the recovery's reference is shaped relative to the
        #: air flow, Pa (the mission's ``shaper_air_frame_q_kpa``; 0: off).
        self.air_frame_q_pa = convex.shaper_air_frame_q_pa if self.track_recovery else 0.0
        #: Time constant of the air-flow direction that carries the frame, s (0: the flow
        #: as it is); the filtered direction (pad frame) while the frame is on.
        self.air_frame_tau_s = convex.shaper_air_frame_tau_s
        self._flow_l = None
        #: trim feed-forward's fade of dynamic pressure (low, high), Pa, or None: off (the
        #: mission's ``trim_feedforward_q_min_kpa`` / ``_full_kpa``; convex law only)
        ff = (convex.trim_feedforward_q_low_pa, convex.trim_feedforward_q_high_pa)
        self.trim_ff_q_pa = ff if self.track_recovery and ff[1] > 0.0 else None
        self.hold_nose_ascending = bool(mission.flip_hold_to_apogee)
        self.shaper = (None if shaper is None
                       else ReferenceShaper(*shaper, dt_s=1.0 / control_rate))
        self.system = booster_6dof(vehicle, env)
        self._f = self.system.derivatives
        self._kernel = None
        if compiled:
            from rlvstab.missions.booster_kernel import compiled_booster_step  # numba: lazy
            self._kernel = compiled_booster_step(self.system)
        self.mm = mass_model(vehicle)
        self._mm_last = None
        self.lim_tvc = vehicle.engine.tvc_max_rad
        self.lim_fin = vehicle.fins.max_deflection_rad
        self.lim_thr = vehicle.thrusters.max_command
        self.fins = vehicle.fins
        self.x_pvp = vehicle.engine.x_pvp_m
        self.x_thr, self.t_thr = vehicle.thrusters.x_thr_m, vehicle.thrusters.thrust_n
        self.L = setup.C_l_e
        self.meco, self.sep = mission.meco_s, mission.separation_s
        dt = 1.0 / control_rate
        n_guid = max(1, int(round((1.0 / rec.guidance_rate_hz) / dt)))
        if abs(n_guid * dt - 1.0 / rec.guidance_rate_hz) > 1e-9:
            raise ConfigError("control_rate_hz must be a multiple of the guidance rate "
                              f"({rec.guidance_rate_hz} Hz)", key="control_rate_hz",
                              value=1.0 / dt)
        self.step_s = dt
        self.filt = ReferenceFilter(sigma_d_s, dt)
        self.limiter = None
        if use_limiter:
            if not (0.0 < trim_margin <= 1.0):
                raise ConfigError(f"trim_margin must be in (0, 1], got {trim_margin!r}",
                                  key="trim_margin", value=trim_margin)
            m_prop_sep = float(vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg
                               - mission.ascent.impulse_ns(self.meco) * env.inv_isp_g0)
            x_cg_sep = self.mm(max(m_prop_sep, 0.0), False)[1]
            args = (vehicle.aero.first_stage, vehicle, x_cg_sep, alloc.fin_primary_max_rad,
                    trim_margin)
            limits = (TrimLimits(*args) if store is None else
                      store.get("trim-limits", args[1:], lambda: TrimLimits(*args)))
            self.limiter = AlphaLimiter(limits)
        self.sin_tvc_lim = math.sin(alloc.tvc_primary_high_thrust_rad)
        self.cos_gate = math.cos(thrust_gate_rad)
        self.stage_table = vehicle.aero.first_stage
        self.s_ref = vehicle.aero.s_ref_m2
        self.t_min = setup.thrust_min_n
        self.x_cmd = None              # rate-limited reference direction (optional)
        up_r = setup.C_r_e[2]
        self.up_pad_e = up_r
        # recovery-pad vertical in L (the pads' verticals differ by the Earth's curvature)
        self.up_l = tuple(float(v) for v in np.asarray(setup.C_l_e) @ np.asarray(up_r))
        self.cos_tilt_cap = math.cos(tilt_cap[1]) if tilt_cap is not None else 1.0
        self.mode = None
        self.held = (0.0,) * 8         # ty, tz, f1..f4, hy, hz (open-loop mode)
        self.boostback_s = boostback_window(mission)
        # the burn in the flip: the shaper's rate (and acceleration, in proportion) raised
        # to the flip's rate over the boostback window, if it is faster
        self._shaper_limits = self._bb_shaper_limits = None
        bb = mission.boostback
        if self.shaper is not None and bb is not None and bb.burn_in_flip(True):
            sh = self.shaper
            self._shaper_limits = (sh.rate_max, sh.acc_max)
            k = max(1.0, bb.flip_rate(True) / sh.rate_max)
            self._bb_shaper_limits = (k * sh.rate_max, k * sh.acc_max)

    # ------------------------------------------------------------------ plant
    def initial_state(self, vehicle):
        """On the pad, Earth-fixed, Eq. (3), ``w_b(0) = C_b_i(0) Omega``, tanks full."""
        W = self.env.omega
        r0 = self.setup.r_launch_e
        q0 = frames.quat_b_i_from_pad_euler(math.pi, math.pi / 2.0, 0.0,
                                            np.asarray(self.L), 0.0)
        w0 = frames.quat_to_dcm(q0) @ np.array([0.0, 0.0, W])
        return (r0[0], r0[1], r0[2], -W * r0[1], W * r0[0], 0.0,
                *(float(v) for v in q0), *(float(v) for v in w0),
                float(vehicle.tanks.fuel_mass_kg + vehicle.tanks.oxidizer_mass_kg))

    def ecef(self, t, s):
        """``(x, y, z, vx, vy, vz, m_prop)``: ECEF position, Earth-relative velocity."""
        W = self.env.omega
        ang = W * t
        c, sn = math.cos(ang), math.sin(ang)
        rx, ry, rz, vx, vy, vz = s[0:6]
        vrx, vry = vx + W * ry, vy - W * rx
        return (c * rx + sn * ry, -sn * rx + c * ry, rz, c * vrx + sn * vry,
                -sn * vrx + c * vry, vz, s[13])

    def _mass_point(self, m_prop_kg, payload):
        """:attr:`mm` at ``(m_prop_kg, payload)``, the last point kept: the guidance update
        (:meth:`mass_kg`) and the control step that follows it ask for the same one (the
        same float object of the state and the same flag; anything else is computed)."""
        last = self._mm_last
        if last is not None and last[0] is m_prop_kg and last[1] is payload:
            return last[2]
        out = self.mm(m_prop_kg, payload)
        self._mm_last = (m_prop_kg, payload, out)
        return out

    def mass_kg(self, s, stage_only):
        """Vehicle mass, kg (Eq. 37)."""
        return self._mass_point(s[13], not stage_only)[0]

    def step(self, t, s, dt, u):
        """One RK4 step of the 6-DOF, quaternion renormalised, propellant floored at 0."""
        out = (self._kernel(t, s, u, dt) if self._kernel is not None
               else _RK4_14(self._f, t, s, u, dt))
        n = 1.0 / math.sqrt(out[6] ** 2 + out[7] ** 2 + out[8] ** 2 + out[9] ** 2)
        out[6] *= n
        out[7] *= n
        out[8] *= n
        out[9] *= n
        out[13] = max(out[13], 0.0)
        return out

    def interpolate(self, s0, s1, frac, s_e):
        """Plant state at a fraction of the step (linear, quaternion renormalised)."""
        s_c = [a + frac * (b - a) for a, b in zip(s0, s1)]
        n = 1.0 / math.sqrt(sum(v * v for v in s_c[6:10]))
        return s_c[:6] + [v * n for v in s_c[6:10]] + s_c[10:]

    # ------------------------------------------------------------------ control
    def _axes(self, t, s):
        """Body axes (rows of C_b_i) in ECEF and in the launch-pad frame L, and C_b_i."""
        c = quat_to_dcm_scalar(*s[6:10])
        ang = self.env.omega * t
        ca, sa = math.cos(ang), math.sin(ang)
        L = self.L
        axes_l = []
        for (u0, u1, u2) in ((c[0], c[1], c[2]), (c[3], c[4], c[5]), (c[6], c[7], c[8])):
            e0, e1, e2 = ca * u0 + sa * u1, -sa * u0 + ca * u1, u2
            axes_l.append((L[0][0] * e0 + L[0][1] * e1 + L[0][2] * e2,
                           L[1][0] * e0 + L[1][1] * e1 + L[1][2] * e2,
                           L[2][0] * e0 + L[2][1] * e1 + L[2][2] * e2))
        return c, ca, sa, axes_l

    def control(self, t, s, se, command, wind_e, g_res, stage_only, coeffs):
        """Held input of the step from the guidance command (Fig. 7, Eqs. 24-36, 53-55)."""
        thrust, th_ref, ps_ref, phase = command
        fins = self.fins
        W = self.env.omega
        payload = not stage_only
        mass, xcg, _, jn = self._mass_point(s[13], payload)
        c, ca, sa, axes_l = self._axes(t, s)
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = c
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
        h = altitude_fast(se[0], se[1], se[2], self.env.a_m, self.env.b_m)
        if h < self.env.h_aero_max_m and v2 > 0.0:
            rho_k, a_snd_k = self.env.density_sound(h)
            qd = 0.5 * rho_k * v2
            alpha, beta, alpha_eff = aero_angles(ub, vb, wb)
        else:
            qd = alpha = beta = alpha_eff = 0.0
        x_ref, thrust_app, lim_on, u_air = self._reference(
            t, se, thrust, th_ref, ps_ref, phase, stage_only, qd, v2, ub, vb, wb, axes_l, h,
            mass, xcg, a_snd_k if qd > 0.0 else 1.0, alpha_eff)
        mu_c = tvc_mu_c(xcg, self.x_pvp, thrust_app, jn)                        # Eq. (24)
        mu_f = fin_mu_f(fins.x_fin_m, xcg, qd, fins.area_m2, fins.c_fin_max, -alpha,
                        jn)                                                 # Eqs. (28), (32)
        mu_fy = fin_mu_f(fins.x_fin_m, xcg, qd, fins.area_m2, fins.c_fin_max, -beta,
                         jn)                                                # Eqs. (29), (32)
        mu_t = thruster_mu_t(self.x_thr, xcg, self.t_thr, jn)                   # Eq. (36)
        # mode logic on the fins' authority |mu_f| at alpha_fin = 0 (a function of Q): a
        # transient alpha through 90 deg in the flip-over does not count as a "drop"
        mu_f_auth = abs(fin_mu_f(fins.x_fin_m, xcg, qd, fins.area_m2, fins.c_fin_max, 0.0,
                                 jn))
        self.mode = mode = int(select_mode(self.mode, t, mu_f_auth, thrust_app, self.meco,
                                           self.sep, self.alloc, self.boostback_s,
                                           mu_c=mu_c))
        kp, kd = self.schedule.at(t)
        e_p, e_y = pointing_error(axes_l[0], axes_l[1], axes_l[2], x_ref)
        w_ref = self.filt.rate(x_ref)
        q_ref = w_ref[0] * axes_l[1][0] + w_ref[1] * axes_l[1][1] + w_ref[2] * axes_l[1][2]
        r_ref = w_ref[0] * axes_l[2][0] + w_ref[1] * axes_l[2][1] + w_ref[2] * axes_l[2][2]
        self.filt.advance(x_ref)
        m_p, m_y = self._pd(mode, kp, kd, e_p, e_y, q_ref, r_ref, q_r, r_r)
        if (self.trim_ff_q_pa is not None and phase >= RECOVERY and u_air is not None
                and (mode == Mode.FINS_TVC or mode == Mode.TVC_FINS)):
            m_p, m_y = self._trim_feedforward(t, qd, axes_l, u_air, e_p, e_y, m_p, m_y)
        if mode == Mode.OPEN_LOOP:
            # Table 3: open loop from MECO to separation, controls held
            ty, tz, f1, f2, f3, f4, hy, hz = self.held
            m_p = m_y = 0.0
        else:
            ty, tz, f1, f2, f3, f4, hy, hz = self._allocate(
                m_p, m_y, mode, mu_c, mu_f, mu_fy, mu_t, p_r,
                thrust_app < self.alloc.high_thrust_n)
            self.held = (ty, tz, f1, f2, f3, f4, hy, hz)
        u = BoosterInput(thrust_app, ty, tz, f1, f2, f3, f4, hy, hz, wind_e, g_res, payload,
                         coeffs)
        th_c, ps_c = thrust_direction_angles(*x_ref)
        row = (th_ref, ps_ref, math.pi, th_c, ps_c, lim_on, e_p, e_y, ty, tz, f1, f2, f3, f4,
               hy, hz, mode, m_p, m_y, kp, kd, mu_c, mu_f, mu_fy, mu_t, p_r, q_r, r_r, q_ref,
               r_ref)
        return u, thrust_app, th_ref, ps_ref, row

    def _reference(self, t, se, thrust, th_ref, ps_ref, phase, stage_only, qd, v2, ub, vb,
                   wb, axes_l, h, mass, xcg, a_snd, alpha_eff):
        """Pointing reference in L and the thrust to apply (the shaping of the notes)."""
        rec_cfg = self.mission.recovery
        limiter = self.limiter
        x_ref = direction_l(th_ref, ps_ref)
        lim_on = 0
        thrust_app = thrust
        u_air = None
        if stage_only and qd > 0.0:
            vn = 1.0 / math.sqrt(v2)
            bx, by, bz = axes_l
            u_air = ((ub * bx[0] + vb * by[0] + wb * bz[0]) * vn,
                     (ub * bx[1] + vb * by[1] + wb * bz[1]) * vn,
                     (ub * bx[2] + vb * by[2] + wb * bz[2]) * vn)
            up = self.up_pad_e
            descending = se[3] * up[0] + se[4] * up[1] + se[5] * up[2] < 0.0
            # held base first into the air flow, descending after separation: the pad run
            # below the ignition altitude (the guidance's zero-effort model), and the
            # convex law's descent before re-ignition (and its pad run above the ignition
            # altitude) once it has a dynamic pressure, instead of the flip-over's end
            # pitch (measured on the RTLS: that pitch was 33 deg off base first at Q =
            # 1-2.5 kPa, 260-268 s)
            pad_run = (not self.burn_recovery and limiter is not None
                       and h <= rec_cfg.ignition_altitude_m)
            convex_descent = (self.track_recovery and phase < RECOVERY
                              and qd > self.descent_base_first_q_pa
                              and (self.boostback_s is None or t >= self.boostback_s[1]))
            if descending and t > self.sep + 1.0 and (pad_run or convex_descent):
                x_ref = (-u_air[0], -u_air[1], -u_air[2])
            elif (self.hold_nose_ascending and not descending and phase < RECOVERY
                  and self.boostback_s is None):
                # ascending after separation: nose first into the air flow (zero lift)
                # until the apogee, where Q is least; the flip-over then starts there
                x_ref = u_air
        bb = self.boostback_s
        if limiter is not None and stage_only and qd > 0.0 and not (
                self.track_recovery and phase >= RECOVERY) and not (
                bb is not None and bb[0] <= t < bb[1]):
            m_extra = (abs(self.x_thr - xcg) * self.t_thr * self.lim_thr
                       + max(xcg - self.x_pvp, 0.0) * thrust * self.sin_tvc_lim)
            mach_k = math.sqrt(v2) / a_snd
            x_req = x_ref
            x_ref, cdel = limiter.shape(x_ref, u_air, mach_k, qd, m_extra, alpha_eff)
            lim_on = 1 if limiter.active else 0
            if self.aero_steer and limiter.base_side and thrust > 0.0 and phase >= RECOVERY:
                x_ref, thrust_app, lim_on = self._aero_propulsive(
                    x_req, u_air, thrust, mass, qd, mach_k, m_extra)
            elif lim_on and thrust > 0.0 and phase >= RECOVERY:
                # thrust along the axis flown: the guidance's magnitude projected on it,
                # the engine floor when the reference had to be moved by more than
                # thrust_gate (the side force would then dominate)
                thrust_app = self._thrust_along(thrust, cdel, 0.0 if self.engine_off_rejected
                                                else self.t_min)
        if self.track_recovery and phase >= RECOVERY and thrust_app > 0.0:
            # thrust along the axis flown: the guidance's thrust vector projected on the
            # body axis, the engine floor when the axis is more than thrust_gate off it
            # (full thrust along an axis the attitude loop has not yet turned would push
            # the stage the wrong way: measured, severe gusts seed 4, DRL tumbled at 300 m)
            bx = axes_l[0]
            cdel = bx[0] * x_ref[0] + bx[1] * x_ref[1] + bx[2] * x_ref[2]
            thrust_app = self._thrust_along(thrust_app, cdel, self.t_min)
        tilt_cap = self.tilt_cap
        if (tilt_cap is not None and phase >= RECOVERY and thrust_app > 0.0
                and rec_cfg.t_final_s - t <= tilt_cap[0]):
            # terminal tilt cap: in the last seconds the thrust axis stays within
            # tilt_cap[1] of the pad vertical, with the thrust's vertical component kept
            up_l = self.up_l
            cu = x_ref[0] * up_l[0] + x_ref[1] * up_l[1] + x_ref[2] * up_l[2]
            if cu < self.cos_tilt_cap:
                t_vert = thrust_app * max(cu, 0.0)
                x_ref = turn_towards(up_l, x_ref, tilt_cap[1])
                thrust_app = t_vert / self.cos_tilt_cap
        if self.shaper is not None and stage_only:
            if self._bb_shaper_limits is not None:
                self.shaper.rate_max, self.shaper.acc_max = (
                    self._bb_shaper_limits if bb[0] <= t < bb[1] else self._shaper_limits)
            frame = None
            if (self.air_frame_q_pa > 0.0 and phase >= RECOVERY and u_air is not None
                    and qd > self.air_frame_q_pa):
                # the command's angle to the flow is what is smoothed; the flow's own turns
                # in gusts (low-passed over air_frame_tau_s) reach the reference as they are
                frame = turn_onto(self.up_l, self._flow_direction(u_air))
            else:
                self._flow_l = None
            x_ref, _ = self.shaper.update_in(x_ref, frame)
        if self.rate_limit is not None:
            if self.x_cmd is None:
                self.x_cmd = x_ref
            else:
                self.x_cmd = turn_towards(self.x_cmd, x_ref, self.rate_limit * self.step_s)
            x_ref = self.x_cmd
        return x_ref, thrust_app, lim_on, u_air

    def _trim_feedforward(self, t, qd, axes_l, u_air, e_p, e_y, m_p, m_y):
        """The PD moments plus the trim feed-forward of the reference's angle to the air
        flow (:func:`~rlvstab.control.pd.trim_feedforward`, Eqs. 33, 50), faded in with
        the dynamic pressure over ``trim_ff_q_pa``."""
        q_low, q_high = self.trim_ff_q_pa
        w = min(max((qd - q_low) / (q_high - q_low), 0.0), 1.0)
        if w <= 0.0:
            return m_p, m_y
        mu = w * self.schedule.mu_at(t)
        f_p, f_y = pointing_error(axes_l[0], axes_l[1], axes_l[2],
                                  (-u_air[0], -u_air[1], -u_air[2]))
        return m_p + trim_feedforward(mu, f_p, e_p), m_y + trim_feedforward(mu, f_y, e_y)

    def _flow_direction(self, u_air):
        """``-u_air`` low-passed over ``air_frame_tau_s`` (first order, one control period
        per call; the flow as it is at the first call and with ``tau`` 0), unit."""
        d = (-u_air[0], -u_air[1], -u_air[2])
        f = self._flow_l
        tau = self.air_frame_tau_s
        if f is not None and tau > 0.0:
            k = 1.0 - math.exp(-self.step_s / tau)
            d = (f[0] + k * (d[0] - f[0]), f[1] + k * (d[1] - f[1]), f[2] + k * (d[2] - f[2]))
            n = 1.0 / math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
            d = (d[0] * n, d[1] * n, d[2] * n)
        self._flow_l = d
        return d

    def _thrust_along(self, thrust_n, cos_off, floor_n):
        """The thrust along an axis ``acos(cos_off)`` off the commanded one: its projection
        (at least the engine floor) within ``thrust_gate``, ``floor_n`` beyond it."""
        return max(self.t_min, thrust_n * cos_off) if cos_off >= self.cos_gate else floor_n

    def _aero_propulsive(self, x_req, u_air, thrust, mass, qd, mach_k, m_extra):
        """Aero-propulsive inversion of the recovery request, blended out at low Q."""
        setup = self.setup
        _, a_b = self.limiter.limits.limits(mach_k, qd, m_extra)
        cna = abs(self.stage_table.c_n_alpha(math.pi - 0.1, mach_k))
        a_req = tuple(x_req[i] * thrust / mass for i in range(3))
        x_ref, thrust_app = aero_propulsive_reference(
            a_req, u_air, self.t_min, setup.thrust_max_n, mass, qd, self.s_ref, cna,
            min(math.pi - a_b, self.max_tilt))
        lim_on = 2
        # low aerodynamic authority (Q S |C_N_alpha| << T, the last few hundred metres):
        # the inversion about -u_air is replaced, progressively, by the guidance's own
        # thrust vector.  Near touchdown the airspeed is a few m/s and the air-relative
        # direction is set by the gusts, not by the flight path, while the normal force
        # it would compensate is negligible.
        r_ap = qd * self.s_ref * cna / thrust
        blend = self.ap_blend
        if blend is not None and r_ap < blend[1]:
            bb = max(0.0, (r_ap - blend[0]) / (blend[1] - blend[0]))
            xx = tuple((1.0 - bb) * x_req[i] + bb * x_ref[i] for i in range(3))
            nx = 1.0 / math.sqrt(xx[0] ** 2 + xx[1] ** 2 + xx[2] ** 2)
            x_ref = (xx[0] * nx, xx[1] * nx, xx[2] * nx)
            thrust_app = (1.0 - bb) * thrust + bb * thrust_app
            lim_on = 3
        return x_ref, thrust_app, lim_on

    def _pd(self, mode, kp, kd, e_p, e_y, q_ref, r_ref, q_r, r_r):
        """PD law of Fig. 7 (rate-command form, saturated, in the exo modes 2-3 at the slew
        rate and in the boostback mode 6 at the boostback flip rate)."""
        slew = self.slew_rate
        if mode == Mode.BOOSTBACK:
            slew = self.mission.boostback.flip_rate(True)
        elif mode not in (Mode.FINS_THRUSTERS, Mode.THRUSTERS):
            slew = None
        if slew is None:
            return pd_moment(kp, kd, e_p, q_ref, q_r), pd_moment(kp, kd, e_y, r_ref, r_r)
        # same law written as a rate command, saturated for large errors (slews)
        kr = kp / kd
        qc, rc = q_ref + kr * e_p, r_ref + kr * e_y
        nrm = math.sqrt(qc * qc + rc * rc)
        if nrm > slew:
            qc, rc = qc * slew / nrm, rc * slew / nrm
        return kd * (qc - q_r), kd * (rc - r_r)

    def _allocate(self, m_p, m_y, mode, mu_c, mu_f, mu_fy, mu_t, p_r, low_thrust):
        """Eqs. (54)-(55) per channel, roll damping Eq. (53), mechanical limits
        (``low_thrust``: below ``high_thrust_n``, mode 5's low-thrust TVC authority)."""
        lim_tvc, lim_fin, lim_thr = self.lim_tvc, self.lim_fin, self.lim_thr
        ty, fy_, hy = self._allocator(m_p, mode, mu_c, mu_f, mu_t, low_thrust)
        tz, fz_, hz = self._allocator(m_y, mode, mu_c, mu_fy, mu_t, low_thrust)
        f3, f4 = roll_damping(fz_, p_r, self.k_phi_s)                        # Eq. (53)
        # the applied values (the force model saturates at the mechanical limits)
        f12 = max(-lim_fin, min(lim_fin, fy_))
        return (max(-lim_tvc, min(lim_tvc, ty)), max(-lim_tvc, min(lim_tvc, tz)), f12, f12,
                max(-lim_fin, min(lim_fin, f3)), max(-lim_fin, min(lim_fin, f4)),
                max(-lim_thr, min(lim_thr, hy)), max(-lim_thr, min(lim_thr, hz)))

    # ------------------------------------------------------------------ outputs
    def finish(self, record, states, rows):
        """Actual attitude into the record; the control columns (:data:`CONTROL_COLUMNS`)."""
        c = np.array(rows, dtype=float)
        si = np.array(states, dtype=float)
        C_b_l = np.einsum("nij,nkj,lk->nil", frames.quat_to_dcm(si[:, 6:10]),
                          frames.C_e_i(record.t), np.asarray(self.L))
        _, th_act, ps_act = frames.euler_from_C_b_l(C_b_l)
        record.theta_rad = th_act
        record.psi_rad = ps_act
        names = CONTROL_COLUMNS[:-4]
        ctl = {n: c[:, i] for i, n in enumerate(names)}
        ctl["allocation_mode"] = c[:, names.index("allocation_mode")].astype(int)
        for i, n in enumerate(("q1", "q2", "q3", "q4")):
            ctl[n] = si[:, 6 + i]
        return ctl
