"""Convex powered-descent planner (lossless convexification + successive convexification).

Checks: an independent fine-grid direct transcription (scipy SLSQP) of a drag-free
vertical landing gives the same propellant; every plan satisfies its own constraints;
the relaxation is lossless (|u| = sigma wherever the engine burns); the planner is
deterministic; an impossible start is reported, not raised; bad data names its key.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from rlvstab.errors import ConfigError
from rlvstab.guidance.convex import (DescentSOCP, DescentSpec, dynamics_defect, plan_descent,
                                     plan_free_time)

G = np.array([0.0, 0.0, -9.80665])
ISP, TMIN, TMAX, MDRY = 282.0, 10.0e3, 800.0e3, 2750.0


def _no_air(_h):
    return 0.0, 340.0


def _exp_air(h):
    return 1.225 * math.exp(-max(h, 0.0) / 7200.0), 320.0


def _spec(**kw):
    base = dict(isp_s=ISP, thrust_min_n=TMIN, thrust_max_n=TMAX, dry_mass_kg=MDRY,
                s_ref_m2=7.07)
    base.update(kw)
    return DescentSpec(**base)


def _slsqp_vertical(h0, v0, m0, tf, n=60):
    """Fuel-optimal vertical landing by direct transcription: piecewise-constant thrust on
    ``n`` intervals, each arc integrated exactly (rocket equation), SLSQP.  Independent
    of the SOCP's transcription (log-mass, trapezoidal nodes, conic solver)."""
    al, g = 1.0 / (ISP * 9.80665), 9.80665
    dt = tf / n

    def fly(T):
        h, v, m = h0, v0, m0
        for k in range(n):
            c = al * T[k] / m
            w = 1.0 - c * dt
            h += v * dt - 0.5 * g * dt * dt + ((w * math.log(w)) + c * dt) / (al * c)
            v += -g * dt - math.log(w) / al
            m -= al * T[k] * dt
        return h, v, m

    scale = 1e5
    x0 = np.full(n, m0 * 9.80665 * 1.2 / scale)
    res = minimize(lambda x: float(np.sum(x)) * scale * dt * al, x0, method="SLSQP",
                   jac=lambda x: np.full(n, scale * dt * al),
                   bounds=[(TMIN / scale, TMAX / scale)] * n,
                   constraints=[{"type": "eq", "fun": lambda x: np.array(fly(x * scale)[:2])
                                 / np.array([10.0, 1.0])}],
                   options={"maxiter": 300, "ftol": 1e-10})
    assert res.success, res.message
    return m0 - fly(res.x * scale)[2]


def test_drag_free_vertical_landing_matches_direct_transcription():
    h0, v0, m0, tf = 1500.0, -120.0, 11700.0, 18.0
    spec = _spec(s_ref_m2=0.0, pointing_speed_mps=1e6, glide_slope_rad=0.0,
                 tilt_max_rad=math.radians(5.0), thrust_plan_fraction=1.0,
                 approach_time_s=math.inf)
    socp = DescentSOCP(spec, n_nodes=60)
    plan = plan_descent(socp, [0.0, 0.0, h0], [0.0, 0.0, v0], m0, tf, G, _no_air,
                        lambda M: 0.0)
    assert plan.converged
    ref_kg = _slsqp_vertical(h0, v0, m0, tf)
    assert plan.propellant_kg == pytest.approx(ref_kg, rel=2e-3)
    assert np.allclose(plan.r_m[:, :2], 0.0, atol=1e-3)


@pytest.fixture(scope="module")
def descent():
    """A base-first descent from a re-ignition-like state, with every constraint on."""
    spec = _spec(q_max_pa=41.5e3, thrust_plan_fraction=1.0)
    socp = DescentSOCP(spec, n_nodes=40)
    r0, v0, m0, tf = [-6000.0, 0.0, 25000.0], [350.0, 0.0, -1370.0], 11700.0, 100.0
    plan = plan_descent(socp, r0, v0, m0, tf, G, _exp_air, lambda M: 1.2)
    return spec, plan, (r0, v0, m0, tf)


