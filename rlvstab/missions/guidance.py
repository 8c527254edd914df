"""Mission guidance: the phase sequence of Sec. III and the recovery laws it is given.

:class:`MissionGuidance` is the guidance strategy the flight loop
(:func:`rlvstab.missions.loop.fly_mission`) calls at every guidance update: given the
time and the state estimate (ECEF position and Earth-relative velocity, mass, held
gravity residual and wind) it returns a :class:`GuidanceCommand`, the thrust magnitude and
the thrust direction (pitch/yaw of the body axis in the launch-pad frame), with the phase.
It sequences the open-loop ascent profile, MECO, separation, the constant-rate flip-over
(and the RTLS boostback) and, below the ignition altitude, the recovery law.

A recovery law turns the pad-frame state into a commanded thrust acceleration; planning
(what the vehicle would do without thrust) and following (Eq. 47 on that prediction) are
separate methods:

- :class:`CtvLaw` (``[recovery] guidance = 'ctv'``): Eqs. (47)-(49), uniform gravity, no
  drag;
- :class:`DragAwareCtvLaw` (``'ctv-drag'``): Eq. (47) on the ZEM/ZEV of a propagated
  zero-effort trajectory (gravity, Earth rotation, drag of the stage held base-first into
  the wind);
- ``'convex'``: :class:`rlvstab.missions.convex_law.ConvexLaw`, powered-descent guidance
  with the mission's ``[recovery.convex]`` settings.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from rlvstab.dynamics.translational import (
    TranslationalDynamics,
    TranslationalInput,
    altitude_fast,
)
from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.frames.rotations import mat_t_vec_scalar as from_frame
from rlvstab.frames.rotations import mat_vec_scalar as to_frame
from rlvstab.guidance.ctv import (
    ctv_acceleration_from_zem_zev,
    ctv_acceleration_xyz,
    thrust_direction_angles,
)
from rlvstab.guidance.flip import boostback_schedule, flip_pitch
from rlvstab.missions.setup import BOOSTBACK, COAST, EXO, LAUNCH, RECOVERY, TERMINAL
from rlvstab.sim.engine import unrolled_rk4_step
from rlvstab.vehicle.propulsion import clamp_thrust

__all__ = [
    "RECOVERY_LAWS",
    "CtvLaw",
    "DragAwareCtvLaw",
    "GuidanceCommand",
    "MissionGuidance",
    "propagate_zero_effort",
    "retro_cone",
    "translational_step",
]

#: The engine's RK4 for the 7 perfect-attitude states (unrolled, bit-identical).
_RK4_7 = unrolled_rk4_step(7)


class GuidanceCommand(NamedTuple):
    """A guidance output: thrust magnitude and direction, and the flight phase.

    Attributes
    ----------
    thrust_n : float
        Commanded thrust, N.
    theta_rad, psi_rad : float
        Pitch and yaw of the commanded thrust axis (body x) in the launch-pad frame.
    phase : int
        Index in :data:`rlvstab.missions.setup.PHASES`.
    """

    thrust_n: float
    theta_rad: float
    psi_rad: float
    phase: int

    def direction_l(self) -> tuple:
        """Unit thrust direction in the launch-pad frame."""
        ct = math.cos(self.theta_rad)
        return (ct * math.cos(self.psi_rad), ct * math.sin(self.psi_rad),
                math.sin(self.theta_rad))


class CtvLaw:
    """CTV of Eqs. (47)-(49): ZEM/ZEV of uniform gravity, no aerodynamics."""

    def __init__(self, setup, recovery):
        self.k_r, self.k_v = recovery.k_r, recovery.k_v

    def acceleration(self, t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients):
        """Commanded thrust acceleration in the recovery-pad frame, m/s^2."""
        return ctv_acceleration_xyz(*r_r, *v_r, *g_r, t_go, self.k_r, self.k_v)

    def applied(self, thrust_n, mass_kg, a_cmd, dt_s):
        """The thrust actually commanded (unused: this law re-plans at every update)."""


class DragAwareCtvLaw:
    """Drag-aware CTV: Eq. (47) with ZEM/ZEV of a propagated zero-effort trajectory.

    Eqs. (48)-(49) predict the zero-effort state at ``t_f`` with uniform gravity and no
    aerodynamics.  Here the zero-effort end state is planned by integrating the
    thrust-free motion (gravity, Earth rotation and the drag of the stage held base-first
    into the wind) from ``t`` to ``t_f`` (:meth:`plan`).  The plan is refreshed every
    ``min(1 s, t_go / 10)``; in between, the stored end state is advanced with the effect
    of the thrust actually commanded (an acceleration ``a`` held over ``dt`` moves the end
    velocity by ``a dt`` and the end position by ``a dt (t_go - dt / 2)``), so the
    prediction stays consistent without a new propagation.  The gains and Eq. (47) are
    unchanged (:meth:`follow`).
    """

    def __init__(self, setup, recovery):
        self.setup = setup
        self.k_r, self.k_v = recovery.k_r, recovery.k_v
        self._end = None            # [r_f, v_f] predicted, pad frame
        self._t_next_plan = -math.inf
        self._pending = None

    def plan(self, t, s, t_go, g_res, wind_e, mass_kg, coefficients):
        """Zero-effort end state in the pad frame (position, velocity) after ``t_go``."""
        st = self.setup
        end = propagate_zero_effort(st, s, t, t_go, g_res, wind_e, mass_kg, coefficients)
        rp = to_frame(st.C_r_e, (end[0] - st.r_pad_e[0], end[1] - st.r_pad_e[1],
                                 end[2] - st.r_pad_e[2]))
        return [list(rp), list(to_frame(st.C_r_e, end[3:6]))]

    def follow(self, t_go):
        """Eq. (47) on the planned miss (``r_f = v_f = 0``: ZEM = -r(t_f), ZEV = -v(t_f))."""
        pr, pv = self._end
        return ctv_acceleration_from_zem_zev((-pr[0], -pr[1], -pr[2]),
                                             (-pv[0], -pv[1], -pv[2]), t_go, self.k_r,
                                             self.k_v)

    def acceleration(self, t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients):
        """Commanded thrust acceleration in the recovery-pad frame, m/s^2."""
        if self._end is None or t >= self._t_next_plan:
            self._end = self.plan(t, s, t_go, g_res, wind_e, mass_kg, coefficients)
            self._t_next_plan = t + min(1.0, 0.1 * t_go)
        elif self._pending is not None:
            acc, dt = self._pending
            pr, pv = self._end
            for i in range(3):
                pv[i] += acc[i] * dt
                pr[i] += acc[i] * dt * (t_go + 0.5 * dt)
        return self.follow(t_go)

    def applied(self, thrust_n, mass_kg, a_cmd, dt_s):
        """Record the thrust acceleration held over the next guidance period."""
        n = math.sqrt(a_cmd[0] ** 2 + a_cmd[1] ** 2 + a_cmd[2] ** 2)
        if n == 0.0:
            self._pending = None
            return
        k = thrust_n / (mass_kg * n)
        self._pending = ((k * a_cmd[0], k * a_cmd[1], k * a_cmd[2]), dt_s)


def _convex_law(setup, recovery):
    """The convex descent law with the mission's ``[recovery.convex]`` settings.

    Imported on use (it needs cvxpy).  A setting the descent problem rejects with this
    vehicle (e.g. a planned thrust fraction whose maximum falls below the engine's floor)
    is reported against the mission file's key.
    """
    from rlvstab.errors import ConfigError
    from rlvstab.missions.config import CONVEX_KEYS
    from rlvstab.missions.convex_law import ConvexLaw
    c = recovery.convex
    try:
        return ConvexLaw(setup, recovery, spec_overrides=c.spec_overrides(),
                         n_nodes=c.n_nodes, t_bounds_s=c.t_bounds_s, lift=c.lift,
                         solver_tolerance=c.solver_tolerance)
    except ConfigError as exc:
        if exc.source is not None or exc.key is None:
            raise
        key = f"recovery.convex.{CONVEX_KEYS.get(exc.key, exc.key)}"
        allowed = str(exc).split(": ", 1)[-1].removeprefix("must be ")
        raise ConfigError(f"value {exc.value!r} does not fit the vehicle's throttle range "
                          f"{setup.thrust_min_n:g}-{setup.thrust_max_n:g} N; allowed: "
                          f"{allowed}", source=getattr(setup.mission, "source", None),
                          key=key, value=exc.value) from None


#: Recovery laws by the mission's ``recovery.guidance``.
RECOVERY_LAWS = {"ctv": CtvLaw, "ctv-drag": DragAwareCtvLaw, "convex": _convex_law}


class MissionGuidance:
    """Guidance and phase logic of Sec. III (launch, flip-over, boostback, recovery law).

    Parameters
    ----------
    setup : FlightSetup
        Models and mission.
    burn_recovery, burn_boostback : bool
        Fly the recovery / RTLS boostback burns (False: ballistic pad computations).
    flip_end_theta : float
        Pitch at the end of the (last) flip-over, rad.
    t_start : float
        Start time, s.
    law : object, optional
        Recovery law (``acceleration(...)``, ``applied(...)``); default: the mission's
        ``recovery.guidance`` from :data:`RECOVERY_LAWS`.
    closed_loop : bool
        The attitude is flown in closed loop: an RTLS whose ``[boostback]
        closed_loop_flip_rate_deg_s`` is given starts its burn with the fast flip, flown at
        that rate (:func:`rlvstab.guidance.flip.boostback_schedule`).
    """

    def __init__(self, setup, burn_recovery: bool, burn_boostback: bool,
                 flip_end_theta: float, t_start: float, law=None, closed_loop: bool = False):
        m = setup.mission
        self.s = setup
        self.m = m
        self.burn_recovery = burn_recovery
        self.burn_boostback = burn_boostback
        self.closed_loop = bool(closed_loop)
        self.flip_end = flip_end_theta
        self.phase = LAUNCH if t_start < m.meco_s else EXO
        self.theta_sep = None
        self.psi_sep = 0.0
        self.bb_times = None
        self.frozen = None
        self.t_recovery = None
        self._last = (0.0, math.pi / 2.0, 0.0)
        if law is None and burn_recovery:       # a flight without the burn needs no law
            law = RECOVERY_LAWS[m.recovery.guidance](setup, m.recovery)
        self.law = law

    @property
    def law_t_final_s(self) -> float | None:
        """The touchdown time the recovery law chose (convex), or None (the mission's)."""
        return getattr(self.law, "t_final_s", None)

    @property
    def stop_reason(self) -> str | None:
        """Why the recovery law ends the flight (e.g. ``'guidance infeasible'``), or None."""
        return getattr(self.law, "stop_reason", None)

    def _post_separation_attitude(self, t):
        m = self.m
        t0 = m.separation_s + m.flip_delay_s
        bb = m.boostback
        if bb is None:
            return flip_pitch(t, t0, self.theta_sep, self.flip_end, m.flip_rate_radps), \
                self.psi_sep, 0.0, EXO
        rate = bb.flip_rate(self.closed_loop)
        if self.bb_times is None:
            self.bb_times = boostback_schedule(t0, self.theta_sep, bb.theta_rad, rate,
                                               bb.duration_s,
                                               bb.burn_in_flip(self.closed_loop))
        t0, t_burn, t1, t2 = self.bb_times
        if t < t2 and t >= t_burn:
            thrust = bb.thrust_n if self.burn_boostback else 0.0
            if t >= t1:
                return bb.theta_rad, bb.psi_rad, thrust, BOOSTBACK
            # the burn started with the flip (closed loop): the flip's ramp on the TVC
            return flip_pitch(t, t0, self.theta_sep, bb.theta_rad, rate), self.psi_sep, \
                thrust, BOOSTBACK
        if t < t1:
            return flip_pitch(t, t0, self.theta_sep, bb.theta_rad, rate), \
                self.psi_sep, 0.0, EXO
        return flip_pitch(t, t2, bb.theta_rad, self.flip_end, m.flip_rate_radps), bb.psi_rad, \
            0.0, EXO

    def command(self, t, s, mass_kg, g_res, wind_e=(0.0, 0.0, 0.0),
                coefficients=None) -> GuidanceCommand:
        """The command at a guidance update.

        Parameters
        ----------
        t : float
            Time, s.
        s : sequence of float
            State estimate: ECEF position, Earth-relative velocity (m, m/s).
        mass_kg : float
            Vehicle mass, kg.
        g_res, wind_e : tuple of float
            Held gravity residual (m/s^2) and wind (m/s), ECEF.
        coefficients : callable
            Aerodynamic coefficients of the active configuration (zero-effort model).
        """
        m = self.m
        if t < m.meco_s:
            th, ps, thrust = m.ascent.reference(t)
            return GuidanceCommand(thrust, th, ps, LAUNCH)
        if t < m.separation_s:
            th, ps, _ = m.ascent.reference(m.meco_s)
            return GuidanceCommand(0.0, th, ps, COAST)
        if self.theta_sep is None:
            self.theta_sep, self.psi_sep, _ = m.ascent.reference(m.meco_s)
        if self.frozen is not None:
            return GuidanceCommand(*self.frozen, TERMINAL)
        rec = m.recovery
        if self.phase != RECOVERY:
            h = altitude_fast(s[0], s[1], s[2], self.s.env.a_m, self.s.env.b_m)
            up = self.s.C_r_e[2]
            v_up = s[3] * up[0] + s[4] * up[1] + s[5] * up[2]
            if not (self.burn_recovery and h <= rec.ignition_altitude_m and v_up < 0.0):
                th, ps, thrust, ph = self._post_separation_attitude(t)
                return GuidanceCommand(thrust, th, ps, ph)
            self.phase = RECOVERY
            self.t_recovery = t
        return self._recovery(t, s, mass_kg, g_res, wind_e, coefficients)

    def _recovery(self, t, s, mass_kg, g_res, wind_e, coefficients):
        rec = self.m.recovery
        setup = self.s
        # a law that chooses its own touchdown time (convex) overrides the mission's t_f
        t_go = (getattr(self.law, "t_final_s", None) or rec.t_final_s) - t
        r_e = (s[0] - setup.r_pad_e[0], s[1] - setup.r_pad_e[1], s[2] - setup.r_pad_e[2])
        r_r = to_frame(setup.C_r_e, r_e)
        v_r = to_frame(setup.C_r_e, s[3:6])
        # gravity estimate, Eq. (5) rotated into the pad frame (centrifugal term excluded)
        gj = j2_acceleration_ecef(s[0], s[1], s[2])
        g_e = (gj[0] + g_res[0], gj[1] + g_res[1], gj[2] + g_res[2])
        g_r = to_frame(setup.C_r_e, g_e)
        if t_go <= rec.cutoff_before_tf_s:
            # commands switched off (held) just before t_f, Sec. III.B
            if self.frozen is None:
                self.frozen = self._last
            return GuidanceCommand(*self.frozen, TERMINAL)
        a = self.law.acceleration(t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg,
                                  coefficients)
        if rec.retro_cone_rad > 0.0:
            w_r = to_frame(setup.C_r_e, wind_e)
            a = retro_cone(a, (v_r[0] - w_r[0], v_r[1] - w_r[1], v_r[2] - w_r[2]),
                           rec.retro_cone_rad)
        a_mag = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        thrust = clamp_thrust(mass_kg * a_mag, setup.engine)
        self.law.applied(thrust, mass_kg, a, 1.0 / rec.guidance_rate_hz)
        u_e = from_frame(setup.C_r_e, a)
        u_l = to_frame(setup.C_l_e, u_e)
        th, ps = thrust_direction_angles(*u_l)
        self._last = (thrust, th, ps)
        return GuidanceCommand(thrust, th, ps, RECOVERY)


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


def translational_step(f, t, s, dt, u):
    """One RK4 step (:func:`rlvstab.sim.engine.rk4_step`) of the perfect-attitude state.

    The propellant mass is floored at zero (a depleted tank gives no thrust; the loop
    reports it).
    """
    return floor_propellant(_RK4_7(f, t, s, u, dt))


def floor_propellant(s1):
    """The state list ``s1`` with its propellant mass (index 6) floored at zero, in place."""
    if not s1[6] > 0.0:
        s1[6] = 0.0
    return s1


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
