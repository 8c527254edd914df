"""Convex powered-descent guidance as a recovery law of the mission loop (issue 12).

``[recovery] guidance = "convex"``: at re-ignition the law plans the minimum-propellant
descent with a free touchdown time (:func:`rlvstab.guidance.convex.plan_free_time`:
lossless convexification, the aerodynamics by successive convexification, the thrust
within a cone about ``-v``), then follows it with
:class:`~rlvstab.guidance.convex.follower.ConvexDescentGuidance` (re-plans towards the
touchdown time, continuous commands, the cone about the air velocity).  Its touchdown
time replaces the mission's ``t_f`` (:attr:`ConvexLaw.t_final_s`).  The planner's models
are the flight's own: the first stage's aerodynamic table (``lift=True``: C_D and C_L at
the plan's alpha_eff with the body axis along the thrust,
:mod:`rlvstab.guidance.convex.aero`; ``False``: C_D at alpha_eff = 180 deg only), the
flight's atmosphere table, the engine's throttle range and Isp, the dry mass; gravity is
the guidance's estimate in the pad frame at the plan.

The time-of-flight search is the expensive part (9 times of flight, 40-60 convex
subproblems each).  It is done once from the *nominal* re-ignition state
(``setup.nominal_reignition``: where the un-propelled stage of the pad computation crosses
the ignition altitude) and memoised in ``setup.memo`` (an object with ``get(kind,
key_parts, compute)``, e.g. :class:`rlvstab.studies.store.Store`, owned by the caller),
keyed on everything the plan depends on.  A flight that starts elsewhere (wind, a
dispersed vehicle) re-plans from its own state warm-started from that plan; without a
nominal state the law plans from its own state (memoised on it).  A start from which no
descent lands (re-ignition too low or the pad out of reach) leaves :attr:`ConvexLaw.status`
``"guidance infeasible"`` and sets :attr:`ConvexLaw.stop_reason`: the law then commands
the engine floor along ``-v`` and the loop ends the flight without a landing.
"""

from __future__ import annotations

import math
import time

import numpy as np

from rlvstab.environment.gravity import j2_acceleration_ecef
from rlvstab.guidance.convex import DescentSOCP, DescentSpec, plan_free_time
from rlvstab.guidance.convex.follower import (ConvexDescentGuidance, FollowerSettings, replan,
                                              shift_plan)
from rlvstab.guidance.convex.problem import touchdown_grid
from rlvstab.missions.config import ConvexSettings

__all__ = ["ConvexLaw", "INFEASIBLE"]

#: Planned touchdown descent rate, m/s: the first stage's engine floor exceeds its landing
#: weight, and a plan ending at rest stopped it 5 cm above the deck (contact at 2 cm), from
#: where the floor lifted it again (pad 8 km uprange, kappa 20 deg).
TOUCHDOWN_SPEED_MPS = 1.0
#: Outcome of a flight whose guidance found no descent from its re-ignition state.
INFEASIBLE = "guidance infeasible"
#: Heights at which the atmosphere is sampled for the memo key, m.
_KEY_HEIGHTS_M = tuple(float(h) for h in range(0, 40001, 1000))


