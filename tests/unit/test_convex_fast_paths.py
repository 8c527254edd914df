"""The convex guidance's fast paths give the numpy formulas' values to the bit (issue 12,
speed): the follower's per-step float arithmetic on 3-vectors and the aerodynamic response
of the body axis (Eq. 13), each checked against the vectorised numpy expression it
replaces, on the reference booster's first-stage table and atmosphere.  Bitwise, not to a
tolerance: the flights must not change when the arithmetic gets faster.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rlvstab.config.loader import load_vehicle
from rlvstab.guidance.convex import follower as fol
from rlvstab.guidance.convex.aero import direction_response, direction_response_pair
from rlvstab.missions.config import load_mission
from rlvstab.missions.runner import build_setup


@pytest.fixture(scope="module")
def models():
    setup = build_setup(load_vehicle(), load_mission("drl"))
    return setup.stage_coefficients, setup.env.density_sound, setup.env.s_ref


def _unit(x):
    return x / np.linalg.norm(x)


def _near(rng, axis, max_rad):
    """A unit vector within ``max_rad`` of the unit ``axis``."""
    return _unit(axis + math.tan(rng.uniform(0.0, max_rad)) * _unit(rng.normal(size=3)))


def _rodrigues(u, a, b, speed_min_mps):
    """The air-relative rotation as numpy expressions: ``u`` turned by the smallest rotation
    taking ``a``'s direction onto ``b``'s (unchanged below the speed or when parallel)."""
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na <= speed_min_mps or nb <= speed_min_mps:
        return u
    a, b = a / na, b / nb
    axis = np.cross(a, b)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return u
    k = axis / s
    c = float(a @ b)
    return u * c + np.cross(k, u) * s + k * float(k @ u) * (1.0 - c)


def test_float_vector_helpers_are_numpys_expressions():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        a, b, u = (rng.normal(size=3) * rng.uniform(0.01, 1e3) for _ in range(3))
        ta, tb, tu = (tuple(x.tolist()) for x in (a, b, u))
        assert fol._dot3(ta, tb) == float(a @ b)
        assert fol._norm3(ta) == float(np.linalg.norm(a))
        assert np.array_equal(fol._cross3(ta, tb), np.cross(a, b))
        ea, eb = _unit(a), _unit(b)
        step = rng.uniform(0.0, 1.0)
        e, ang = fol._rotate_towards3(tuple(ea.tolist()), tuple(eb.tolist()), step)
        e_np, ang_np = fol.rotate_towards(ea, eb, step)
        assert np.array_equal(e, e_np) and ang == ang_np
        assert np.array_equal(fol._air_relative3(tu, ta, tb, 30.0, 1.0), _rodrigues(u, a, b, 30.0))
    # the reversed target turns about a normal in both
    e, _ = fol._rotate_towards3((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 0.1)
    assert np.array_equal(e, fol.rotate_towards([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 0.1)[0])


def _same_numbers(x, y):
    """Equal to the bit where numpy's transcendental functions are the C library's (the
    float path calls ``math``), else to 1e-12 relative (numpy's SIMD versions)."""
    from rlvstab.guidance.convex.aero import libm_agrees
    if libm_agrees():
        assert np.array_equal(x, y)
    else:
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-300)


@pytest.fixture(params=["numpy", "compiled"])
def path(request, monkeypatch):
    """The planner's node loops on the numpy/float path and on the compiled one (taken
    after :data:`~rlvstab.guidance.convex.aero.COMPILE_AFTER_CALLS` calls)."""
    from rlvstab.guidance.convex import aero
    if request.param == "compiled":
        if aero.compiled_kernels() is None or not aero.libm_agrees():
            pytest.skip("no compiled path here (numba missing or numpy's SIMD functions)")
        monkeypatch.setitem(aero._calls, "n", aero.COMPILE_AFTER_CALLS)
    else:
        monkeypatch.setattr(aero, "compiled_kernels", lambda: None)
    return request.param


