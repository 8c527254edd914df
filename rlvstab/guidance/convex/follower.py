"""Convex descent guidance in the loop: plan, re-plan, and follow the plan continuously.

Planning (seldom, expensive) and following (every guidance step, cheap, continuous) are
separate: :class:`ConvexDescentGuidance` re-plans from the current state and true mass
towards the touchdown time of the last plan (warm-started from that plan shifted in time,
so a re-plan needs 1-3 iterations), at a cadence that tightens towards touchdown (every
``replan_fraction`` of the time to go, between ``replan_min_period_s`` and
``replan_period_s``), and between re-plans commands the plan's thrust acceleration
interpolated in time plus a PD correction towards the plan's state, projected into the
cone about the air velocity ``-v_air`` (base first).  At a re-plan the command moves from
the old plan's to the new plan's over ``blend_s``, so the thrust command never steps.  A
failed or inaccurate re-plan keeps the last plan and is counted.

Interface of a recovery guidance law (the mission loop's strategy): ``command(t_s, r_m,
v_mps, m_kg, g_mps2, wind_mps)`` in the recovery-pad frame returns the commanded thrust
acceleration vector (m/s^2) and the thrust magnitude (N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rlvstab.guidance.cone import project_into_cone
from rlvstab.guidance.convex.aero import direction_jacobians
from rlvstab.guidance.convex.scvx import DescentPlan, plan_descent, resample_plan

__all__ = ["FollowerSettings", "ConvexDescentGuidance", "shift_plan", "replan"]


@dataclass(frozen=True)
class FollowerSettings:
    """Re-planning and tracking settings.

    Attributes
    ----------
    replan_period_s : float
        Longest time between re-plans, s; closer to touchdown the period is
        ``replan_fraction`` of the time to go, down to ``replan_min_period_s``.
    replan_fraction, replan_min_period_s : float
        See above.
    replan_min_t_go_s : float
        No re-plan closer to ``t_f`` than this, s (the last plan is followed).
    blend_s : float
        Time over which the command moves from the old plan's to the new one's, s.
    k_pos_per_s2, k_vel_per_s : float
        PD gains of the correction towards the plan's state, 1/s^2 and 1/s.
    cone_margin_rad : float
        The follower keeps the command this far inside the plan's cone about ``-v_air``:
        the direction is held over a guidance period while gusts turn the air velocity
        (the wind it sees is the one held at the last update).
    gain_period_s : float
        Period at which the follower's inversion of the aerodynamic response is
        refreshed, s.
    max_iter : int
        Most SCvx iterations of a re-plan (warm-started from the shifted last plan, a
        re-plan converges in 1-3).
    accept_defect_mps : float
        A re-plan that has not met the SCvx convergence test is still taken when it
        obeys the nonlinear drag to this velocity defect per node, m/s.
    fallback_defect_mps : float
        When no time to go gives a plan within ``accept_defect_mps``, the one of least
        defect is taken if below this, m/s (:func:`replan`).
    t_go_factors : tuple of float
        Times to go tried, as factors of the current one, until a re-plan is found (the
        touchdown time is free: with more drag than planned the stage arrives later,
        and base-first thrust cannot make it earlier).
    """

    replan_period_s: float = 10.0
    replan_fraction: float = 0.25
    replan_min_period_s: float = 2.0
    replan_min_t_go_s: float = 3.0
    blend_s: float = 1.0
    k_pos_per_s2: float = 0.25
    k_vel_per_s: float = 1.0
    cone_margin_rad: float = math.radians(3.0)
    gain_period_s: float = 0.3
    max_iter: int = 4
    accept_defect_mps: float = 0.5
    fallback_defect_mps: float = 3.0
    t_go_factors: tuple = (1.0, 1.08, 0.93, 1.17, 0.86)


def shift_plan(plan: DescentPlan, t_elapsed_s: float, fractions) -> dict:
    """The remainder of a plan after ``t_elapsed_s``, resampled on the node fractions of
    the next solve (an int: that many uniform nodes), a warm start."""
    if np.ndim(fractions) == 0:
        fractions = np.linspace(0.0, 1.0, int(fractions))
    t_end = plan.t_s[-1]
    return resample_plan(plan, t_elapsed_s + (t_end - t_elapsed_s) * np.asarray(fractions))


@dataclass
class _Active:
    plan: DescentPlan
    t0_s: float          # absolute time of the plan's first node


@dataclass
class ConvexDescentGuidance:
    """Recovery guidance following convex plans (see the module docstring).

    Parameters
    ----------
    socp : DescentSOCP
        The parametrised subproblem (built once).
    first_plan : DescentPlan
        Plan from the re-ignition state (e.g. the cached minimum-propellant plan).
    t_start_s : float
        Absolute time of the first plan's first node.
    atmosphere, cd_of_mach : callable
        Models of the planner (see :func:`~rlvstab.guidance.convex.scvx.linearise`).
    settings : FollowerSettings
    coefficients : callable, optional
        The stage's ``(alpha_eff, mach) -> (C_D, C_L, ...)``: the re-plans model the lift
        (:func:`~rlvstab.guidance.convex.scvx.plan_descent`); ``None``: drag only.
    """

    socp: object
    first_plan: DescentPlan
    t_start_s: float
    atmosphere: object
    cd_of_mach: object
    settings: FollowerSettings = field(default_factory=FollowerSettings)
    coefficients: object = None

    def __post_init__(self):
        self.active = _Active(self.first_plan, float(self.t_start_s))
        self.t_final_s = float(self.t_start_s + self.first_plan.t_s[-1])
        self.previous: _Active | None = None
        self.t_switch_s = -math.inf
        self.t_next_plan_s = self.t_start_s + self.settings.replan_period_s
        self.replans = 0
        self.failed_replans = 0
        self.log: list = []
        self._gain = None
        self._t_gain_s = -math.inf

    @property
    def iterations(self) -> list:
        """SCvx iterations of each re-plan attempt (one per time to go tried)."""
        return [it for it, _, _ in self.log]

    # ---- following --------------------------------------------------------------------
    def _track(self, act: _Active, t_s, r, v, m_kg, wind):
        p = act.plan
        tau = min(max(t_s - act.t0_s, 0.0), p.t_s[-1])
        j = int(min(max(np.searchsorted(p.t_s, tau, side="right") - 1, 0), len(p.t_s) - 2))
        f = (tau - p.t_s[j]) / (p.t_s[j + 1] - p.t_s[j])
        u = p.u_mps2[j] + f * (p.u_mps2[j + 1] - p.u_mps2[j])
        rp = p.r_m[j] + f * (p.r_m[j + 1] - p.r_m[j])
        vp = p.v_mps[j] + f * (p.v_mps[j + 1] - p.v_mps[j])
        s = self.settings
        corr = -s.k_pos_per_s2 * (r - rp) - s.k_vel_per_s * (v - vp)
        return u + self._invert_aero(t_s, r, v, u, m_kg, corr, wind)

    def _invert_aero(self, t_s, r, v, u, m_kg, corr, wind):
        """The thrust-acceleration change that yields the acceleration change ``corr``.

        With the body axis along the thrust a change of the thrust direction changes the
        aerodynamic force too, ``da = (I + J) du`` (``J`` of
        :func:`~rlvstab.guidance.convex.aero.direction_jacobians` about the air velocity
        ``v - wind``; base first at the engine floor its lateral gain is ``1 + K``, ``K``
        down to -100 at high Q: the lateral response inverts); ``du = (I + J)^-1 corr``.
        ``(I + J)^-1`` is refreshed every ``gain_period_s`` (it follows the dynamic
        pressure, which changes over seconds).  Without ``coefficients`` (drag only)
        ``du = corr``.
        """
        if self.coefficients is None or not np.any(u):
            return corr
        if self._gain is None or t_s >= self._t_gain_s + self.settings.gain_period_s \
                or t_s < self._t_gain_s:
            jac, _ = direction_jacobians(r[None], v[None], u[None], np.array([m_kg]),
                                         self.socp.spec, self.atmosphere, self.coefficients,
                                         wind)
            gain = np.eye(3) + jac[0]
            self._gain = None if np.linalg.cond(gain) > 1e6 else np.linalg.inv(gain)
            self._t_gain_s = t_s
            if self._gain is None:
                return corr
        return self._gain @ corr

    def command(self, t_s: float, r_m, v_mps, m_kg: float, g_mps2, wind_mps=(0.0, 0.0, 0.0)):
        """Thrust acceleration (pad frame, m/s^2) and thrust (N) at ``t_s``.

        Re-plans when due (from this state and mass, towards ``t_f``), then follows.
        ``wind_mps`` is the wind now (pad frame): the pointing cone is about the air
        velocity ``-(v - wind)``, base first into the flow; the plans assume no wind
        (gusts have zero mean and decorrelate within seconds).
        """
        r = np.asarray(r_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        wind = np.asarray(wind_mps, dtype=float)
        t_go = self.t_final_s - t_s
        if t_s >= self.t_next_plan_s and t_go > self.settings.replan_min_t_go_s:
            self._replan(t_s, r, v, m_kg, g_mps2, t_go)
        a = self._track(self.active, t_s, r, v, m_kg, wind)
        if self.previous is not None and t_s < self.t_switch_s + self.settings.blend_s:
            w = (t_s - self.t_switch_s) / self.settings.blend_s
            a = w * a + (1.0 - w) * self._track(self.previous, t_s, r, v, m_kg, wind)
        spec = self.socp.spec
        v_air = v - wind
        sp = float(np.linalg.norm(v_air))
        if sp > spec.pointing_speed_mps:
            # the plan obeys the cone; its PD correction must too (base first)
            a = project_into_cone(a, -v_air, spec.pointing_half_angle_rad
                                  - self.settings.cone_margin_rad)
        a_n = float(np.linalg.norm(a))
        if a_n == 0.0:  # projected to the apex: minimum thrust along the cone axis
            a = -v_air / (sp or 1.0) * 1e-9
            a_n = 1e-9
        thrust = min(max(m_kg * a_n, spec.thrust_min_n), spec.thrust_max_n)
        return a, thrust

    # ---- planning ---------------------------------------------------------------------
    def _replan(self, t_s, r, v, m_kg, g_mps2, t_go):
        st = self.settings
        self.t_next_plan_s = t_s + min(st.replan_period_s,
                                       max(st.replan_min_period_s, st.replan_fraction * t_go))
        act = self.active
        ref = shift_plan(act.plan, t_s - act.t0_s, self.socp.grid)
        ref["r"][0], ref["v"][0], ref["m"][0] = r, v, m_kg
        plan = replan(self.socp, ref, r, v, m_kg, t_go, g_mps2, self.atmosphere,
                      self.cd_of_mach, self.coefficients, st, self.log)
        if plan is None:
            self.failed_replans += 1
            return
        self.replans += 1
        self.previous = act
        self.active = _Active(plan, float(t_s))
        self.t_switch_s = float(t_s)
        self.t_final_s = float(t_s + plan.t_s[-1])


def replan(socp, ref, r, v, m_kg, t_go, g_mps2, atmosphere, cd_of_mach, coefficients,
           settings: FollowerSettings, log: list | None = None):
    """A plan from ``(r, v, m_kg)`` warm-started from ``ref``, trying the times to go
    ``t_go * settings.t_go_factors`` in turn; ``None`` when none is accepted.

    A plan is taken at once when converged, or when it obeys the nonlinear aerodynamics
    to ``settings.accept_defect_mps``; when no time to go gives one, the plan of least
    defect is taken if that is below ``settings.fallback_defect_mps`` (at high dynamic
    pressure the lift's linearisation holds within a few degrees of the reference only,
    and a few iterations leave a defect of 1-3 m/s that the follower's feedback absorbs
    and the next re-plans remove).  ``log`` (a list) receives one ``(iterations, solver
    seconds, accepted)`` entry per time to go tried.
    """
    best = None
    for factor in settings.t_go_factors:
        plan = plan_descent(socp, r, v, m_kg, t_go * factor, g_mps2, atmosphere, cd_of_mach,
                            ref=ref, max_iter=settings.max_iter, coefficients=coefficients)
        ok = plan.converged or (len(plan.t_s) > 0
                                and plan.max_virtual_mps < settings.accept_defect_mps)
        if log is not None:
            log.append((plan.iterations, float(sum(plan.solve_times_s)), bool(ok)))
        if ok:
            return plan
        if len(plan.t_s) and (best is None or plan.max_virtual_mps < best.max_virtual_mps):
            best = plan
    if best is not None and best.max_virtual_mps < settings.fallback_defect_mps:
        return best
    return None