def test_plan_satisfies_its_constraints(descent):
    spec, plan, (r0, v0, m0, tf) = descent
    assert plan.converged, plan.status
    u_n = np.linalg.norm(plan.u_mps2, axis=1)
    thrust = plan.m_kg * plan.sigma_mps2
    assert np.all(u_n <= plan.sigma_mps2 * (1 + 1e-6) + 1e-6)
    assert np.all(thrust >= spec.thrust_min_n * (1 - 1e-3))
    assert np.all(thrust <= spec.thrust_max_n * (1 + 1e-3))
    speed = np.linalg.norm(plan.v_mps, axis=1)
    fast = speed > spec.pointing_speed_mps
    cos_off = np.einsum("ki,ki->k", plan.u_mps2[fast], -plan.v_mps[fast]) / (
        u_n[fast] * speed[fast])
    # the cone is imposed about the last reference's -v; at convergence that is the plan's
    assert np.degrees(np.arccos(np.clip(cos_off, -1, 1))).max() <= 20.0 + 0.5
    assert np.all(plan.r_m[:, 2] >= math.tan(spec.glide_slope_rad)
                  * np.linalg.norm(plan.r_m[:, :2], axis=1) - 1e-3)
    assert np.allclose(plan.r_m[-1], 0.0, atol=1e-6)
    assert np.allclose(plan.v_mps[-1], 0.0, atol=1e-6)
    tilt = np.degrees(np.arccos(plan.u_mps2[-3:, 2] / u_n[-3:]))
    assert tilt.max() <= math.degrees(spec.tilt_max_rad) + 1e-3
    assert plan.m_kg[-1] >= spec.dry_mass_kg
    q = 0.5 * np.array([_exp_air(h)[0] for h in plan.r_m[:, 2]]) * speed ** 2
    assert q.max() <= 41.5e3 * 1.01   # linearised ceiling, exact at convergence
    assert dynamics_defect(plan.r_m, plan.v_mps, plan.u_mps2, plan.m_kg, tf, G, spec,
                           _exp_air, lambda M: 1.2) < 0.05


def test_plan_obeys_its_rate_bounds():
    """Between nodes the thrust direction turns at most ``turn_rate_max_radps h`` (imposed
    about the last reference's directions: at convergence the plan's) and the thrust
    changes at most ``thrust_rate_max_nps h``; with the thrust-rate bound active (here) the
    relaxation stays lossless to 1 % of the largest thrust."""
    spec = _spec(q_max_pa=41.5e3, thrust_plan_fraction=1.0, thrust_rate_max_nps=60e3,
                 turn_rate_max_radps=math.radians(2.5))
    plan = plan_descent(DescentSOCP(spec, n_nodes=40), [-6000.0, 0.0, 25000.0],
                        [350.0, 0.0, -1370.0], 11700.0, 100.0, G, _exp_air, lambda M: 1.2)
    assert plan.converged, plan.status
    h = np.diff(plan.t_s)
    u_n = np.linalg.norm(plan.u_mps2, axis=1)
    e = plan.u_mps2 / u_n[:, None]
    turn = np.arccos(np.clip(np.einsum("ki,ki->k", e[1:], e[:-1]), -1.0, 1.0))
    assert np.all(turn <= spec.turn_rate_max_radps * h + math.radians(0.2))
    rate = np.abs(np.diff(plan.m_kg * plan.sigma_mps2)) / (spec.thrust_rate_max_nps * h)
    assert rate.max() <= 1.0 + 1e-3
    assert rate.max() >= 0.99                 # the bound is active in this descent
    assert np.max(plan.sigma_mps2 - u_n) <= 1e-2 * np.max(plan.sigma_mps2)


def test_relaxation_is_lossless(descent):
    """|u| = sigma at the optimum (Açıkmeşe & Ploen 2007): the slack is never loose."""
    _, plan, _ = descent
    u_n = np.linalg.norm(plan.u_mps2, axis=1)
    assert np.max(plan.sigma_mps2 - u_n) <= 1e-3 * np.max(plan.sigma_mps2)


def test_mass_follows_the_rocket_equation(descent):
    """dm/dt = -T / (Isp g0) (Eq. 26), trapezoidal at the nodes."""
    spec, plan, (_, _, m0, tf) = descent
    dt = tf / (len(plan.m_kg) - 1)
    thrust = plan.m_kg * plan.sigma_mps2
    burnt = np.sum(0.5 * dt * (thrust[:-1] + thrust[1:])) * spec.alpha_spm
    assert plan.propellant_kg == pytest.approx(burnt, rel=0.02)


def test_planning_is_deterministic():
    spec = _spec()
    args = ([-4000.0, 500.0, 20000.0], [300.0, -20.0, -1100.0], 11000.0, 90.0, G, _exp_air,
            lambda M: 1.2)
    a = plan_descent(DescentSOCP(spec, n_nodes=30), *args)
    b = plan_descent(DescentSOCP(spec, n_nodes=30), *args)
    assert a.iterations == b.iterations
    assert np.array_equal(a.u_mps2, b.u_mps2) and np.array_equal(a.r_m, b.r_m)