def test_direction_response_pair_is_the_vectorised_response(models, path):
    """Base-first flows (thrust axis within 35 deg of -v_air) from the deck to 30 km, Mach
    0.1-4.5, and the command-in-force axis near the plan's: accelerations and the
    derivative ``D`` equal :func:`direction_response`'s to the bit."""
    coefficients, atmosphere, s_ref = models
    rng = np.random.default_rng(11)
    for _ in range(400):
        height = rng.uniform(0.0, 30e3)
        v_air = _near(rng, np.array([0.0, 0.0, -1.0]), 1.2) * rng.uniform(30.0, 1500.0)
        e_p = _near(rng, -_unit(v_air), math.radians(35.0))
        e_c = _near(rng, e_p, math.radians(5.0))
        mass = rng.uniform(8e3, 13e3)
        acc, jac = direction_response(height, v_air, mass, np.array([e_c, e_p]), s_ref,
                                      atmosphere, coefficients)
        a_c, a_p, jac2 = direction_response_pair(height, tuple(v_air.tolist()), mass,
                                                 tuple(e_c.tolist()), tuple(e_p.tolist()),
                                                 s_ref, atmosphere, coefficients)
        _same_numbers(acc[0], a_c)
        _same_numbers(acc[1], a_p)
        _same_numbers(jac, jac2)
    # outside the air: zero response in both
    a_c, a_p, jac2 = direction_response_pair(1e6, (0.0, 0.0, -10.0), 1e4, (0.0, 0.0, 1.0),
                                             (0.0, 0.0, 1.0), s_ref, lambda h: (0.0, 300.0),
                                             coefficients)
    assert a_c == a_p == (0.0, 0.0, 0.0) and not np.any(jac2)


def test_vectorised_table_and_atmosphere_are_the_scalar_lookups(models, path):
    """The planner's node-wise table and atmosphere (on arrays) equal the flight's scalar
    functions to the bit, in the grid, on its nodes and beyond its edges."""
    from rlvstab.guidance.convex.aero import _table, air_at
    coefficients, atmosphere, _ = models
    rng = np.random.default_rng(5)
    table = coefficients.__self__
    alpha = np.concatenate([rng.uniform(-0.2, math.pi + 0.2, 300), table.alpha_rad,
                            [0.0, math.pi]])
    mach = np.concatenate([rng.uniform(-1.0, 12.0, 300), rng.choice(table.mach,
                                                                   len(table.alpha_rad)),
                           [10.0, 0.0]])
    for index in (0, 1):
        scalar = np.array([coefficients(float(a), float(m))[index]
                           for a, m in zip(alpha, mach)])
        assert np.array_equal(_table(coefficients, alpha, mach, index), scalar)
    heights = np.concatenate([rng.uniform(-6e3, 130e3, 300), [-5e3, 0.0, 25e3, 120e3]])
    rho, a_snd = air_at(heights, atmosphere)
    scalar = np.array([atmosphere(float(h)) for h in heights])
    assert np.array_equal(rho, scalar[:, 0]) and np.array_equal(a_snd, scalar[:, 1])


#: A reference descent for the subproblem tests: the stage 6 km off, 900 m/s down.
_G = np.array([0.0, 0.0, -9.80665])
_START = ([-6000.0, 300.0, 20000.0], [350.0, -5.0, -900.0], 11000.0)


def _air(h):
    """An exponential atmosphere: ``(density, speed of sound)``."""
    return 1.225 * math.exp(-max(h, 0.0) / 7200.0), 320.0


def _spec(**kw):
    from rlvstab.guidance.convex import DescentSpec
    return DescentSpec(isp_s=282.0, thrust_min_n=80e3, thrust_max_n=800e3,
                       dry_mass_kg=2750.0, s_ref_m2=7.07, q_max_pa=60e3,
                       touchdown_speed_mps=1.0, **kw)


def _planned(socp, max_iter):
    """A plan of ``socp`` from :data:`_START` over 80 s, and its reference and
    linearisation (``(plan, ref, lin)``)."""
    from rlvstab.guidance.convex import linearise, plan_descent
    plan = plan_descent(socp, *_START, 80.0, _G, _air, lambda mach: 1.2, max_iter=max_iter)
    ref = {"r": plan.r_m, "v": plan.v_mps, "u": plan.u_mps2, "m": plan.m_kg}
    return plan, ref, linearise(ref, socp.spec, _air, lambda mach: 1.2)


