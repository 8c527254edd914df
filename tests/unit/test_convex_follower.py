"""Convex guidance in a closed loop (point mass, pad frame) and the pointing cone.

The follower re-plans towards a free touchdown time and tracks the plan; the truth drag
differs from the planner's by +-10 %.  A point-mass flight with the commanded thrust
along the commanded direction (perfect attitude) must land softly on the pad with the
thrust within the cone about -v while the dynamic pressure is above 2 kPa, and the command
must be flyable: its direction turns at most ``turn_rate_max_radps`` and its thrust changes
at most ``thrust_rate_max_nps`` (every re-plan starting at the command in force).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.guidance.cone import angle_off_axis, project_into_cone
from rlvstab.guidance.convex import DescentSOCP, DescentSpec, plan_descent
from rlvstab.guidance.convex.follower import ConvexDescentGuidance

G = np.array([0.0, 0.0, -9.80665])
S_REF, CD = 7.07, 1.3


def _air(h):
    return 1.225 * math.exp(-max(h, 0.0) / 7200.0), 320.0


def _spec():
    return DescentSpec(isp_s=282.0, thrust_min_n=10e3, thrust_max_n=800e3, dry_mass_kg=2750.0,
                       s_ref_m2=S_REF)


def _fly(guidance, r, v, m, drag_factor, dt=0.1, steps=None):
    """RK4 point mass; returns touchdown state, worst cone angle at Q > 2 kPa, max step.

    ``steps`` (a list) receives ``(turn_rad, |thrust change|_n)`` between commands."""
    al = guidance.socp.spec.alpha_spm
    t, worst, prev, max_step, d_prev = 0.0, 0.0, None, 0.0, None
    while t < guidance.t_final_s + 20.0:
        a, thrust = guidance.command(t, r, v, m, G)
        d = a / np.linalg.norm(a)
        sp = float(np.linalg.norm(v))
        if 0.5 * _air(r[2])[0] * sp * sp > 2e3:
            worst = max(worst, math.degrees(angle_off_axis(d, -v)))
        if prev is not None:
            max_step = max(max_step, abs(thrust - prev))
            if steps is not None:
                steps.append((angle_off_axis(d, d_prev), abs(thrust - prev)))
        prev, d_prev = thrust, d

        def f(r_, v_, m_):
            rho = _air(r_[2])[0]
            s_ = float(np.linalg.norm(v_))
            return v_, thrust * d / m_ + G - 0.5 * rho * S_REF * CD * drag_factor * s_ * v_ / m_, \
                -al * thrust
        k1 = f(r, v, m)
        k2 = f(r + dt / 2 * k1[0], v + dt / 2 * k1[1], m + dt / 2 * k1[2])
        k3 = f(r + dt / 2 * k2[0], v + dt / 2 * k2[1], m + dt / 2 * k2[2])
        k4 = f(r + dt * k3[0], v + dt * k3[1], m + dt * k3[2])
        r1 = r + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v1 = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        m1 = m + dt / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        if r1[2] <= 0.0:
            w = r[2] / (r[2] - r1[2])
            return r + w * (r1 - r), v + w * (v1 - v), m1, worst, max_step
        r, v, m, t = r1, v1, m1, t + dt
    raise AssertionError("no touchdown")


@pytest.fixture(scope="module")
def first_plan():
    socp = DescentSOCP(_spec(), n_nodes=30)
    r0, v0, m0 = np.array([-3000.0, 200.0, 9000.0]), np.array([250.0, -10.0, -420.0]), 10500.0
    plan = plan_descent(socp, r0, v0, m0, 54.0, G, _air, lambda M: CD)
    assert plan.converged
    return socp, plan, (r0, v0, m0)


def _check_plan(plan, spec):
    """The plan obeys its constraints to solver tolerance: thrust bounds (what the plan
    may use: ``thrust_plan_fraction`` of the maximum), |u| <= sigma, the cone about -v
    above the pointing speed, the glide slope, the tilt at the end, the terminal state."""
    thrust = plan.m_kg * plan.sigma_mps2
    assert np.all(np.linalg.norm(plan.u_mps2, axis=1) <= plan.sigma_mps2 * (1 + 1e-5) + 1e-6)
    assert np.all(thrust >= spec.thrust_min_n * (1 - 2e-3))
    assert np.all(thrust <= spec.thrust_plan_fraction * spec.thrust_max_n * (1 + 2e-3))
    sp = np.linalg.norm(plan.v_mps, axis=1)
    on = sp > spec.pointing_speed_mps
    on[len(on) - spec.terminal_tilt_nodes:] = False
    off = [angle_off_axis(u, -v) for u, v in zip(plan.u_mps2[on], plan.v_mps[on])]
    # the cone is about the reference's -v: at convergence within a fraction of a degree
    assert max(off, default=0.0) <= spec.pointing_half_angle_rad + math.radians(1.0)
    assert np.all(plan.r_m[:, 2] >= math.tan(spec.glide_slope_rad)
                  * np.hypot(plan.r_m[:, 0], plan.r_m[:, 1]) - 1e-3)
    tail = plan.u_mps2[-spec.terminal_tilt_nodes:]
    assert np.all(tail[:, 2] >= math.cos(spec.tilt_max_rad) * np.linalg.norm(tail, axis=1)
                  - 1e-6)
    assert np.allclose(plan.r_m[-1], 0.0, atol=1e-3)
    assert np.allclose(plan.v_mps[-1], [0.0, 0.0, -spec.touchdown_speed_mps], atol=1e-4)


@pytest.mark.parametrize("drag_factor", [0.9, 1.0, 1.1])
def test_lands_base_first_with_drag_error(first_plan, drag_factor):
    socp, plan, (r0, v0, m0) = first_plan
    gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD)
    plans = []
    replan = gd._replan

    starts = []

    def recording(*args):
        before = gd.command_in_force
        replan(*args)
        if gd.active.plan is not (plans[-1] if plans else plan):
            plans.append(gd.active.plan)
            starts.append((before, gd.active.plan))

    gd._replan = recording
    steps = []
    r, v, m, worst, max_step = _fly(gd, r0.copy(), v0.copy(), m0, drag_factor, steps=steps)
    assert len(plans) == gd.replans > 0
    for p in [plan] + plans:
        _check_plan(p, socp.spec)
    assert abs(v[2]) <= 2.0 and np.hypot(v[0], v[1]) <= 1.0 and np.hypot(r[0], r[1]) <= 1.0
    assert m > socp.spec.dry_mass_kg
    assert worst <= math.degrees(socp.spec.pointing_half_angle_rad) + 1e-6
    assert gd.replans > 0
    # flyable commands: between guidance steps (0.1 s) the direction turns at most
    # turn_rate_max_radps dt and the thrust changes at most thrust_rate_max_nps dt
    spec = socp.spec
    turn, dthrust = np.array(steps).T
    assert turn.max() <= spec.turn_rate_max_radps * 0.1 * (1 + 1e-9)
    assert dthrust.max() <= spec.thrust_rate_max_nps * 0.1 * (1 + 1e-9)
    assert max_step == dthrust.max()
    # a re-plan starts at the command in force (within the bounds over start_hold_s): no
    # step at a re-plan
    hold = gd.settings.start_hold_s
    for (e_c, thrust_c), p in starts:
        assert angle_off_axis(p.u_mps2[0], e_c) <= spec.turn_rate_max_radps * hold + 1e-6
        thrust_c = min(thrust_c, spec.thrust_plan_fraction * spec.thrust_max_n)
        assert abs(p.m_kg[0] * p.sigma_mps2[0] - thrust_c) \
            <= spec.thrust_rate_max_nps * hold * (1 + 1e-6)


def test_replanning_is_deterministic(first_plan):
    """The same plan, state and time give a bit-identical re-plan."""
    socp, plan, (r0, v0, m0) = first_plan
    r, v = r0 + np.array([30.0, -5.0, -1500.0]), v0 + np.array([-4.0, 1.0, 50.0])
    out = []
    for _ in range(2):
        gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD)
        gd.command(gd.settings.replan_period_s, r, v, m0 - 300.0, G)
        assert gd.replans == 1
        out.append(gd.active.plan)
    a, b = out
    for name in ("t_s", "r_m", "v_mps", "u_mps2", "m_kg", "sigma_mps2"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_a_failed_solve_keeps_the_last_plan_and_is_counted(first_plan, monkeypatch):
    socp, plan, (r0, v0, m0) = first_plan
    gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD)
    monkeypatch.setattr(socp, "solve", lambda **kw: {"status": "solver error: forced"})
    t = gd.settings.replan_period_s
    a, thrust = gd.command(t, r0 + 1000.0 * np.array([0.0, 0.0, -1.0]), v0, m0, G)
    assert gd.failed_replans == 1 and gd.replans == 0
    assert gd.active.plan is plan and gd.t_final_s == plan.t_s[-1]
    # every time to go was tried, then the first few again with more iterations
    st = gd.settings
    assert len(gd.log) == len(st.t_go_factors) + st.retry_factors
    assert np.all(np.isfinite(a)) and socp.spec.thrust_min_n <= thrust
    # the next re-plan is due a period later, not at the next step
    assert gd.t_next_plan_s > t


def test_cone_projection_is_the_closest_point_on_the_cone():
    rng = np.random.default_rng(3)
    kappa = math.radians(20.0)
    axis = np.array([0.3, -0.2, 1.0])
    for _ in range(50):
        a = rng.normal(size=3) * 5.0
        p = project_into_cone(a, axis, kappa)
        assert angle_off_axis(p, axis) <= kappa + 1e-9 or np.linalg.norm(p) == 0.0
        if angle_off_axis(a, axis) <= kappa:
            assert np.allclose(p, a)
            continue
        # brute force over the cone surface (and the apex)
        e = axis / np.linalg.norm(axis)
        b1 = np.cross(e, [1.0, 0.0, 0.0])
        b1 /= np.linalg.norm(b1)
        b2 = np.cross(e, b1)
        best = np.linalg.norm(a)
        for phi in np.linspace(0.0, 2 * math.pi, 721):
            d = math.cos(kappa) * e + math.sin(kappa) * (math.cos(phi) * b1 + math.sin(phi) * b2)
            best = min(best, np.linalg.norm(a - max(a @ d, 0.0) * d))
        assert np.linalg.norm(a - p) <= best + 1e-6


def test_cone_projection_of_the_opposite_direction_is_the_apex():
    assert np.allclose(project_into_cone([0.0, 0.0, -2.0], [0.0, 0.0, 1.0], 0.3), 0.0)


@pytest.mark.slow
def test_pad_offset_scan_picks_a_pad_every_drag_factor_reaches():
    """Base-first thrust only shortens the range: a pad far beyond the unpowered fall is
    unreachable, one moved towards the stage is reached for drag x0.9 and x1.1."""
    from rlvstab.guidance.convex.footprint import choose_pad_offset, scan_pad_offsets
    socp = DescentSOCP(_spec(), n_nodes=20)
    res = scan_pad_offsets(socp, [-9000.0, 0.0, 12000.0], [500.0, 0.0, -500.0], 10500.0, G,
                           _air, lambda M: CD, offsets_m=[-3000.0, 3000.0],
                           direction=(-1.0, 0.0, 0.0), drag_factors=(0.9, 1.1),
                           t_bounds_s=(30.0, 110.0), n_scan=4, n_refine=3)
    assert not res[0].reachable and res[1].reachable
    best = choose_pad_offset(res, nominal_factor=0.9)
    assert best is res[1]


def test_the_inversion_is_bounded_and_continuous_through_a_singular_response():
    """The follower's damped least squares: a lateral gain ``1 + K`` passing through zero
    (the lift cancelling the thrust's lateral response) gives a correction of at most
    ``|rhs| / (2 damping)``, continuous in ``K`` (the plain inverse diverges)."""
    from rlvstab.guidance.convex.follower import damped_solve
    lam, rhs = 0.25, np.array([0.0, 1.0, 0.0])
    xs = []
    for k in np.linspace(-1.5, -0.5, 201):          # 1 + K from -0.5 through 0 to 0.5
        gain = np.diag([1.0, 1.0 + k, 1.0 + k])
        x = damped_solve(gain, rhs, lam)
        assert np.linalg.norm(x) <= 1.0 / (2.0 * lam) + 1e-12
        s = 1.0 + k
        assert x[1] == pytest.approx(s / (s * s + lam * lam))
        xs.append(x[1])
    assert np.max(np.abs(np.diff(xs))) < 0.1         # no jump across the singular point


def test_rotate_towards_turns_along_the_great_circle_by_at_most_the_step():
    from rlvstab.guidance.convex.follower import rotate_towards
    a = np.array([1.0, 0.0, 0.0])
    b = np.array([0.0, 1.0, 0.0])
    e, turned = rotate_towards(a, b, math.radians(10.0))
    assert turned == pytest.approx(math.radians(10.0))
    assert np.allclose(e, [math.cos(math.radians(10.0)), math.sin(math.radians(10.0)), 0.0])
    e, turned = rotate_towards(a, b, math.pi)        # within reach: the target itself
    assert np.allclose(e, b) and turned == pytest.approx(0.5 * math.pi)
    e, turned = rotate_towards(a, -a, 0.1)           # reversed: any normal, still 0.1 rad
    assert np.linalg.norm(e) == pytest.approx(1.0) and e @ a == pytest.approx(math.cos(0.1))


def test_air_relative_command_keeps_the_angle_to_the_flow():
    """The planned thrust turned with the flow keeps its angle to the air velocity and its
    magnitude, and is the plan's own when the flow is the plan's."""
    from rlvstab.guidance.convex.follower import air_relative_command
    rng = np.random.default_rng(3)
    for _ in range(20):
        u, vp, va = rng.normal(size=(3, 3)) * [[5.0], [200.0], [200.0]]
        out = air_relative_command(u, vp, va, 30.0)
        assert np.isclose(np.linalg.norm(out), np.linalg.norm(u))
        cos_plan = u @ vp / np.linalg.norm(u) / np.linalg.norm(vp)
        cos_out = out @ va / np.linalg.norm(out) / np.linalg.norm(va)
        assert np.isclose(cos_plan, cos_out)
        assert np.allclose(air_relative_command(u, vp, 2.0 * vp, 30.0), u)
    # below the speed threshold the plan's direction is kept
    assert np.array_equal(air_relative_command(u, [10.0, 0, 0], [0, 10.0, 0], 30.0), u)


def test_cap_tilt_keeps_the_vertical_thrust():
    from rlvstab.guidance.convex.follower import cap_tilt
    e = np.array([3.0, 4.0, 10.0]) / np.linalg.norm([3.0, 4.0, 10.0])   # 26.6 deg tilt
    e_new, thrust = cap_tilt(e, 100.0e3, np.radians(15.0))
    assert np.isclose(np.linalg.norm(e_new), 1.0)
    assert np.isclose(np.degrees(np.arccos(e_new[2])), 15.0)
    assert np.isclose(thrust * e_new[2], 100.0e3 * e[2])         # vertical thrust kept
    assert np.isclose(e_new[0] / e_new[1], e[0] / e[1])          # same horizontal direction
    same, t_same = cap_tilt(e, 100.0e3, np.radians(40.0))       # inside the cap: unchanged
    assert np.array_equal(same, e) and t_same == 100.0e3



def _late_offset_flight(socp, plan, settings, offset_m=12.0, dv_mps=3.0, directions=None):
    """Follow the plan to about 90 m above the pad, then move the stage ``offset_m``
    sideways with ``dv_mps`` away from the pad (a gust's work) and fly on to touchdown
    (point mass, perfect attitude, planner drag); ``(height_m, command tilt_rad)`` of
    every command from there and the touchdown ``(r, v)`` (``directions``, a list,
    receives each command's unit direction)."""
    gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD, settings=settings)
    k = int(np.flatnonzero(plan.r_m[:, 2] < 90.0)[0])
    for j in range(k + 1):          # the command in force along the plan up to there
        gd.command(float(plan.t_s[j]), plan.r_m[j], plan.v_mps[j], plan.m_kg[j], G)
    t, r, v, m = float(plan.t_s[k]), plan.r_m[k].copy(), plan.v_mps[k].copy(), plan.m_kg[k]
    r[0] += offset_m
    v[0] += dv_mps
    seen, dt, al = [], 0.02, socp.spec.alpha_spm
    while r[2] > 0.0:
        a, thrust = gd.command(t, r, v, m, G)
        seen.append((float(r[2]), math.acos(a[2] / np.linalg.norm(a))))
        if directions is not None:
            directions.append(a / np.linalg.norm(a))
        rho, sp = _air(r[2])[0], float(np.linalg.norm(v))
        acc = a + G - 0.5 * rho * S_REF * CD * sp * v / m
        r, v, m, t = r + dt * v + 0.5 * dt * dt * acc, v + dt * acc, m - dt * al * thrust, \
            t + dt
        assert t < plan.t_s[-1] + 30.0, "no touchdown"
    return np.array(seen).T, r, v


def _flare_cap(st, h):
    return np.where(h < st.flare_height_m, st.flare_tilt_rad + (st.terminal_tilt_rad
                    - st.flare_tilt_rad) * np.maximum(h, 0.0) / st.flare_height_m,
                    st.terminal_tilt_rad)


def test_the_flare_closes_the_tilt_cap_towards_the_vertical(first_plan):
    """Below ``flare_height_m`` the command's tilt from the pad vertical is within the cap
    closing linearly from ``terminal_tilt_rad`` to ``flare_tilt_rad`` on the deck, or no
    larger than at the command before (the cap acts on the target; the turn-rate bound
    lets the command reach it, and a cap about the vertical is geodesically convex): the
    last command, on the deck, is within about the flare tilt.  A late sideways offset makes the
    follower tilt beyond that bound without the flare (the case exercises the cap)."""
    from rlvstab.guidance.convex.follower import FollowerSettings
    socp, plan, _ = first_plan
    st = FollowerSettings(flare_height_m=50.0, flare_tilt_rad=math.radians(3.0))
    (h0, tilt0), _, _ = _late_offset_flight(socp, plan, FollowerSettings())
    assert np.any(tilt0 > _flare_cap(st, h0) + math.radians(2.0))
    (h, tilt), r, v = _late_offset_flight(socp, plan, st)
    cap = _flare_cap(st, h)
    assert np.all(tilt[1:] <= np.maximum(cap[1:], tilt[:-1]) + 1e-9)
    assert h[-1] < 0.5 and tilt[-1] <= cap[-1] + 1e-9     # on the deck: ~ flare_tilt_rad
    assert h.size > 100 and np.all(tilt <= st.terminal_tilt_rad + 1e-9)


def test_the_flares_turn_rate_bound_closes_below_its_own_height(first_plan):
    """With ``flare_turn_rate_height_m`` below ``flare_height_m`` the command turns at
    most the spec's turn rate down to that height and at most a bound closing linearly
    from it to ``flare_turn_rate_radps`` on the deck, per command interval; the late
    offset makes it turn faster than the bound closing over the whole flare height
    would allow between the two heights (the case exercises the difference), and with
    the key absent the bound closes over the flare height as before."""
    from rlvstab.guidance.convex.follower import FollowerSettings
    socp, plan, _ = first_plan
    full, deck, dt = socp.spec.turn_rate_max_radps, math.radians(3.0), 0.02

    def bound(h, height):
        return np.where(h < height, deck + (full - deck) * np.maximum(h, 0.0) / height, full)

    def turns(**kw):
        dirs = []
        st = FollowerSettings(flare_height_m=50.0, flare_tilt_rad=math.radians(3.0),
                              flare_turn_rate_radps=deck, **kw)
        (h, _), _, _ = _late_offset_flight(socp, plan, st, offset_m=6.0, dv_mps=4.0,
                                           directions=dirs)
        d = np.array(dirs)
        ang = np.arccos(np.clip(np.sum(d[1:] * d[:-1], axis=1), -1.0, 1.0))
        return h[1:], ang / dt

    h, rate = turns(flare_turn_rate_height_m=20.0)
    assert np.all(rate <= bound(h, 20.0) + 1e-6)
    between = (h > 20.0) & (h < 50.0)
    assert np.any(rate[between] > bound(h[between], 50.0) + math.radians(0.5))
    h50, rate50 = turns()
    assert np.all(rate50 <= bound(h50, 50.0) + 1e-6)


def _drag_only(alpha, mach):
    """``(C_D, C_L)`` of a body whose aerodynamic force is a drag along the air flow."""
    return CD, 0.0


def _converged_target(gd, t, r, v, m, wind, sweeps=60):
    """The follower's target at one state iterated to its fixed point (each guidance
    update takes one Gauss-Newton step from the command in force)."""
    for _ in range(sweeps):
        e, thrust = gd._target(t, r, v, m, wind)
        gd._e_cmd, gd._thrust_cmd = e, thrust
    return e, thrust


def _drag(r, v_air, m):
    """The drag-only body's aerodynamic acceleration, m/s^2."""
    return -0.5 * _air(r[2])[0] * S_REF * CD * np.linalg.norm(v_air) * v_air / m


def test_the_wind_feedforward_compensates_the_winds_aerodynamic_force(first_plan):
    """Below ``wind_feedforward_height_m`` the command on the plan's state makes the thrust
    plus the aerodynamic acceleration *in the wind* what the plan's thrust gives in still
    air (the plans assume no wind): the wind's force is taken out, not left to push the
    stage off the plan.  Without it the wind's force passes through to the stage."""
    from rlvstab.guidance.convex.follower import FollowerSettings
    socp, plan, _ = first_plan
    k = int(np.flatnonzero(plan.r_m[:, 2] < 20.0)[0])      # full feed-forward below 25 m
    t, r, v, m = float(plan.t_s[k]), plan.r_m[k], plan.v_mps[k], float(plan.m_kg[k])
    wind = np.array([18.0, -6.0, 0.0])                     # a severe gust at the deck
    still = plan.u_mps2[k] + _drag(r, v, m)                 # what the plan asks of the stage
    total = {}
    for h_ff in (0.0, 50.0):
        st = FollowerSettings(wind_feedforward_height_m=h_ff)
        gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD, settings=st,
                                   coefficients=_drag_only)
        e, thrust = _converged_target(gd, t, r, v, m, wind)
        total[h_ff] = thrust / m * e + _drag(r, v - wind, m)
    push = _drag(r, v - wind, m) - _drag(r, v, m)            # the wind's own force
    assert np.linalg.norm(push[:2]) > 0.2                   # the case exercises it
    assert np.linalg.norm(total[50.0] - still) < 0.01 * np.linalg.norm(push)
    assert np.linalg.norm(total[0.0] - still - push) < 0.05 * np.linalg.norm(push)



def test_air_relative_turn_fades_with_the_dynamic_pressure(first_plan):
    """The air-relative turn of the plan's thrust keeps the plan's angle to the flow, for
    the lift; faded with the dynamic pressure (``air_relative_q_low_pa`` ->
    ``air_relative_q_high_pa``), the command below the fade is the one without the turn
    (the thrust not turned with a gust where the lift is small), above it the one with the
    whole turn, and in between the turn's angle is the fade's fraction of it, about the
    same axis."""
    from rlvstab.guidance.convex.follower import FollowerSettings, _air_relative3
    socp, plan, _ = first_plan
    sp = np.linalg.norm(plan.v_mps, axis=1)
    k = int(np.flatnonzero((sp > 60.0) & (plan.r_m[:, 2] > 500.0))[-1])
    t, r, v, m = float(plan.t_s[k]), plan.r_m[k], plan.v_mps[k], float(plan.m_kg[k])
    wind = np.array([12.0, -9.0, 0.0])                      # turns the flow by ~9 deg
    q_pa = 0.5 * _air(r[2])[0] * float(np.sum((v - wind) ** 2))

    def target(**kw):
        gd = ConvexDescentGuidance(socp, plan, 0.0, _air, lambda M: CD,
                                   settings=FollowerSettings(**kw), coefficients=_drag_only)
        return _converged_target(gd, t, r, v, m, wind)

    full, none = target(), target(air_relative=False)
    assert math.degrees(angle_off_axis(full[0], none[0])) > 2.0    # the case exercises it
    below = target(air_relative_q_low_pa=2.0 * q_pa, air_relative_q_high_pa=3.0 * q_pa)
    above = target(air_relative_q_low_pa=q_pa / 3.0, air_relative_q_high_pa=q_pa / 2.0)
    assert np.allclose(below[0], none[0], atol=1e-12) and below[1] == pytest.approx(none[1])
    assert np.allclose(above[0], full[0], atol=1e-12) and above[1] == pytest.approx(full[1])
    # the partial turn on the plan's velocity itself: along the great circle to the flow
    vp, va = tuple(v.tolist()), tuple((v - wind).tolist())
    whole = np.array(_air_relative3(vp, vp, va, 30.0, 1.0))
    part = np.array(_air_relative3(vp, vp, va, 30.0, 0.25))
    flow = angle_off_axis(v, v - wind)
    assert angle_off_axis(whole, v - wind) < 1e-7
    assert angle_off_axis(part, v) == pytest.approx(0.25 * flow, rel=1e-7)
    assert angle_off_axis(part, v - wind) == pytest.approx(0.75 * flow, rel=1e-7)
    assert np.linalg.norm(part) == pytest.approx(np.linalg.norm(v), rel=1e-12)


def test_the_inversion_pulled_towards_the_plan_takes_the_plans_turn_where_it_is_singular():
    """``_prior_lstsq`` minimises ``|G x - r|^2 + d^2 |x - p|^2``: with ``p = 0`` it is the
    damped least squares; along a singular direction of ``G`` (the lift cancelling the
    thrust's lateral response) the step is the prior's, not zero, so repeated steps do not
    integrate a residual that cannot be reduced; along a well-conditioned one it is
    ``G^-1 r`` but for a pull of ``d^2 / s^2`` towards the prior."""
    from rlvstab.guidance.convex.follower import _damped_lstsq, _prior_lstsq
    rng = np.random.default_rng(7)
    d = 0.25
    for _ in range(50):
        q, _r = np.linalg.qr(rng.normal(size=(3, 3)))
        s = np.array([1.5, 0.8, 0.0])                      # one singular direction q[:, 2]
        gain = q @ np.diag(s) @ q.T
        rhs, prior = rng.normal(size=3), rng.normal(size=3)
        x = _prior_lstsq(gain, rhs, prior, d)
        # the normal equations of the regularised problem
        assert np.allclose((gain.T @ gain + d * d * np.eye(3)) @ x,
                           gain.T @ rhs + d * d * prior, atol=1e-12)
        assert np.array_equal(_prior_lstsq(gain, rhs, np.zeros(3), d),
                              _damped_lstsq(gain, rhs, d))
        null = q[:, 2]
        assert abs(null @ x - null @ prior) < 1e-12          # the prior's, where singular
        assert abs(null @ _damped_lstsq(gain, rhs, d)) < 1e-12   # zero without it
        for k in (0, 1):                                     # well conditioned: G^-1 r
            e = q[:, k]
            exact = (e @ rhs) / s[k]
            w = d * d / (s[k] ** 2 + d * d)
            assert e @ x == pytest.approx((1 - w) * exact + w * (e @ prior), abs=1e-12)