def test_a_time_of_flight_too_short_to_land_stalls_and_a_feasible_one_is_untouched(descent):
    """At 60 s from this re-ignition-like state the defect stays at hundreds of m/s (the
    drag the plan needs is not the drag it flies): without the stall test the 40
    iterations end unconverged, with it the plan gives up after 5.  At the feasible 100 s
    the defect falls below the threshold within them: the same plan as without the test."""
    spec, plan, (r0, v0, m0, tf) = descent
    socp = DescentSOCP(spec, n_nodes=40)
    args = (socp, r0, v0, m0, 60.0, G, _exp_air, lambda M: 1.2)
    assert not plan_descent(*args).converged
    short = plan_descent(*args, stall=(5, 50.0))
    assert not short.converged and short.iterations == 5
    assert short.status.startswith("stalled") and short.max_virtual_mps > 50.0
    same = plan_descent(socp, r0, v0, m0, tf, G, _exp_air, lambda M: 1.2, stall=(5, 50.0))
    assert same.iterations == plan.iterations and np.array_equal(same.u_mps2, plan.u_mps2)


def test_impossible_start_is_reported_not_raised():
    """50 m above the pad at 400 m/s: no time of flight lands it."""
    socp = DescentSOCP(_spec(), n_nodes=20)
    plan, tried = plan_free_time(socp, [0.0, 0.0, 50.0], [0.0, 0.0, -400.0], 11000.0, G,
                                 _exp_air, lambda M: 1.2, t_bounds_s=(2.0, 20.0), n_scan=4,
                                 max_iter=10)
    assert plan is None
    assert tried and all(not math.isfinite(f) for _, f in tried)


@pytest.mark.parametrize("key, value", [("pointing_half_angle_rad", 0.0),
                                        ("pointing_half_angle_rad", math.pi / 2),
                                        ("thrust_max_n", TMIN), ("isp_s", -1.0),
                                        ("touchdown_speed_mps", -1.0)])
def test_bad_spec_names_the_key(key, value):
    with pytest.raises(ConfigError) as err:
        _spec(**{key: value})
    assert key in str(err.value)


# ---- lift: the aerodynamic normal force with the body axis along the thrust ------------
def _table(alpha, mach):
    """A first-stage-like table near alpha = pi: C_L < 0 (-0.56 at 160 deg, -0.19 at 170),
    C_L / sin(alpha) not constant, C_D rising off the axis."""
    s = math.sin(alpha)
    return 1.2 + 0.5 * s * s, -(0.6 * s + 3.0 * s * s), 0.0


def _loop_aero(r, v, u, m, s_ref):
    """The mission loop's aerodynamic acceleration (dynamics.translational, Eqs. 10-15)
    with x_b = u / |u|: independent of the planner's model and its linearisation."""
    from types import SimpleNamespace

    from rlvstab.dynamics.translational import aero_acceleration
    radius = 6.0e6
    env = SimpleNamespace(a_m=radius, b_m=radius, h_aero_max_m=1e6, s_ref=s_ref,
                          density_sound=_exp_air)
    out = np.zeros_like(v)
    for k in range(len(m)):
        xb = u[k] / np.linalg.norm(u[k])
        out[k] = aero_acceleration(radius + r[k, 2], r[k, 0], r[k, 1], *v[k], *xb, 0.0, 0.0,
                                   0.0, m[k], _table, env)
    return out


def test_planner_aero_model_is_the_loops_and_lift_opposes_lateral_thrust():
    from rlvstab.guidance.convex.aero import aero_acceleration_nodes
    v = np.array([[300.0, 0.0, -800.0]])
    w = v[0] / np.linalg.norm(v[0])
    side = np.cross(w, [0.0, 1.0, 0.0])
    u = (-w * math.cos(math.radians(15.0)) + side * math.sin(math.radians(15.0)))[None] * 20.0
    r, m = np.array([[0.0, 0.0, 8000.0]]), np.array([11000.0])
    mine = aero_acceleration_nodes(r, v, u, m, 7.07, _exp_air, _table, np.zeros(3))
    assert np.allclose(mine, _loop_aero(r, v, u, m, 7.07), rtol=1e-9, atol=1e-12)
    lateral = mine[0] - np.dot(mine[0], w) * w
    assert np.dot(lateral, side) < 0.0          # base first, C_L < 0: against the thrust
    assert np.dot(mine[0], w) < 0.0             # drag along -v_air


@pytest.fixture(scope="module")
def lift_descent():
    # an engine floor like the first stage's (87 kN): with 10 kN the lift is up to ~1000
    # times the thrust's lateral component and the iterate settles at a 0.1 m/s defect
    spec = _spec(thrust_plan_fraction=1.0, thrust_min_n=80.0e3)
    socp = DescentSOCP(spec, n_nodes=40)
    r0, v0, m0, tf = [-6000.0, 0.0, 25000.0], [350.0, 0.0, -1370.0], 11700.0, 100.0
    plan = plan_descent(socp, r0, v0, m0, tf, G, _exp_air, lambda M: 1.2,
                        coefficients=_table)
    return spec, socp, plan, (r0, v0, m0, tf)