class ConvexLaw:
    """Recovery law: plan at re-ignition, then follow and re-plan (module docstring).

    Parameters
    ----------
    setup : FlightSetup
        Models of the flight (planner data taken from it; ``memo`` and
        ``nominal_reignition`` when it has them).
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
    fine_fraction, fine_share : float
        Node spacing (:func:`~rlvstab.guidance.convex.problem.touchdown_grid`): the last
        ``fine_fraction`` of the time of flight gets ``fine_share`` of the intervals.
    settings : FollowerSettings, optional
        Re-planning cadence and tracking gains.  Default: :class:`FollowerSettings`, with
        the mission's ``[recovery.convex]`` terminal flare
        (``recovery.convex.follower_overrides()``) when the attitude dynamics are flown
        (``setup.attitude == "closed-loop"``, set by
        :func:`rlvstab.missions.closed_loop.simulate_closed_loop`).  The flare hands the
        attitude loop a near-vertical command in the last seconds, where its authority is
        the TVC alone (Q < 0.3 kPa below 50 m); with perfect attitude there is no such
        limit and the flare only takes horizontal authority away (measured,
        ``docs/convex-guidance.md``, "Terminal flare").  The plans' terminal corridor
        (``spec_overrides``' ``corridor_height_m``) is the closed loop's too: under perfect
        attitude it is dropped ("Terminal corridor").
    memo : object, optional
        Memo of the first plan (default ``setup.memo``).
    solver_tolerance : float
        Clarabel's gap and feasibility tolerances of the subproblems
        (:class:`~rlvstab.guidance.convex.problem.DescentSOCP`).
    """

    def __init__(self, setup, recovery, spec_overrides: dict | None = None, n_nodes: int = 40,
                 t_bounds_s=(40.0, 120.0), lift: bool = True, fine_fraction: float = 0.0,
                 fine_share: float = 0.0, settings: FollowerSettings | None = None,
                 memo=None, solver_tolerance: float = 1.0e-8):
        env = setup.env
        fields = dict(isp_s=setup.engine.isp_s, thrust_min_n=setup.thrust_min_n,
                      thrust_max_n=setup.thrust_max_n, dry_mass_kg=setup.m_dry_kg,
                      s_ref_m2=env.s_ref, touchdown_speed_mps=TOUCHDOWN_SPEED_MPS)
        fields.update(spec_overrides or {})
        flown = getattr(setup, "attitude", "perfect") == "closed-loop"
        if not flown:
            # the terminal corridor, like the flare, is the closed loop's: under perfect
            # attitude its re-plans failed 3-4 times in one of 23 flights each (DRL seed 16,
            # RTLS seed 6, landing at 2.4 and 1.3 m/s across) and 23 of 23 land without
            fields["corridor_height_m"] = 0.0
        self.spec = DescentSpec(**fields)
        self.setup = setup
        self.n_nodes = int(n_nodes)
        self.solver_tolerance = float(solver_tolerance)
        self.grid = touchdown_grid(self.n_nodes, fine_fraction, fine_share)
        self._socp: DescentSOCP | None = None       # built on first use (re-ignition)
        coefficients = setup.stage_coefficients
        self.cd_of_mach = lambda mach: coefficients(math.pi, mach)[0]
        self.coefficients = coefficients if lift else None
        self.lift = bool(lift)
        self.atmosphere = env.density_sound
        self.t_bounds_s = tuple(float(x) for x in t_bounds_s)
        if settings is None:
            convex = getattr(recovery, "convex", None)
            settings = FollowerSettings(**(convex.follower_overrides()
                                           if convex is not None and flown else {}))
        self.settings = settings
        convex = getattr(recovery, "convex", None) or ConvexSettings()
        #: The first plan's first node is along the body axis at ignition within the
        #: turn-rate bound over this time (one guidance period), s.
        self.ignition_hold_s = float(convex.ignition_hold_s)
        #: The first plan's re-plan from a start other than the nominal one: more SCvx
        #: iterations than a re-plan in flight (the start may be further from the
        #: reference).
        self.start_settings = FollowerSettings(max_iter=int(convex.start_max_iter))
        self.memo = memo if memo is not None else getattr(setup, "memo", None)
        self.follower: ConvexDescentGuidance | None = None
        self.t_final_s: float | None = None
        self.status = "not started"
        self.stop_reason: str | None = None
        self.first_plan = None
        self.start = {}

    # ---- the first plan ---------------------------------------------------------------
    @property
    def socp(self) -> DescentSOCP:
        """The convex subproblem (built on first use: a law of a ballistic run costs
        nothing)."""
        if self._socp is None:
            self._socp = DescentSOCP(self.spec, n_nodes=self.n_nodes,
                                     node_fractions=self.grid,
                                     solver_tolerance=self.solver_tolerance)
            if self.memo is not None:
                # the matrices' index layouts, shared by the flights of one memo (a
                # campaign, warm flights): each is built once, not once per flight
                self._socp.share_layouts(self.memo.get(
                    "convex-socp-layouts", self._socp.layout_key(), dict))
        return self._socp

    def _problem(self) -> DescentSOCP:
        return self.socp

    def _nominal_start(self):
        """The nominal re-ignition state in the pad frame ``(r, v, m, g)``, or ``None``."""
        nom = getattr(self.setup, "nominal_reignition", None)
        if nom is None:
            return None
        st = self.setup
        C = np.asarray(st.C_r_e, dtype=float)
        r_e = np.asarray(nom[1:4], dtype=float)
        g_e = np.asarray(j2_acceleration_ecef(*r_e), dtype=float)
        if st.gravity_residual is not None:
            g_e = g_e + np.asarray(st.gravity_residual(*r_e), dtype=float)
        return (C @ (r_e - np.asarray(st.r_pad_e, dtype=float)),
                C @ np.asarray(nom[4:7], dtype=float), float(nom[7]) + st.m_dry_kg, C @ g_e)

    def _ignition_start(self, v) -> dict:
        """The first plan's first node along the body axis at ignition: base first,
        ``-v`` (the flip-over ends base first at the re-ignition altitude: the DRL stage
        is 0.6 deg off -v_air there), within one guidance period of the turn-rate bound;
        its thrust is free (the engine ignites)."""
        v = np.asarray(v, dtype=float)
        return {"direction": -v / np.linalg.norm(v),
                "angle_rad": min(self.spec.turn_rate_max_radps * self.ignition_hold_s, 0.5),
                "thrust_n": None}

    def _search(self, r, v, m, g):
        plan, _ = plan_free_time(self._problem(), r, v, m, g, self.atmosphere,
                                 self.cd_of_mach, t_bounds_s=self.t_bounds_s, n_scan=5,
                                 n_refine=4, coefficients=self.coefficients,
                                 start=self._ignition_start(v))
        return plan

    def _memo_plan(self, r, v, m, g):
        """:meth:`_search` from this start, through the memo (``None``: infeasible)."""
        r, v, g = (tuple(float(x) for x in a) for a in (r, v, g))
        m = float(m)
        if self.memo is None:
            return self._search(r, v, m, g)
        table = getattr(self.setup.stage_coefficients, "__self__", None)
        air = tuple(self.atmosphere(h) for h in _KEY_HEIGHTS_M)
        key = (self.spec, self.grid, self.t_bounds_s, self.lift, table, air, r, v, m, g,
               ("start along -v", self.ignition_hold_s))
        return self.memo.get("convex-first-plan", key, lambda: self._search(r, v, m, g))

    def _first(self, r, v, m, g):
        """The first plan from the actual start: the (memoised) nominal plan, re-planned
        from here when the start differs, else a search from here."""
        nominal = self._nominal_start()
        same = nominal is not None and np.array_equal(nominal[0], r) \
            and np.array_equal(nominal[1], v) and nominal[2] == m
        self.start["from_nominal"] = nominal is not None
        if nominal is None or same:
            return self._memo_plan(r, v, m, g)
        ref_plan = self._memo_plan(*nominal)
        if ref_plan is not None:
            ref = shift_plan(ref_plan, 0.0, self.grid)
            ref["r"][0], ref["v"][0], ref["m"][0] = r, v, m
            plan = replan(self._problem(), ref, r, v, m, float(ref_plan.t_s[-1]), g,
                          self.atmosphere, self.cd_of_mach, self.coefficients,
                          self.start_settings, start=self._ignition_start(v))
            if plan is not None:
                return plan
        self.start["searched"] = True
        return self._memo_plan(r, v, m, g)

    def _start(self, t, r_r, v_r, g_r, mass_kg):
        wall0 = time.perf_counter()
        r, v, g = (np.asarray(a, dtype=float) for a in (r_r, v_r, g_r))
        plan = self._first(r, v, float(mass_kg), g)
        self.start["wall_s"] = time.perf_counter() - wall0
        if plan is None:
            self.status = self.stop_reason = INFEASIBLE
            return
        self.first_plan = plan
        self.follower = ConvexDescentGuidance(self._problem(), plan, t, self.atmosphere,
                                              self.cd_of_mach, settings=self.settings,
                                              coefficients=self.coefficients,
                                              compile_command=_compiled_command)
        self.t_final_s = self.follower.t_final_s
        self.status = "following"

    # ---- the recovery-law interface ---------------------------------------------------
    def acceleration(self, t, s, t_go, r_r, v_r, g_r, g_res, wind_e, mass_kg, coefficients):
        """Commanded thrust acceleration in the recovery-pad frame, m/s^2."""
        if self.status == "not started":
            self._start(t, r_r, v_r, g_r, mass_kg)
        if self.follower is None:  # infeasible: engine floor along -v, no landing
            v = np.asarray(v_r, dtype=float)
            n = float(np.linalg.norm(v)) or 1.0
            a = -v / n * (self.spec.thrust_min_n / mass_kg)
            return tuple(float(x) for x in a)
        wind_r = np.asarray(self.setup.C_r_e, dtype=float) @ np.asarray(wind_e, dtype=float)
        a, _ = self.follower.command(t, r_r, v_r, mass_kg, g_r, wind_r)
        self.t_final_s = self.follower.t_final_s
        return tuple(float(x) for x in a)

    def applied(self, thrust_n, mass_kg, a_cmd, dt_s):
        """The thrust actually commanded (the follower tracks the state, not the input)."""

    def summary(self) -> dict:
        """Planning record: status, first plan, re-plans, solver costs (JSON-ready)."""
        out = {"status": self.status, "t_final_s": self.t_final_s,
               "start": dict(self.start)}
        if self.first_plan is not None:
            p = self.first_plan
            out.update(first_plan_t_flight_s=float(p.t_s[-1]),
                       first_plan_propellant_kg=p.propellant_kg,
                       first_plan_iterations=p.iterations)
        if self.follower is not None:
            f = self.follower
            out.update(replans=f.replans, failed_replans=f.failed_replans,
                       replan_iterations=list(f.iterations),
                       replan_solver_s=float(sum(s for _, s, _ in f.log)),
                       commands=f.commands, turn_limited=f.turn_limited,
                       thrust_limited=f.thrust_limited, cone_exceeded=f.cone_exceeded)
        return out


def _compiled_command(guidance):
    """The follower's compiled command for ``guidance``, or ``None``
    (:func:`rlvstab.guidance.convex.follower_kernel.compiled_command`; imported on use)."""
    from rlvstab.guidance.convex.follower_kernel import compiled_command
    return compiled_command(guidance)