def _same(x, y) -> bool:
    return (np.array_equal(x.indptr, y.indptr) and np.array_equal(x.indices, y.indices)
            and np.array_equal(x.data.view(np.int64), y.data.view(np.int64)))


def test_reused_layout_assembles_scipys_matrices():
    """A subproblem assembled on a layout kept from an earlier solve is, to the bit, the one
    scipy's triplet conversion gives (a fresh subproblem's first assembly), for each set of
    optional blocks: with and without the first node's start and its thrust range."""
    from rlvstab.guidance.convex import DescentSOCP
    spec, g, (r0, v0, m0) = _spec(), _G, _START
    reused = DescentSOCP(spec, n_nodes=20)
    plan, ref, lin = _planned(reused, 4)
    e0 = ref["u"][0] / np.linalg.norm(ref["u"][0])
    starts = (None, {"direction": e0, "angle_rad": 0.02, "thrust_n": None},
              {"direction": e0, "angle_rad": 0.02, "thrust_n": (280e3, 320e3)})
    for t_f in (80.0, 85.0, 90.0):
        for start in starts:
            kw = dict(r0_m=r0, v0_mps=v0, m0_kg=m0, t_flight_s=t_f, g_mps2=g, ref=ref,
                      lin=lin, start=start)
            c = reused.coefficients(**kw)
            P, q, A, b, _ = reused.assemble(c)
            P0, q0, A0, b0, _ = DescentSOCP(spec, n_nodes=20).assemble(c)
            assert _same(A, A0) and _same(P, P0)
            assert np.array_equal(q, q0) and np.array_equal(b, b0)
            # the solve's own matrices (overwritten from one solve to the next): the same
            # optimum as a fresh subproblem's
            a, b = reused.solve(**kw), DescentSOCP(spec, n_nodes=20).solve(**kw)
            assert a["status"] == b["status"] and np.array_equal(a["u"], b["u"])
    # ... and the kept layouts were used (not scipy's conversion again)
    assert len(reused._layouts) >= 3 and all(lay.exact for lay in reused._layouts.values())
    assert all(lay[0] is not None for lay in reused._p_layouts.values())


def test_shared_layouts_give_a_fresh_subproblems_optimum():
    """Subproblems equal in ``layout_key`` sharing one ``layouts`` dict (flights sharing a
    memo, :meth:`~rlvstab.guidance.convex.problem.DescentSOCP.share_layouts`): the second
    builds no layout and solves, to the bit, as a fresh one."""
    from rlvstab.guidance.convex import DescentSOCP, plan_descent
    spec = _spec(corridor_height_m=500.0)
    shared: dict = {}
    first = DescentSOCP(spec, n_nodes=20)
    first.share_layouts(shared)
    args = (*_START, 80.0, _G, _air, lambda mach: 1.2)
    a = plan_descent(first, *args, max_iter=4)
    built = {k: dict(v) for k, v in shared.items()}
    assert len(built["A"]) >= 1 and len(built["P"]) >= 1
    second = DescentSOCP(spec, n_nodes=20)
    second.share_layouts(shared)
    assert second.layout_key() == first.layout_key()
    b = plan_descent(second, *args, max_iter=4)
    c = plan_descent(DescentSOCP(spec, n_nodes=20), *args, max_iter=4)
    assert a.iterations == b.iterations == c.iterations >= 2
    for x, y in ((a, b), (c, b)):
        assert np.array_equal(x.u_mps2, y.u_mps2) and np.array_equal(x.r_m, y.r_m)
    # no layout built twice: the second subproblem found every one of the first's
    assert all(shared[k].keys() == built[k].keys() for k in built)
    assert all(shared[k][key] is built[k][key] for k in built for key in built[k])


