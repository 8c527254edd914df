"""Powered-descent problem data and the parametrised second-order cone programme.

Fuel-optimal descent to the recovery pad (pad frame: ``x, y`` horizontal, ``z`` up, origin
on the deck), posed by lossless convexification (Açıkmeşe & Ploen 2007; Blackmore,
Açıkmeşe & Scharf 2010) with the states ``r, v`` and the log-mass ``z = ln m``, the
thrust acceleration ``u = T / m`` and its slack ``sigma >= |u|``:

    dr/dt = v,   dv/dt = u + g + D(r, v, z, u/|u|),   dz/dt = -sigma / (Isp g0)

    |u| <= sigma
    T_min e^{-zr} [1 - dz + dz^2 / 2] <= sigma <= T_max e^{-zr} [1 - dz],  dz = z - zr

the Taylor forms of ``T_min e^{-z} <= sigma <= T_max e^{-z}`` (the upper one conservative)
about the log-mass ``zr(t)`` of the reference trajectory (Açıkmeşe & Ploen expand about the
lightest reachable mass ``ln(m0 - T_max t / (Isp g0))``; with this booster's thrust-to-
weight ratio of ~7 that mass falls below the dry mass within the burn, so the expansion is
taken about the iterate, exact at convergence), and ``ln(max(m0 - T_max t / (Isp g0),
m_dry)) <= z <= ln(m0 - T_min t / (Isp g0))``.  The
aerodynamic drag of the stage flown base-first, ``D = -(rho S C_D / 2 m) |v| v`` (or the
table's drag and lift with the body axis along the thrust, affine in ``u`` per node after
linearisation: ``scvx.linearise``), is linearised about a reference trajectory
(successive convexification, Mao, Szmuk & Açıkmeşe 2016) with a virtual control that
keeps every subproblem feasible and a
quadratic trust-region penalty (the penalised trust region of Malyuta et al., IEEE
Control Systems 2022).  Further constraints: the thrust within ``kappa`` of ``-v``
(base first: the engine faces the flow) while the speed is above a threshold, a glide
slope over the pad, a tilt limit from the vertical in the last nodes, an optional
dynamic-pressure ceiling (linearised), a landing-approach limit on the descent rate, a
thrust margin left to the follower, and the terminal state ``r = 0``, ``v = (0, 0,
-touchdown_speed_mps)`` with a vertical thrust.

The problem is built once per node count with cvxpy parameters (disciplined parametrised
programming), so a re-plan only changes parameter values; the solver is Clarabel.
Variables are scaled (length ``L``, speed ``V``, time ``L / V``).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

from rlvstab.errors import ConfigError

__all__ = ["DescentSpec", "DescentSOCP"]

G0_MPS2 = 9.80665


@dataclass(frozen=True)
class DescentSpec:
    """Vehicle and constraint data of the descent problem (SI units, radians).

    Attributes
    ----------
    isp_s : float
        Specific impulse, s.
    thrust_min_n, thrust_max_n : float
        Engine throttle range while the engine burns, N.
    dry_mass_kg : float
        Mass with empty tanks, kg (a lower bound on the final mass).
    s_ref_m2 : float
        Aerodynamic reference area, m^2.
    pointing_half_angle_rad : float
        ``kappa``: the thrust stays within this angle of ``-v`` while ``|v|`` exceeds
        ``pointing_speed_mps``, in (0, pi/2).
    pointing_speed_mps : float
        Speed above which the pointing cone applies, m/s.
    glide_slope_rad : float
        Minimum elevation of the stage seen from the pad, in [0, pi/2).
    tilt_max_rad : float
        Maximum angle of the thrust from the pad vertical over the last
        ``terminal_tilt_nodes`` nodes.
    terminal_tilt_nodes : int
        Number of final nodes with the tilt limit.
    q_max_pa : float
        Dynamic-pressure ceiling, Pa (``inf``: none).
    thrust_plan_fraction : float
        The plan uses at most this fraction of ``thrust_max_n``, in (0, 1]: the rest is
        the follower's authority to correct deviations from the plan (a plan that needs
        full thrust in its final burn leaves none).
    touchdown_speed_mps : float
        Planned descent rate at touchdown, m/s (the terminal state is ``r = 0``, ``v = (0,
        0, -touchdown_speed_mps)``): a stage whose engine floor exceeds its weight cannot
        hover, and a plan ending at rest stops it just above the deck, from where the
        floor lifts it again.
    approach_time_s, approach_speed_mps : float
        Landing-approach limit on the descent rate, ``-v_z <= approach_speed_mps + z /
        approach_time_s`` (``approach_time_s = inf``: none): the final braking starts
        high enough to be followed, instead of a full-thrust burn in the last seconds.
    """

    isp_s: float
    thrust_min_n: float
    thrust_max_n: float
    dry_mass_kg: float
    s_ref_m2: float
    pointing_half_angle_rad: float = math.radians(20.0)
    pointing_speed_mps: float = 30.0
    glide_slope_rad: float = math.radians(30.0)
    tilt_max_rad: float = math.radians(10.0)
    terminal_tilt_nodes: int = 3
    q_max_pa: float = math.inf
    thrust_plan_fraction: float = 0.8
    approach_time_s: float = 4.0
    approach_speed_mps: float = 3.0
    touchdown_speed_mps: float = 0.0

    def __post_init__(self):
        checks = (
            ("isp_s", self.isp_s > 0.0, "a positive number of seconds"),
            ("thrust_min_n", self.thrust_min_n > 0.0, "a positive force below thrust_max_n"),
            ("thrust_max_n", self.thrust_max_n > self.thrust_min_n,
             "a force above thrust_min_n"),
            ("dry_mass_kg", self.dry_mass_kg > 0.0, "a positive mass"),
            ("s_ref_m2", self.s_ref_m2 >= 0.0, "an area >= 0"),
            ("pointing_half_angle_rad", 0.0 < self.pointing_half_angle_rad < 0.5 * math.pi,
             "an angle in (0, 90) deg"),
            ("pointing_speed_mps", self.pointing_speed_mps >= 0.0, "a speed >= 0"),
            ("glide_slope_rad", 0.0 <= self.glide_slope_rad < 0.5 * math.pi,
             "an angle in [0, 90) deg"),
            ("tilt_max_rad", 0.0 < self.tilt_max_rad <= 0.5 * math.pi,
             "an angle in (0, 90] deg"),
            ("terminal_tilt_nodes", self.terminal_tilt_nodes >= 1, "an integer >= 1"),
            ("q_max_pa", self.q_max_pa > 0.0, "a pressure > 0 (inf: no ceiling)"),
            ("thrust_plan_fraction", 0.0 < self.thrust_plan_fraction <= 1.0
             and self.thrust_plan_fraction * self.thrust_max_n > self.thrust_min_n,
             "a fraction in (0, 1] leaving the planned maximum above thrust_min_n"),
            ("approach_time_s", self.approach_time_s > 0.0, "a time > 0 s (inf: none)"),
            ("approach_speed_mps", self.approach_speed_mps >= 0.0, "a speed >= 0"),
            ("touchdown_speed_mps", 0.0 <= self.touchdown_speed_mps
             <= self.approach_speed_mps, "a speed in [0, approach_speed_mps]"),
        )
        for key, ok, allowed in checks:
            value = getattr(self, key)
            if not ok or (isinstance(value, float) and math.isnan(value)):
                raise ConfigError(f"must be {allowed}", key=key, value=value)

    @property
    def alpha_spm(self) -> float:
        """Mass-flow coefficient ``1 / (Isp g0)``, s/m (Eq. 26)."""
        return 1.0 / (self.isp_s * G0_MPS2)


class DescentSOCP:
    """The parametrised convex subproblem of one successive-convexification iteration.

    Built once for ``n_nodes``; :meth:`solve` sets the parameters (initial state, time of
    flight, gravity, the reference trajectory's drag linearisation, pointing axes) and
    solves.  Scaled units: length ``length_m``, speed ``speed_mps``.

    Parameters
    ----------
    spec : DescentSpec
    n_nodes : int
        Number of nodes (>= 5).
    length_m, speed_mps : float
        Scales of position and velocity.
    w_fuel, w_virtual, w_trust : float
        Weights of the final log-mass (``w_fuel = 100``: one unit per per cent of mass),
        the virtual-control 1-norm and the trust-region penalty.
    """

    def __init__(self, spec: DescentSpec, n_nodes: int = 40, length_m: float = 1000.0,
                 speed_mps: float = 100.0, w_fuel: float = 100.0, w_virtual: float = 1.0e4,
                 w_trust: float = 1.0):
        if int(n_nodes) < 5:
            raise ConfigError("must be an integer >= 5", key="n_nodes", value=n_nodes)
        self.spec = spec
        self.n = n = int(n_nodes)
        self.L, self.V = float(length_m), float(speed_mps)
        self.A = self.V * self.V / self.L          # acceleration scale
        self._build(n, float(w_fuel), float(w_virtual), float(w_trust))

    # ---- construction -------------------------------------------------------------------
    def _build(self, n: int, w_fuel: float, w_vc: float, w_tr: float) -> None:
        P = cp.Parameter
        self.r = r = cp.Variable((n, 3), name="r")
        self.v = v = cp.Variable((n, 3), name="v")
        self.z = z = cp.Variable(n, name="z")
        self.u = u = cp.Variable((n, 3), name="u")
        self.s = s = cp.Variable(n, name="sigma")
        self.nu = nu = cp.Variable((n - 1, 3), name="nu")
        self.dz = dz = cp.Variable(n, name="dz")
        p = self.p = {
            "r0": P(3), "v0": P(3), "zinit": P(), "dt": P(nonneg=True),
            "g_dt": P(3), "alpha_dt": P(nonneg=True),
            "zref": P(n), "zmin": P(n), "zmax": P(n), "mu1": P(n, nonneg=True),
            "mu2": P(n, nonneg=True),
            "dcst_dt": P((n, 3)), "dz_dt": P((n, 3)), "dh_dt": P((n, 3)),
            "axis": P((n, 3)), "cos_k": P(n), "rbar": P((n, 3)), "vbar": P((n, 3)),
            "q_lin_v": P((n, 3)), "q_lin_h": P(n), "q_rhs": P(n),
            "wu": P(nonneg=True), "wu_ubar": P((n, 3)),
        }
        self.dv_dt = [P((3, 3)) for _ in range(n)]
        self.lu_dt = [P((3, 3)) for _ in range(n)]     # lift per unit thrust acceleration
        cons = [r[0] == p["r0"], v[0] == p["v0"], z[0] == p["zinit"],
                r[n - 1] == 0,
                v[n - 1] == np.array([0.0, 0.0, -self.spec.touchdown_speed_mps / self.V]),
                u[n - 1, 0:2] == 0,
                dz == z - p["zref"], z >= p["zmin"], z <= p["zmax"]]
        drag = [p["dcst_dt"][k] + self.dv_dt[k] @ v[k] + p["dz_dt"][k] * z[k]
                + p["dh_dt"][k] * r[k, 2] + self.lu_dt[k] @ u[k] for k in range(n)]
        for k in range(n - 1):
            cons += [r[k + 1] == r[k] + 0.5 * p["dt"] * (v[k] + v[k + 1]),
                     v[k + 1] == v[k] + 0.5 * p["dt"] * (u[k] + u[k + 1]) + p["g_dt"]
                     + 0.5 * (drag[k] + drag[k + 1]) + nu[k],
                     z[k + 1] == z[k] - 0.5 * p["alpha_dt"] * (s[k] + s[k + 1])]
        cons += [cp.norm(u, 2, axis=1) <= s,
                 cp.multiply(p["mu1"], 1 - dz + 0.5 * cp.square(dz)) <= s,
                 s <= cp.multiply(p["mu2"], 1 - dz),
                 cp.sum(cp.multiply(p["axis"], u), axis=1) >= cp.multiply(p["cos_k"], s)]
        tan_gs = math.tan(self.spec.glide_slope_rad)
        if tan_gs > 0.0:
            cons.append(tan_gs * cp.norm(r[:, 0:2], 2, axis=1) <= r[:, 2])
        else:
            cons.append(r[:, 2] >= 0)
        m_t = self.spec.terminal_tilt_nodes
        cons.append(u[n - m_t:, 2] >= math.cos(self.spec.tilt_max_rad) * s[n - m_t:])
        if math.isfinite(self.spec.approach_time_s):
            cons.append(-v[:, 2] <= self.spec.approach_speed_mps / self.V
                        + r[:, 2] * (self.L / self.V) / self.spec.approach_time_s)
        if math.isfinite(self.spec.q_max_pa):
            cons.append(cp.sum(cp.multiply(p["q_lin_v"], v), axis=1)
                        + cp.multiply(p["q_lin_h"], r[:, 2]) <= p["q_rhs"])
        trust = cp.sum_squares(r - p["rbar"]) + cp.sum_squares(v - p["vbar"]) \
            + cp.sum_squares(dz) + cp.sum_squares(p["wu"] * u - p["wu_ubar"])
        self.objective = -w_fuel * z[n - 1] + w_vc * cp.sum(cp.abs(nu)) + w_tr * trust
        self.problem = cp.Problem(cp.Minimize(self.objective), cons)
        if not self.problem.is_dpp():  # pragma: no cover - a construction error
            raise RuntimeError("descent SOCP is not DPP")

    # ---- one solve --------------------------------------------------------------------
    def solve(self, *, r0_m, v0_mps, m0_kg, t_flight_s, g_mps2, ref, lin) -> dict:
        """Solve the subproblem about a reference trajectory.

        Parameters
        ----------
        r0_m, v0_mps : array_like, shape (3,)
            Initial position and velocity in the pad frame.
        m0_kg : float
            Initial mass.
        t_flight_s : float
            Time of flight.
        g_mps2 : array_like, shape (3,)
            Gravity in the pad frame (uniform).
        ref : dict
            Reference trajectory ``{"r", "v"}`` (SI, shape (n, 3)).
        lin : dict
            Drag and lift linearisation and pointing data (SI), from
            :func:`rlvstab.guidance.convex.scvx.linearise`.

        Returns
        -------
        dict
            ``status`` (cvxpy status string) and, when solved, the SI arrays ``t, r, v, m,
            u, sigma, nu`` and the solver time.
        """
        spec, n, L, V, A = self.spec, self.n, self.L, self.V, self.A
        T = L / V
        dt_s = t_flight_s / (n - 1)
        t = np.linspace(0.0, t_flight_s, n)
        al = spec.alpha_spm
        t_hi = spec.thrust_plan_fraction * spec.thrust_max_n
        m_low = np.maximum(m0_kg - al * t_hi * t, spec.dry_mass_kg)
        m_high = np.maximum(m0_kg - al * spec.thrust_min_n * t, spec.dry_mass_kg)
        zref = np.log(ref["m"])
        p = self.p
        p["r0"].value = np.asarray(r0_m, float) / L
        p["v0"].value = np.asarray(v0_mps, float) / V
        p["zinit"].value = math.log(m0_kg)
        p["dt"].value = dt_s / T
        p["g_dt"].value = np.asarray(g_mps2, float) / A * (dt_s / T)
        p["alpha_dt"].value = al * A * dt_s
        p["zref"].value = zref
        p["zmin"].value = np.log(m_low)
        p["zmax"].value = np.log(m_high)
        p["mu1"].value = spec.thrust_min_n * np.exp(-zref) / A
        p["mu2"].value = spec.thrust_plan_fraction * spec.thrust_max_n * np.exp(-zref) / A
        h = dt_s / T
        p["dcst_dt"].value = lin["d_const"] / A * h
        p["dz_dt"].value = lin["d_z"] / A * h
        p["dh_dt"].value = lin["d_h"] * L / A * h
        for k in range(n):
            self.dv_dt[k].value = lin["d_v"][k] * V / A * h
            self.lu_dt[k].value = lin["l_u"][k] * h if "l_u" in lin else np.zeros((3, 3))
        p["axis"].value = lin["axis"]
        p["cos_k"].value = lin["cos_k"]
        p["rbar"].value = ref["r"] / L
        p["vbar"].value = ref["v"] / V
        p["q_lin_v"].value = lin["q_v"] * V
        p["q_lin_h"].value = lin["q_h"] * L
        p["q_rhs"].value = lin["q_rhs"]
        # trust region on the thrust acceleration: where the aerodynamics depend on the
        # thrust direction (lift) their linearisation holds near the reference only
        wu = float(lin.get("trust_u", 0.0))
        p["wu"].value = wu
        p["wu_ubar"].value = wu * ref["u"] / A if wu > 0.0 else np.zeros((n, 3))
        try:
            with warnings.catch_warnings():  # an inaccurate solve is reported by status
                warnings.simplefilter("ignore", UserWarning)
                self.problem.solve(solver=cp.CLARABEL, warm_start=True)
        except cp.error.SolverError as exc:
            return {"status": f"solver error: {exc}"}
        status = self.problem.status
        out = {"status": status, "solve_time_s": self.problem.solver_stats.solve_time}
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return out
        out.update(t=t, r=self.r.value * L, v=self.v.value * V, m=np.exp(self.z.value),
                   u=self.u.value * A, sigma=self.s.value * A, nu=self.nu.value * V,
                   z=self.z.value)
        return out
