"""Perfect-attitude launch-and-recovery flight: guidance sequencing and the step loop.

Sec. III (mission profiles, CTV guidance) and Sec. V.A (perfect attitude control).  The
loop integrates :mod:`rlvstab.dynamics.translational` with a fixed RK4 step, holds every
input (thrust, attitude, wind, gravity residual) over a step (zero-order hold), updates
guidance at its own rate (10 Hz by default, as the paper), refines the step in a
configurable window before ``t_f`` and locates touchdown inside a step by cubic Hermite
interpolation of the pad-frame height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rlvstab.dynamics.translational import (Environment, TranslationalDynamics,
                                             TranslationalInput, altitude_fast)
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.errors import SimulationError
from rlvstab.guidance.ctv import (ctv_acceleration_from_zem_zev, ctv_acceleration_xyz,
                                  thrust_direction_angles)
from rlvstab.guidance.flip import flip_pitch
from rlvstab.sim.engine import unrolled_rk4_step
from rlvstab.vehicle.propulsion import clamp_thrust

__all__ = ["PHASES", "FlightSetup", "FlightRecord", "fly"]

#: Phase names; the trajectory column ``phase`` holds the index.
PHASES = ("launch", "coast", "exo", "boostback", "recovery", "terminal")
LAUNCH, COAST, EXO, BOOSTBACK, RECOVERY, TERMINAL = range(6)


@dataclass
class FlightSetup:
    """Resolved models and numbers for one flight (built by :mod:`rlvstab.missions.runner`).

    Attributes
    ----------
    env : Environment
        Translational-dynamics constants and the fast atmosphere.
    full_coefficients, stage_coefficients : callable
        ``(alpha_eff, mach) -> (cd, cl, xcp)`` for the full vehicle and the first stage.
    gravity_residual : callable or None
        ``(x, y, z) -> (gx, gy, gz)``: EGM2008 minus J2, held between updates.
    wind : object
        Has ``wind_ne(t_s, altitude_m, airspeed_mps) -> (north, east)``.
    wind_n_e, wind_e_e : tuple of float
        ECEF vectors multiplying the North and East wind components (Eq. 6).
    engine : rlvstab.config.schema.Engine
        Engine data (throttle range for :func:`rlvstab.vehicle.propulsion.clamp_thrust`).
    C_l_e, C_r_e : tuple of tuple of float
        Launch- and recovery-pad DCMs (rows, plain floats: the step loop multiplies their
        elements, and numpy scalars there would turn the whole state into numpy scalars);
        ``np.asarray`` gives the matrix.
    r_launch_e, r_pad_e : tuple of float
        Launch- and recovery-pad origins (ECEF, m).
    """

    env: Environment
    full_coefficients: object
    stage_coefficients: object
    gravity_residual: object
    gravity_update_s: float
    wind: object
    wind_n_e: tuple
    wind_e_e: tuple
    C_l_e: tuple
    r_launch_e: tuple
    C_r_e: tuple
    r_pad_e: tuple
    m_dry_kg: float
    m_payload_kg: float
    thrust_min_n: float
    thrust_max_n: float
    mission: object
    engine: object = None


@dataclass
class FlightRecord:
    """Raw step-by-step record of a flight (post-processed into a Trajectory)."""

    t: np.ndarray
    state: np.ndarray       # (N, 7): x, y, z, vx, vy, vz (ECEF), propellant
    thrust_n: np.ndarray
    theta_rad: np.ndarray
    psi_rad: np.ndarray
    phase: np.ndarray
    stage_only: np.ndarray  # 1 after separation (first-stage aerodynamics, no payload)
    wind_ne: np.ndarray     # (N, 2)
    events: dict
    outcome: str            # 'touchdown', 'impact', 'timeout'
    depleted: bool


def _body_axis_e(setup, theta, psi):
    """Body x axis in ECEF for pad-relative pitch/yaw (``x_b`` row of ``C_b_l``)."""
    ct = math.cos(theta)
    xl = (ct * math.cos(psi), ct * math.sin(psi), math.sin(theta))
    C = setup.C_l_e
    return (C[0][0] * xl[0] + C[1][0] * xl[1] + C[2][0] * xl[2],
            C[0][1] * xl[0] + C[1][1] * xl[1] + C[2][1] * xl[2],
            C[0][2] * xl[0] + C[1][2] * xl[1] + C[2][2] * xl[2])


def _to_frame(C, v):
    return (C[0][0] * v[0] + C[0][1] * v[1] + C[0][2] * v[2],
            C[1][0] * v[0] + C[1][1] * v[1] + C[1][2] * v[2],
            C[2][0] * v[0] + C[2][1] * v[1] + C[2][2] * v[2])


def _from_frame(C, v):
    return (C[0][0] * v[0] + C[1][0] * v[1] + C[2][0] * v[2],
            C[0][1] * v[0] + C[1][1] * v[1] + C[2][1] * v[2],
            C[0][2] * v[0] + C[1][2] * v[1] + C[2][2] * v[2])


class _Sequencer:
    """Guidance and phase logic of Sec. III (launch, flip-over, boostback, CTV)."""

    def __init__(self, setup: FlightSetup, burn_recovery: bool, burn_boostback: bool,
                 flip_end_theta: float, t_start: float):
        m = setup.mission
        self.s = setup
        self.m = m
        self.burn_recovery = burn_recovery
        self.burn_boostback = burn_boostback
        self.flip_end = flip_end_theta
        self.phase = LAUNCH if t_start < m.meco_s else EXO
        self.theta_sep = None
        self.psi_sep = 0.0
        self.bb_times = None
        self.frozen = None
        self.t_recovery = None
        self._last = (0.0, math.pi / 2.0, 0.0)
        self._zem_corr = None
        self._t_next_pred = -math.inf
        self._pending = None

    def _post_separation_attitude(self, t):
        m = self.m
        t0 = m.separation_s + m.flip_delay_s
        bb = m.boostback
        if bb is None:
            return flip_pitch(t, t0, self.theta_sep, self.flip_end, m.flip_rate_radps), \
                self.psi_sep, 0.0, EXO
        if self.bb_times is None:
            t1 = t0 + abs(bb.theta_rad - self.theta_sep) / bb.flip_rate_radps
            self.bb_times = (t0, t1, t1 + bb.duration_s)
        t0, t1, t2 = self.bb_times
        if t < t1:
            return flip_pitch(t, t0, self.theta_sep, bb.theta_rad, bb.flip_rate_radps), \
                self.psi_sep, 0.0, EXO
        if t < t2:
            return bb.theta_rad, bb.psi_rad, (bb.thrust_n if self.burn_boostback else 0.0), \
                BOOSTBACK
        return flip_pitch(t, t2, bb.theta_rad, self.flip_end, m.flip_rate_radps), bb.psi_rad, \
            0.0, EXO

    def command(self, t, s, mass_kg, g_res, wind_e=(0.0, 0.0, 0.0), xb=None,
                coefficients=None):
        """Thrust (N), pitch and yaw (rad) and the phase index at a guidance update."""
        m = self.m
        if t < m.meco_s:
            th, ps, thrust = m.ascent.reference(t)
            return thrust, th, ps, LAUNCH
        if t < m.separation_s:
            th, ps, _ = m.ascent.reference(m.meco_s)
            return 0.0, th, ps, COAST
        if self.theta_sep is None:
            self.theta_sep, self.psi_sep, _ = m.ascent.reference(m.meco_s)
        if self.frozen is not None:
            return self.frozen + (TERMINAL,)
        rec = m.recovery
        if self.phase != RECOVERY:
            h = altitude_fast(s[0], s[1], s[2], self.s.env.a_m, self.s.env.b_m)
            up = self.s.C_r_e[2]
            v_up = s[3] * up[0] + s[4] * up[1] + s[5] * up[2]
            if not (self.burn_recovery and h <= rec.ignition_altitude_m and v_up < 0.0):
                th, ps, thrust, ph = self._post_separation_attitude(t)
                return thrust, th, ps, ph
            self.phase = RECOVERY
            self.t_recovery = t
        return self._ctv(t, s, mass_kg, g_res, wind_e, xb, coefficients)

    def _ctv(self, t, s, mass_kg, g_res, wind_e, xb, coefficients):
        rec = self.m.recovery
        setup = self.s
        t_go = rec.t_final_s - t
        r_e = (s[0] - setup.r_pad_e[0], s[1] - setup.r_pad_e[1], s[2] - setup.r_pad_e[2])
        r_r = _to_frame(setup.C_r_e, r_e)
        v_r = _to_frame(setup.C_r_e, s[3:6])
        # gravity estimate, Eq. (5) rotated into the pad frame (centrifugal term excluded)
        gj = j2_acceleration_ecef(s[0], s[1], s[2])
        g_e = (gj[0] + g_res[0], gj[1] + g_res[1], gj[2] + g_res[2])
        g_r = _to_frame(setup.C_r_e, g_e)
        if t_go <= rec.cutoff_before_tf_s:
            # commands switched off (held) just before t_f, Sec. III.B
            if self.frozen is None:
                self.frozen = self._last
            return self.frozen + (TERMINAL,)
        if rec.terminal_law == "ctv-drag":
            a = self._ctv_drag(t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients)
        else:
            a = ctv_acceleration_xyz(*r_r, *v_r, *g_r, t_go, rec.k_r, rec.k_v)
        if rec.retro_cone_rad > 0.0:
            w_r = _to_frame(setup.C_r_e, wind_e)
            a = retro_cone(a, (v_r[0] - w_r[0], v_r[1] - w_r[1], v_r[2] - w_r[2]),
                           rec.retro_cone_rad)
        a_mag = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        thrust = clamp_thrust(mass_kg * a_mag, setup.engine)
        self.applied(thrust, mass_kg, a, 1.0 / rec.guidance_rate_hz)
        u_e = _from_frame(setup.C_r_e, a)
        u_l = _to_frame(setup.C_l_e, u_e)
        th, ps = thrust_direction_angles(*u_l)
        self._last = (thrust, th, ps)
        return thrust, th, ps, RECOVERY


    def _ctv_drag(self, t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients):
        """Drag-aware CTV: Eq. (47) with ZEM/ZEV of a propagated zero-effort trajectory.

        Eqs. (48)-(49) predict the zero-effort state at ``t_f`` with uniform gravity and no
        aerodynamics.  Here the zero-effort end state is obtained by integrating the
        thrust-free motion (gravity, Earth rotation and the drag of the stage held
        base-first into the wind) from ``t`` to ``t_f``.  The propagation is refreshed
        every ``min(1 s, t_go / 10)``; in between, the stored end state is advanced with
        the effect of the thrust actually commanded (an acceleration ``a`` held over
        ``dt`` moves the end velocity by ``a dt`` and the end position by
        ``a dt (t_go - dt / 2)``), so the prediction stays consistent without a new
        propagation.  The gains and Eq. (47) are unchanged.
        """
        rec = self.m.recovery
        k_r, k_v = rec.k_r, rec.k_v
        if self._zem_corr is None or t >= self._t_next_pred:
            end = propagate_zero_effort(self.s, s, t, t_go, g_res, wind_e, mass_kg,
                                        coefficients)
            rp = _to_frame(self.s.C_r_e, (end[0] - self.s.r_pad_e[0],
                                          end[1] - self.s.r_pad_e[1],
                                          end[2] - self.s.r_pad_e[2]))
            vp = _to_frame(self.s.C_r_e, end[3:6])
            self._zem_corr = [list(rp), list(vp)]
            self._t_next_pred = t + min(1.0, 0.1 * t_go)
        elif self._pending is not None:
            acc, dt = self._pending
            pr, pv = self._zem_corr
            for i in range(3):
                pv[i] += acc[i] * dt
                pr[i] += acc[i] * dt * (t_go + 0.5 * dt)
        pr, pv = self._zem_corr
        # r_f = v_f = 0: ZEM = -r(t_f), ZEV = -v(t_f) of the zero-effort trajectory
        return ctv_acceleration_from_zem_zev((-pr[0], -pr[1], -pr[2]),
                                             (-pv[0], -pv[1], -pv[2]), t_go, k_r, k_v)

    def applied(self, thrust_n, mass_kg, a_cmd, dt_s):
        """Record the thrust acceleration held over the next guidance period."""
        n = math.sqrt(a_cmd[0] ** 2 + a_cmd[1] ** 2 + a_cmd[2] ** 2)
        if n == 0.0:
            self._pending = None
            return
        k = thrust_n / (mass_kg * n)
        self._pending = ((k * a_cmd[0], k * a_cmd[1], k * a_cmd[2]), dt_s)


def retro_cone(a, v_air, half_angle_rad, min_speed_mps=10.0):
    """Closest thrust acceleration inside a cone around ``-v_air`` (base first).

    Retro-propulsive flight: the booster flies base-first (alpha_eff near 180 deg) and its
    engine can only push against the air flow.  A commanded acceleration outside the cone
    of half-angle ``half_angle_rad`` about ``-v_air`` is replaced by its Euclidean
    projection onto the cone: the component along the nearest edge direction (zero when
    the command points more than 90 deg beyond the edge; the throttle floor then applies
    along the axis).  Below ``min_speed_mps`` of airspeed (hover, touchdown) the
    direction is left free.

    Parameters
    ----------
    a : tuple of float
        Commanded acceleration.
    v_air : tuple of float
        Air-relative velocity in the same frame.
    half_angle_rad : float
        Half-angle of the cone, rad.
    min_speed_mps : float
        Airspeed below which the constraint is off.

    Returns
    -------
    tuple of float
        The acceleration inside the cone.
    """
    vn = math.sqrt(v_air[0] ** 2 + v_air[1] ** 2 + v_air[2] ** 2)
    an = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    if vn < min_speed_mps or an == 0.0:
        return a
    e = (-v_air[0] / vn, -v_air[1] / vn, -v_air[2] / vn)    # cone axis
    c = (a[0] * e[0] + a[1] * e[1] + a[2] * e[2]) / an       # cos(angle to the axis)
    if c >= math.cos(half_angle_rad):
        return a
    ang = math.acos(max(-1.0, min(1.0, c)))
    excess = ang - half_angle_rad
    p = (a[0] / an - c * e[0], a[1] / an - c * e[1], a[2] / an - c * e[2])
    pn = math.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)
    if excess >= math.pi / 2 or pn < 1e-12:
        return (1e-9 * e[0], 1e-9 * e[1], 1e-9 * e[2])      # floor thrust along the axis
    mag = an * math.cos(excess)
    ca, sa = math.cos(half_angle_rad), math.sin(half_angle_rad)
    return tuple(mag * (ca * e[i] + sa * p[i] / pn) for i in range(3))


def propagate_zero_effort(setup, s, t, t_go, g_res, wind_e, mass_kg, coefficients,
                          step_s=4.0, max_steps=24):
    """Thrust-free state after ``t_go`` (base-first into the air flow), ECEF.

    RK4 with ``ceil(t_go / step_s)`` steps, at least 2 and at most ``max_steps`` (long
    predictions far from the pad need less resolution than the last seconds); the
    attitude is re-aligned base-first with the air-relative velocity at every step.  The
    ground is ignored: the prediction may pass below the pad, which is what the
    zero-effort miss measures.
    """
    n = min(max_steps, max(2, int(math.ceil(t_go / step_s))))
    dt = t_go / n
    m_struct = mass_kg - s[6]
    f = TranslationalDynamics(setup.env).derivatives
    x = tuple(s)
    for k in range(n):
        va = (x[3] - wind_e[0], x[4] - wind_e[1], x[5] - wind_e[2])
        nv = math.sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2]) or 1.0
        xb = (-va[0] / nv, -va[1] / nv, -va[2] / nv)
        x = translational_step(f, t + k * dt, x, dt,
                               TranslationalInput(0.0, xb, wind_e, g_res, m_struct,
                                                  coefficients))
    return x


#: The engine's RK4 for the 7 perfect-attitude states (unrolled, bit-identical).
_RK4_7 = unrolled_rk4_step(7)


def translational_step(f, t, s, dt, u):
    """One RK4 step (:func:`rlvstab.sim.engine.rk4_step`) of the perfect-attitude state.

    The propellant mass is floored at zero (a depleted tank gives no thrust; the loop
    reports it).
    """
    s1 = _RK4_7(f, t, s, u, dt)
    if not s1[6] > 0.0:
        s1[6] = 0.0
    return s1


def update_wind(setup: FlightSetup, t_s, state_e, wind_e):
    """Wind at a guidance update (held until the next one), Eq. (6).

    Parameters
    ----------
    setup : FlightSetup
        Wind model and the ECEF vectors of the North and East components.
    t_s : float
        Time, s.
    state_e : sequence of float
        ECEF position and Earth-relative velocity (first six entries), m, m/s.
    wind_e : tuple of float
        Wind held so far (ECEF), for the airspeed that schedules the Dryden filters.

    Returns
    -------
    tuple
        ``((w_north, w_east), w_e)``: the components and the ECEF wind vector, m/s.
    """
    s = state_e
    h = altitude_fast(s[0], s[1], s[2], setup.env.a_m, setup.env.b_m)
    vair = math.sqrt((s[3] - wind_e[0]) ** 2 + (s[4] - wind_e[1]) ** 2
                     + (s[5] - wind_e[2]) ** 2)
    wne = setup.wind.wind_ne(t_s, h, vair)
    return wne, tuple(wne[0] * a + wne[1] * b for a, b in zip(setup.wind_n_e, setup.wind_e_e))


def _hermite_root(z0, dz0, z1, dz1, h):
    """Fraction in [0, 1] where a cubic Hermite through (z0, dz0), (z1, dz1) crosses 0."""
    lo, hi = 0.0, 1.0

    def f(s):
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * z0 + (s3 - 2 * s2 + s) * h * dz0
                + (-2 * s3 + 3 * s2) * z1 + (s3 - s2) * h * dz1)

    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (f(mid) > 0.0) == (z0 > 0.0):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _hermite_state(s0, d0, s1, d1, h, frac):
    """Cubic Hermite interpolation of positions, linear of the rest, at a step fraction."""
    s2, s3 = frac * frac, frac * frac * frac
    h00, h10 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + frac
    h01, h11 = -2 * s3 + 3 * s2, s3 - s2
    pos = [h00 * s0[i] + h10 * h * d0[i] + h01 * s1[i] + h11 * h * d1[i] for i in range(3)]
    # velocity: derivative of the position cubic (acceleration info folded in)
    dh00, dh10 = (6 * s2 - 6 * frac) / h, 3 * s2 - 4 * frac + 1
    dh01, dh11 = (-6 * s2 + 6 * frac) / h, 3 * s2 - 2 * frac
    vel = [dh00 * s0[i] + dh10 * d0[i] + dh01 * s1[i] + dh11 * d1[i] for i in range(3)]
    mp = s0[6] + frac * (s1[6] - s0[6])
    return tuple(pos + vel + [mp])


def fly(setup: FlightSetup, state0, t0: float, *, burn_recovery=True, burn_boostback=True,
        flip_end_theta=float("nan"), stop_at_impact=True, t_stop=None) -> FlightRecord:
    """Fly from ``(t0, state0)`` until touchdown, ground impact or time-out.

    Parameters
    ----------
    setup : FlightSetup
        Models and mission.
    state0 : tuple of float
        ``(x, y, z, vx, vy, vz, m_prop)`` in ECEF (Earth-relative velocity), m, m/s, kg.
    t0 : float
        Start time, s (0 at lift-off).
    burn_recovery : bool
        False for the un-propelled (ballistic) impact-site computation.
    burn_boostback : bool
        False to skip the RTLS boostback burn (attitude sequence unchanged).
    flip_end_theta : float
        Pitch at the end of the (last) flip-over, rad.
    stop_at_impact : bool
        Stop when the ground is reached.
    t_stop : float, optional
        Stop at this time (a step ends exactly on it).

    Returns
    -------
    FlightRecord
    """
    m = setup.mission
    env = setup.env
    rec = m.recovery
    seq = _Sequencer(setup, burn_recovery, burn_boostback, flip_end_theta, t0)
    f = TranslationalDynamics(env).derivatives
    dt_nom = m.dt_s
    t_guid_period = 1.0 / rec.guidance_rate_hz
    t_end = rec.t_final_s + m.overrun_s if t_stop is None else t_stop
    C_r = setup.C_r_e
    rp = setup.r_pad_e
    up_r = C_r[2]
    contact_m = m.landing_contact_m

    def z_pad(s):
        return (up_r[0] * (s[0] - rp[0]) + up_r[1] * (s[1] - rp[1])
                + up_r[2] * (s[2] - rp[2]))

    s = tuple(float(v) for v in state0)
    t = float(t0)
    rows_t, rows_s, rows_u = [t], [s], []
    events = {}
    g_res = (0.0, 0.0, 0.0)
    t_next_grav = t
    t_next_guid = t
    thrust, theta, psi, phase = 0.0, math.pi / 2, 0.0, LAUNCH
    wind_e = (0.0, 0.0, 0.0)
    wne = (0.0, 0.0)
    outcome = "timeout"
    depleted = False
    prev_phase = None
    n_max = int((t_end - t0) / min(dt_nom, rec.terminal_step_s)) + 100
    for _ in range(n_max):
        if t >= t_end - 1e-9:
            break
        stage_only = t >= m.separation_s - 1e-9
        if stage_only and "separation" not in events:
            events["separation"] = m.separation_s
        m_struct = setup.m_dry_kg + (0.0 if stage_only else setup.m_payload_kg)
        coeffs = setup.stage_coefficients if stage_only else setup.full_coefficients
        if setup.gravity_residual is not None and t >= t_next_grav - 1e-9:
            g_res = setup.gravity_residual(s[0], s[1], s[2])
            t_next_grav = t + setup.gravity_update_s
        if t >= t_next_guid - 1e-9:
            thrust, theta, psi, phase = seq.command(t, s, s[6] + m_struct, g_res, wind_e,
                                                    _body_axis_e(setup, theta, psi), coeffs)
            t_next_guid += t_guid_period
            if phase != prev_phase:
                events.setdefault(PHASES[phase] + "_start", t)
                prev_phase = phase
            wne, wind_e = update_wind(setup, t, s, wind_e)
        if s[6] <= 0.0 and thrust > 0.0:
            thrust = 0.0
            if not depleted:
                depleted = True
                events["propellant_depleted"] = t
        xb = _body_axis_e(setup, theta, psi)
        # step: finer near t_f, never across a guidance update or MECO/separation
        dt = dt_nom
        if seq.phase == RECOVERY and rec.t_final_s - t <= rec.terminal_window_s + 1e-9:
            dt = rec.terminal_step_s
        dt = min(dt, max(t_next_guid - t, 1e-6), t_end - t)
        for tb in (m.meco_s, m.separation_s):
            if t < tb - 1e-9 < t + dt:
                dt = tb - t
        s1 = translational_step(f, t, s, dt,
                                TranslationalInput(thrust, xb, wind_e, g_res, m_struct, coeffs))
        t1 = t + dt
        if not math.isfinite(sum(s1)):      # a NaN or an infinity somewhere
            bad = ("x", "y", "z", "vx", "vy", "vz", "propellant")[
                [math.isfinite(v) for v in s1].index(False)]
            raise SimulationError("non-finite state", time_s=t1, phase=PHASES[phase],
                                  quantity=bad)
        rows_u.append((thrust, theta, psi, phase, 1 if stage_only else 0, wne[0], wne[1]))
        # ground contact: pad-frame height after recovery started, altitude otherwise
        if seq.phase == RECOVERY or seq.frozen is not None:
            # contact when the pad-frame height reaches the gear stroke (a stage that
            # comes to rest a few centimetres above the deck has landed)
            z0, z1 = z_pad(s) - contact_m, z_pad(s1) - contact_m
            name = "touchdown"
        else:
            z0 = altitude_fast(s[0], s[1], s[2], env.a_m, env.b_m)
            z1 = altitude_fast(s1[0], s1[1], s1[2], env.a_m, env.b_m)
            name = "impact"
        if stop_at_impact and t > m.meco_s and z0 > 0.0 >= z1:
            if name == "touchdown":
                dz0 = sum(u * v for u, v in zip(up_r, s[3:6]))
                dz1 = sum(u * v for u, v in zip(up_r, s1[3:6]))
            else:  # altitude rate ~ radial velocity (local vertical at the point)
                dz0 = sum(a * b for a, b in zip(s[:3], s[3:6])) / math.sqrt(
                    sum(a * a for a in s[:3]))
                dz1 = sum(a * b for a, b in zip(s1[:3], s1[3:6])) / math.sqrt(
                    sum(a * a for a in s1[:3]))
            frac = _hermite_root(z0, dz0, z1, dz1, dt)
            s_c = _hermite_state(s, s[3:6], s1, s1[3:6], dt, frac)
            t = t + frac * dt
            rows_t.append(t)
            rows_s.append(s_c)
            events[name] = t
            outcome = name
            break
        t, s = t1, s1
        rows_t.append(t)
        rows_s.append(s)
    rows_u.append(rows_u[-1] if rows_u else (0.0, theta, psi, phase, 0, 0.0, 0.0))
    u = np.array(rows_u, dtype=float)
    return FlightRecord(t=np.array(rows_t), state=np.array(rows_s), thrust_n=u[:, 0],
                        theta_rad=u[:, 1], psi_rad=u[:, 2], phase=u[:, 3].astype(int),
                        stage_only=u[:, 4].astype(int), wind_ne=u[:, 5:7], events=events,
                        outcome=outcome, depleted=depleted)