def test_solver_gets_the_matrices_as_lists_with_the_same_optimum():
    """The subproblem reaches Clarabel as Python lists (:class:`~rlvstab.guidance.convex.
    problem._CscLists`, the binding's cheaper conversion): the same arrays, and the
    optimum to the bit of the solver given scipy's matrices and numpy's vectors."""
    import clarabel

    from rlvstab.guidance.convex import DescentSOCP
    from rlvstab.guidance.convex.problem import _CscLists
    g, (r0, v0, m0) = _G, _START
    socp = DescentSOCP(_spec(), n_nodes=20)
    plan, ref, lin = _planned(socp, 3)
    assert plan.iterations >= 2
    c = socp.coefficients(r0_m=r0, v0_mps=v0, m0_kg=m0, t_flight_s=82.0, g_mps2=g, ref=ref,
                          lin=lin)
    P, q, A, b, cones = socp.assemble(c)
    for m in (P, A):
        lm = _CscLists(m)
        assert lm.shape == m.shape and lm.has_canonical_format == m.has_canonical_format
        assert lm.data == m.data.tolist() and all(isinstance(v, float) for v in lm.data)
        assert lm.indices == m.indices.tolist() and lm.indptr == m.indptr.tolist()
    x = [np.asarray(clarabel.DefaultSolver(*args, cones, socp.settings).solve().x)
         for args in ((P, q, A, b), (_CscLists(P), q.tolist(), _CscLists(A), b.tolist()))]
    assert x[0].size == socp.n_var and np.array_equal(x[0].view(np.int64),
                                                      x[1].view(np.int64))


def test_compiled_node_loops_are_the_numpy_expressions(models, monkeypatch):
    """With the vehicle's table the planner's aerodynamics over the nodes (Eq. 13, the
    nonlinear model and its direction Jacobian) runs compiled once in use
    (:func:`~rlvstab.guidance.convex.aero.compiled_kernels`); a plain callable of the same
    table takes the numpy expressions: both give the same values to the bit, with nodes
    without thrust (base-first axis) and at rest among them (where numpy's
    transcendental functions are the C library's, :func:`~rlvstab.guidance.convex.aero.
    libm_agrees`; elsewhere the numpy path is kept)."""
    from rlvstab.guidance.convex import aero
    from rlvstab.guidance.convex.problem import DescentSpec
    coefficients, atmosphere, s_ref = models
    if aero.compiled_kernels() is None or not aero.libm_agrees():
        pytest.skip("no compiled path here (numba missing or numpy's SIMD functions)")
    monkeypatch.setitem(aero._calls, "n", aero.COMPILE_AFTER_CALLS)

    def plain(alpha, mach):
        return coefficients(alpha, mach)

    spec = DescentSpec(isp_s=282.0, thrust_min_n=80e3, thrust_max_n=800e3,
                       dry_mass_kg=2750.0, s_ref_m2=s_ref)
    rng = np.random.default_rng(13)
    for _ in range(20):
        n = 40
        r = np.column_stack([rng.normal(size=(n, 2)) * 3e3, rng.uniform(0.0, 30e3, n)])
        v = rng.normal(size=(n, 3)) * 100.0 + np.array([0.0, 0.0, -600.0])
        u = -_unit(v.T).T * rng.uniform(5.0, 60.0, (n, 1)) + rng.normal(size=(n, 3))
        u[::7] = 0.0
        v[5] = 0.0
        m = rng.uniform(8e3, 13e3, n)
        wind = rng.normal(size=3) * 10.0
        wind_at_rest = np.zeros(3)
        for w in (wind, wind_at_rest):
            fast = aero.aero_acceleration_nodes(r, v, u, m, s_ref, atmosphere, coefficients, w)
            slow = aero.aero_acceleration_nodes(r, v, u, m, s_ref, atmosphere, plain, w)
            assert np.array_equal(fast, slow)
            jf, cdf = aero.direction_jacobians(r, v, u, m, spec, atmosphere, coefficients, w)
            js, cds = aero.direction_jacobians(r, v, u, m, spec, atmosphere, plain, w)
            assert np.array_equal(jf, js) and np.array_equal(cdf, cds)
