"""Convex descent guidance in the loop: plan, re-plan, and follow the plan continuously.

Planning (seldom, expensive) and following (every guidance step, cheap, continuous) are
separate: :class:`ConvexDescentGuidance` re-plans from the current state and true mass at
a fixed cadence towards the fixed touchdown time ``t_f`` of the first plan (warm-started
from the last plan, so a re-plan needs few iterations), and between re-plans commands the
plan's thrust acceleration interpolated in time plus a PD correction towards the plan's
state, projected into the plan's pointing cone about ``-v`` (base first).  At a re-plan
the command moves from the old plan's to the new plan's over ``blend_s``, so the thrust
command never steps.  A failed or inaccurate re-plan keeps the
last plan and is counted.

Interface of a recovery guidance law (the mission loop's strategy): ``command(t_s, r_m,
v_mps, m_kg, g_mps2)`` in the recovery-pad frame returns the commanded thrust
acceleration vector (m/s^2) and the thrust magnitude (N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rlvstab.guidance.cone import project_into_cone
from rlvstab.guidance.convex.aero import direction_jacobians
from rlvstab.guidance.convex.scvx import DescentPlan, plan_descent, resample_plan

__all__ = ["FollowerSettings", "ConvexDescentGuidance", "shift_plan"]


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
    max_iter : int
        Most SCvx iterations of a re-plan.
    accept_defect_mps : float
        A re-plan that has not met the SCvx convergence test is still taken when it
        obeys the nonlinear drag to this velocity defect per node, m/s.
    t_go_factors : tuple of float
        Times to go tried, as factors of the current one, until a re-plan is found (the
        touchdown time is free: with more drag than planned the stage arrives later,
        and base-first thrust cannot make it earlier).
    """

    replan_period_s: float = 4.0
    replan_fraction: float = 0.1
    replan_min_period_s: float = 1.0
    replan_min_t_go_s: float = 1.5
    blend_s: float = 1.0
    k_pos_per_s2: float = 0.25
    k_vel_per_s: float = 1.0
    max_iter: int = 15
    accept_defect_mps: float = 0.5
    t_go_factors: tuple = (1.0, 1.08, 0.93, 1.17, 0.86)


def shift_plan(plan: DescentPlan, t_elapsed_s: float, n: int) -> dict:
    """The remainder of a plan after ``t_elapsed_s``, resampled on ``n`` nodes (a warm start)."""
    return resample_plan(plan, np.linspace(t_elapsed_s, plan.t_s[-1], n))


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
        self.iterations: list = []

    # ---- following --------------------------------------------------------------------
    def _track(self, act: _Active, t_s, r, v, m_kg):
        p = act.plan
        tau = min(max(t_s - act.t0_s, 0.0), p.t_s[-1])
        u = np.array([np.interp(tau, p.t_s, p.u_mps2[:, i]) for i in range(3)])
        rp = np.array([np.interp(tau, p.t_s, p.r_m[:, i]) for i in range(3)])
        vp = np.array([np.interp(tau, p.t_s, p.v_mps[:, i]) for i in range(3)])
        s = self.settings
        corr = -s.k_pos_per_s2 * (r - rp) - s.k_vel_per_s * (v - vp)
        return u + self._invert_aero(r, v, u, m_kg, corr)

    def _invert_aero(self, r, v, u, m_kg, corr):
        """The thrust-acceleration change that yields the acceleration change ``corr``.

        With the body axis along the thrust a change of the thrust direction changes the
        aerodynamic force too, ``da = (I + J) du`` (``J`` of
        :func:`~rlvstab.guidance.convex.aero.direction_jacobians`; base first at the
        engine floor its lateral gain is ``1 + K``, ``K`` down to -100 at high Q: the
        lateral response inverts); ``du = (I + J)^-1 corr``.  Without ``coefficients``
        (drag only) ``du = corr``.
        """
        if self.coefficients is None or not np.any(u):
            return corr
        jac, _ = direction_jacobians(r[None], v[None], u[None], np.array([m_kg]),
                                     self.socp.spec, self.atmosphere, self.coefficients,
                                     np.zeros(3))
        gain = np.eye(3) + jac[0]
        if np.linalg.cond(gain) > 1e6:
            return corr
        return np.linalg.solve(gain, corr)

    def command(self, t_s: float, r_m, v_mps, m_kg: float, g_mps2):
        """Thrust acceleration (pad frame, m/s^2) and thrust (N) at ``t_s``.

        Re-plans when due (from this state and mass, towards ``t_f``), then follows.
        """
        r = np.asarray(r_m, dtype=float)
        v = np.asarray(v_mps, dtype=float)
        t_go = self.t_final_s - t_s
        if t_s >= self.t_next_plan_s and t_go > self.settings.replan_min_t_go_s:
            self._replan(t_s, r, v, m_kg, g_mps2, t_go)
        a = self._track(self.active, t_s, r, v, m_kg)
        if self.previous is not None and t_s < self.t_switch_s + self.settings.blend_s:
            w = (t_s - self.t_switch_s) / self.settings.blend_s
            a = w * a + (1.0 - w) * self._track(self.previous, t_s, r, v, m_kg)
        spec = self.socp.spec
        if float(np.linalg.norm(v)) > spec.pointing_speed_mps:
            # the plan obeys the cone; its PD correction must too (base first)
            a = project_into_cone(a, -v, spec.pointing_half_angle_rad)
        a_n = float(np.linalg.norm(a))
        if a_n == 0.0:  # projected to the apex: minimum thrust along the cone axis
            a = -v / float(np.linalg.norm(v)) * 1e-9
            a_n = 1e-9
        thrust = min(max(m_kg * a_n, spec.thrust_min_n), spec.thrust_max_n)
        return a, thrust

    # ---- planning ---------------------------------------------------------------------
    def _replan(self, t_s, r, v, m_kg, g_mps2, t_go):
        st = self.settings
        self.t_next_plan_s = t_s + min(st.replan_period_s,
                                       max(st.replan_min_period_s, st.replan_fraction * t_go))
        act = self.active
        ref = shift_plan(act.plan, t_s - act.t0_s, self.socp.n)
        ref["r"][0], ref["v"][0], ref["m"][0] = r, v, m_kg
        for factor in self.settings.t_go_factors:
            plan = plan_descent(self.socp, r, v, m_kg, t_go * factor, g_mps2,
                                self.atmosphere, self.cd_of_mach, ref=ref,
                                max_iter=self.settings.max_iter,
                                coefficients=self.coefficients)
            self.iterations.append(plan.iterations)
            if plan.converged or (len(plan.t_s) and plan.max_virtual_mps
                                  < self.settings.accept_defect_mps):
                break
        else:
            self.failed_replans += 1
            return
        self.replans += 1
        self.previous = act
        self.active = _Active(plan, float(t_s))
        self.t_switch_s = float(t_s)
        self.t_final_s = float(t_s + plan.t_s[-1])
