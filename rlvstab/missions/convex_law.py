"""Convex powered-descent guidance as a recovery law of the mission loop (issue 12).

``recovery.terminal_law = "convex"``: at re-ignition the law plans the minimum-propellant
descent with a free touchdown time (:func:`rlvstab.guidance.convex.plan_free_time`:
lossless convexification, the aerodynamics by successive convexification, the thrust
within a cone about ``-v``), then follows it with
:class:`~rlvstab.guidance.convex.follower.ConvexDescentGuidance` (re-plans towards the
touchdown time, continuous commands).  Its touchdown time replaces the mission's ``t_f``
(:attr:`ConvexLaw.t_final_s`).  The planner's models are the flight's own: the first
stage's aerodynamic table (``lift=True``: C_D and C_L at the plan's alpha_eff with the
body axis along the thrust, :mod:`rlvstab.guidance.convex.aero`; ``False``: C_D at
alpha_eff = 180 deg only), the flight's atmosphere table, the engine's throttle range and
Isp, the dry mass; gravity is the guidance's estimate in the pad frame at the plan.  The
follower inverts the aerodynamic response to a change of the thrust direction in its
corrections.  A start from which no descent lands (re-ignition too low or the pad out of
reach)
leaves :attr:`ConvexLaw.status` ``"guidance infeasible"``: the law then commands the
engine floor along ``-v`` and the flight ends without a landing.
"""

from __future__ import annotations

import math

import numpy as np

from rlvstab.guidance.convex import DescentSOCP, DescentSpec, plan_free_time
from rlvstab.guidance.convex.follower import ConvexDescentGuidance

__all__ = ["ConvexLaw"]

#: Planned touchdown descent rate, m/s: the first stage's engine floor exceeds its landing
#: weight, and a plan ending at rest stopped it 5 cm above the deck (contact at 2 cm), from
#: where the floor lifted it again (pad 8 km uprange, kappa 20 deg).
TOUCHDOWN_SPEED_MPS = 1.0


class ConvexLaw:
    """Recovery law: plan at re-ignition, then follow and re-plan (module docstring).

    Parameters
    ----------
    setup : FlightSetup
        Models of the flight (planner data taken from it).
    recovery : Recovery
        The mission's recovery settings (rate of the guidance updates).
    spec_overrides : dict, optional
        :class:`~rlvstab.guidance.convex.DescentSpec` fields to override (cone, glide
        slope, dynamic-pressure ceiling, ...).
    n_nodes : int
        Nodes of the convex subproblem.
    t_bounds_s : (float, float)
        Range of the time-of-flight search at re-ignition, s.
    lift : bool
        Plan with the stage's lift and its drag off the axis (the table at the plan's
        ``alpha_eff``, body axis along the thrust); ``False``: base-first drag only.
    """

    def __init__(self, setup, recovery, spec_overrides: dict | None = None, n_nodes: int = 40,
                 t_bounds_s=(40.0, 120.0), lift: bool = True):
        env = setup.env
        fields = dict(isp_s=setup.engine.isp_s, thrust_min_n=setup.thrust_min_n,
                      thrust_max_n=setup.thrust_max_n, dry_mass_kg=setup.m_dry_kg,
                      s_ref_m2=env.s_ref, touchdown_speed_mps=TOUCHDOWN_SPEED_MPS)
        fields.update(spec_overrides or {})
        self.spec = DescentSpec(**fields)
        self.socp = DescentSOCP(self.spec, n_nodes=n_nodes)
        coefficients = setup.stage_coefficients
        self.cd_of_mach = lambda mach: coefficients(math.pi, mach)[0]
        self.coefficients = coefficients if lift else None
        self.atmosphere = env.density_sound
        self.t_bounds_s = tuple(t_bounds_s)
        self.follower: ConvexDescentGuidance | None = None
        self.t_final_s: float | None = None
        self.status = "not started"
        self.first_plan = None

    def _start(self, t, r_r, v_r, g_r, mass_kg):
        plan, _ = plan_free_time(self.socp, r_r, v_r, mass_kg, g_r, self.atmosphere,
                                 self.cd_of_mach, t_bounds_s=self.t_bounds_s, n_scan=5,
                                 n_refine=4, coefficients=self.coefficients)
        if plan is None:
            self.status = "guidance infeasible"
            return
        self.first_plan = plan
        self.follower = ConvexDescentGuidance(self.socp, plan, t, self.atmosphere,
                                              self.cd_of_mach,
                                              coefficients=self.coefficients)
        self.t_final_s = self.follower.t_final_s
        self.status = "following"

    def acceleration(self, t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients):
        """Commanded thrust acceleration in the recovery-pad frame, m/s^2."""
        if self.status == "not started":
            self._start(t, r_r, v_r, g_r, mass_kg)
        if self.follower is None:  # infeasible: engine floor along -v, no landing
            v = np.asarray(v_r, dtype=float)
            n = float(np.linalg.norm(v)) or 1.0
            a = -v / n * (self.spec.thrust_min_n / mass_kg)
            return tuple(float(x) for x in a)
        a, _ = self.follower.command(t, r_r, v_r, mass_kg, g_r)
        self.t_final_s = self.follower.t_final_s
        return tuple(float(x) for x in a)

    def applied(self, thrust_n, mass_kg, a_cmd, dt_s):
        """The thrust actually commanded (the follower tracks the state, not the input)."""

    def summary(self) -> dict:
        """Planning record: status, first plan, re-plans (JSON-ready)."""
        out = {"status": self.status, "t_final_s": self.t_final_s}
        if self.first_plan is not None:
            p = self.first_plan
            out.update(first_plan_t_flight_s=float(p.t_s[-1]),
                       first_plan_propellant_kg=p.propellant_kg,
                       first_plan_iterations=p.iterations)
        if self.follower is not None:
            f = self.follower
            out.update(replans=f.replans, failed_replans=f.failed_replans,
                       replan_iterations=list(f.iterations))
        return out