def test_plan_with_lift_obeys_the_nonlinear_lift_at_convergence(lift_descent):
    spec, _, plan, (*_, tf) = lift_descent
    assert plan.converged, plan.status
    acc = plan.u_mps2 + G + _loop_aero(plan.r_m, plan.v_mps, plan.u_mps2, plan.m_kg,
                                       spec.s_ref_m2)
    dt = tf / (len(plan.m_kg) - 1)
    res = plan.v_mps[1:] - plan.v_mps[:-1] - 0.5 * dt * (acc[:-1] + acc[1:])
    assert np.abs(res).max() < 0.05
    # the drag-only model would not obey it: the lift is not negligible in this plan
    assert dynamics_defect(plan.r_m, plan.v_mps, plan.u_mps2, plan.m_kg, tf, G, spec,
                           _exp_air, lambda M: _table(math.pi, M)[0]) > 0.5


def test_without_lift_the_plan_is_the_drag_only_plan(descent):
    """C_L = 0 and C_D(alpha) = C_D(pi): the lift path is the drag-only plan (no trust
    region on u where the aerodynamics do not depend on the thrust direction, and the
    aerodynamics at the reference are the drag's);
    ``coefficients=None`` is the drag-only planner itself (the tests above)."""
    spec, plan, (r0, v0, m0, tf) = descent
    socp = DescentSOCP(spec, n_nodes=40)
    flat = plan_descent(socp, r0, v0, m0, tf, G, _exp_air, lambda M: 1.2,
                        coefficients=lambda a, M: (1.2, 0.0))
    assert flat.converged
    # the drag-only plan that starts the lift's iteration, then one more subproblem about it
    assert flat.iterations == plan.iterations + 1
    # ... which moves it by less than the convergence test's propellant tolerance
    assert abs(flat.propellant_kg - plan.propellant_kg) < 1e-3 * m0
    assert flat.max_virtual_mps < 0.05


def _corridor_bound(spec, z):
    """The terminal corridor's bound on ``|r_xy|`` below its height (above: none)."""
    return np.where(z < spec.corridor_height_m, spec.corridor_radius_m
                    + z * math.tan(spec.corridor_half_angle_rad), np.inf)


def test_plan_obeys_its_terminal_corridor():
    """From 2 km up and 800 m off the plan without the corridor traverses late (over 100 m
    outside it below 200 m); with ``corridor_height_m = 200`` it stays within ``1 m + z
    tan 10 deg`` below 200 m to solver tolerance, and with ``corridor_speed_mps = 3`` its
    horizontal speed there is within 3 m/s (checked at the nodes 10 m or more below 200 m:
    the bounds apply at the nodes whose reference is below it, at convergence the plan's
    up to a node near 200 m)."""
    start = ([-800.0, 0.0, 2000.0], [60.0, 0.0, -100.0], 6000.0, 70.0, G, _exp_air,
             lambda M: 1.2)
    base = dict(approach_speed_mps=2.0, touchdown_speed_mps=1.0, thrust_min_n=40e3)
    corridor = dict(corridor_height_m=200.0, corridor_radius_m=1.0,
                    corridor_half_angle_rad=math.radians(10.0))
    free = plan_descent(DescentSOCP(_spec(**base), n_nodes=40), *start)
    spec = _spec(**base, **corridor)
    assert free.converged
    rxy = np.linalg.norm(free.r_m[:, :2], axis=1)
    assert np.max(rxy - _corridor_bound(spec, free.r_m[:, 2])) > 100.0   # below 200 m
    for extra in ({}, {"corridor_speed_mps": 3.0}):
        spec = _spec(**base, **corridor, **extra)
        plan = plan_descent(DescentSOCP(spec, n_nodes=40), *start)
        assert plan.converged, plan.status
        z = plan.r_m[1:, 2]
        rxy = np.linalg.norm(plan.r_m[1:, :2], axis=1)
        low = z < spec.corridor_height_m - 10.0
        assert np.all(rxy[low] <= _corridor_bound(spec, z[low]) + 1e-3)
        assert np.any(z < spec.corridor_height_m - 100.0)
        if extra:
            vxy = np.linalg.norm(plan.v_mps[1:, :2], axis=1)[z < 190.0]
            assert vxy.max() <= 3.0 + 1e-3
        assert dynamics_defect(plan.r_m, plan.v_mps, plan.u_mps2, plan.m_kg, 70.0, G, spec,
                               _exp_air, lambda M: 1.2) < 0.5


@pytest.mark.parametrize("key, value", [("corridor_height_m", -1.0),
                                        ("corridor_radius_m", -0.5),
                                        ("corridor_half_angle_rad", math.pi / 2),
                                        ("corridor_speed_mps", -1.0)])
def test_bad_corridor_names_the_key(key, value):
    with pytest.raises(ConfigError) as err:
        _spec(**{key: value})
    assert key in str(err.value)
