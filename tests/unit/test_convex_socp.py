"""The directly assembled cone programme is the modelling-language one.

:class:`~rlvstab.guidance.convex.problem.DescentSOCP` writes Clarabel's matrices itself
(index layout, cones, scaled rows).  Here the same subproblem is written independently in
cvxpy, one constraint per line as the module docstring states it, from the same scaled
data, and solved by cvxpy's Clarabel interface: both must give the same optimum.
"""

from __future__ import annotations

import math

import cvxpy as cp
import numpy as np
import pytest

from rlvstab.errors import ConfigError
from rlvstab.guidance.convex import DescentSOCP, DescentSpec, linearise, plan_descent
from rlvstab.guidance.convex.problem import touchdown_grid

G = np.array([0.0, 0.0, -9.80665])


def _air(h):
    return 1.225 * math.exp(-max(h, 0.0) / 7200.0), 320.0


def _cvxpy_solution(socp: DescentSOCP, c: dict) -> dict:
    spec, n = socp.spec, socp.n
    r, v, u = (cp.Variable((n, 3)) for _ in range(3))
    z, s = cp.Variable(n), cp.Variable(n)
    nu = cp.Variable((n - 1, 3))
    dz = z - c["zref"]
    h, x0 = c["h"], c["x0"]
    cons = [r[0] == x0["r0"], v[0] == x0["v0"], z[0] == x0["z0"], r[n - 1] == 0,
            v[n - 1] == np.array([0.0, 0.0, -spec.touchdown_speed_mps / socp.V]),
            u[n - 1, 0:2] == 0, z >= c["zmin"], z <= c["zmax"]]
    drag = [c["dc"][k] + c["dv"][k] @ v[k] + c["dz"][k] * z[k] + c["dh"][k] * r[k, 2]
            + c["lu"][k] @ u[k] for k in range(n)]
    for k in range(n - 1):
        cons += [r[k + 1] == r[k] + 0.5 * h[k] * (v[k] + v[k + 1]),
                 v[k + 1] == v[k] + 0.5 * h[k] * (u[k] + u[k + 1] + drag[k] + drag[k + 1])
                 + h[k] * c["g"] + nu[k],
                 z[k + 1] == z[k] - 0.5 * c["alpha"] * h[k] * (s[k] + s[k + 1])]
    cons += [cp.norm(u, 2, axis=1) <= s,
             cp.multiply(c["mu1"], 1 - dz + 0.5 * cp.square(dz)) <= s,
             s <= cp.multiply(c["mu2"], 1 - dz),
             cp.sum(cp.multiply(c["axis"], u), axis=1) >= cp.multiply(c["cos_k"], s),
             math.tan(spec.glide_slope_rad) * cp.norm(r[:, 0:2], 2, axis=1) <= r[:, 2]]
    m_t = spec.terminal_tilt_nodes
    cons.append(u[n - m_t:, 2] >= math.cos(spec.tilt_max_rad) * s[n - m_t:])
    cons.append(-v[:, 2] <= spec.approach_speed_mps / socp.V
                + r[:, 2] * (socp.L / socp.V) / spec.approach_time_s)
    cons.append(cp.sum(cp.multiply(c["q_v"], v), axis=1) + cp.multiply(c["q_h"], r[:, 2])
                <= c["q_rhs"])
    # turn rate about the reference's directions, with buffers; thrust rate; first node
    b = cp.Variable((2, n - 1))
    cons.append(b >= 0)
    if c["rate_dir"] is not None:
        d, cr = c["rate_dir"], c["cos_rate"]
        for k in range(n - 1):
            cons += [d[k] @ u[k + 1] + b[0, k] >= cr[k] * s[k + 1],
                     d[k + 1] @ u[k] + b[1, k] >= cr[k] * s[k]]
    if c["dsig"] is not None:
        cons.append(cp.abs(cp.multiply(c["m_rel"][1:], s[1:])
                           - cp.multiply(c["m_rel"][:-1], s[:-1])) <= c["dsig"])
    if c["start"] is not None:
        st = c["start"]
        cons.append(st["direction"] @ u[0] >= st["cos"] * s[0])
        if st["sigma"] is not None:
            cons += [s[0] >= st["sigma"][0], s[0] <= st["sigma"][1]]
    trust = cp.sum_squares(r - c["rbar"]) + cp.sum_squares(v - c["vbar"]) \
        + cp.sum_squares(dz) + cp.sum_squares(c["wu"] * u - c["wu"] * c["ubar"])
    smooth = sum(cp.sum_squares(u[k + 1] - u[k]) / h[k] for k in range(n - 1))
    obj = -socp.w_fuel * z[n - 1] + socp.w_vc * cp.sum(cp.abs(nu)) + socp.w_tr * trust \
        + socp.w_vc * cp.sum(b) + socp.w_smooth * smooth
    prob = cp.Problem(cp.Minimize(obj), cons)
    prob.solve(solver=cp.CLARABEL)
    assert prob.status == cp.OPTIMAL
    return {"r": r.value, "v": v.value, "u": u.value, "z": z.value, "s": s.value}


@pytest.mark.parametrize("grid", [None, touchdown_grid(25, 0.2, 0.4)])
def test_assembled_matrices_give_the_modelling_language_optimum(grid):
    spec = DescentSpec(isp_s=282.0, thrust_min_n=80e3, thrust_max_n=800e3,
                       dry_mass_kg=2750.0, s_ref_m2=7.07, q_max_pa=60e3,
                       touchdown_speed_mps=1.0)
    socp = DescentSOCP(spec, n_nodes=25, node_fractions=grid)
    r0, v0, m0, tf = [-6000.0, 300.0, 20000.0], [350.0, -5.0, -900.0], 11000.0, 80.0
    # a reference with thrust and lift: a few drag-only iterations, then the lift's terms
    plan = plan_descent(socp, r0, v0, m0, tf, G, _air, lambda mach: 1.2, max_iter=5)
    assert len(plan.t_s) == socp.n, plan.status
    ref = {"r": plan.r_m, "v": plan.v_mps, "u": plan.u_mps2, "m": plan.m_kg}

    def table(alpha, mach):
        e = math.pi - alpha
        return 1.2 + 0.5 * e * e, -2.0 * math.sin(e)

    lin = linearise(ref, spec, _air, lambda mach: 1.2, coefficients=table)
    assert np.any(lin["l_u"]) and lin["trust_u"] > 0.0
    # the first node starts at a given command (a re-plan's): within 1 deg of a direction
    # 10 deg off the reference's, its thrust within 20 kN of 300 kN
    e0 = ref["u"][0] / np.linalg.norm(ref["u"][0])
    e0 = np.cos(0.17) * e0 + np.sin(0.17) * np.cross(e0, [0.0, 1.0, 0.0])
    start = {"direction": e0, "angle_rad": math.radians(1.0), "thrust_n": (280e3, 320e3)}
    kw = dict(r0_m=r0, v0_mps=v0, m0_kg=m0, t_flight_s=tf, g_mps2=G, ref=ref, lin=lin,
              start=start)
    mine = socp.solve(**kw)
    assert mine["status"] == "optimal"
    other = _cvxpy_solution(socp, socp.coefficients(**kw))
    zc = math.log(m0)
    assert np.allclose(mine["r"] / socp.L, other["r"], rtol=1e-4, atol=1e-4)
    assert np.allclose(mine["v"] / socp.V, other["v"], rtol=1e-4, atol=1e-4)
    assert np.allclose(mine["u"] / socp.A, other["u"], rtol=1e-4, atol=1e-4)
    assert np.allclose(mine["z"] - zc, other["z"], atol=1e-6)
    assert np.allclose(mine["sigma"] / socp.A, other["s"], rtol=1e-4, atol=1e-4)
    # ... and the first node obeys it
    u0 = mine["u"][0]
    e_u = e0 / np.linalg.norm(e0)
    assert math.acos(min(1.0, u0 @ e_u / np.linalg.norm(u0))) <= math.radians(1.0) + 1e-6
    assert 280e3 * (1 - 1e-6) <= m0 * mine["sigma"][0] <= 320e3 * (1 + 1e-6)


def test_a_looser_solver_tolerance_gives_the_same_plan_to_that_tolerance():
    """``solver_tolerance`` (the packaged missions' 1e-6) only stops the interior-point
    iterations earlier: the optimum of one subproblem is Clarabel's default (1e-8) one to
    about the tolerance (scaled units), in fewer iterations; a tolerance outside (0, 0.01)
    is refused."""
    spec = DescentSpec(isp_s=282.0, thrust_min_n=80e3, thrust_max_n=800e3,
                       dry_mass_kg=2750.0, s_ref_m2=7.07, touchdown_speed_mps=1.0)
    r0, v0, m0, tf = [-6000.0, 300.0, 20000.0], [350.0, -5.0, -900.0], 11000.0, 80.0
    tight = DescentSOCP(spec, n_nodes=25)
    plan = plan_descent(tight, r0, v0, m0, tf, G, _air, lambda mach: 1.2, max_iter=4)
    ref = {"r": plan.r_m, "v": plan.v_mps, "u": plan.u_mps2, "m": plan.m_kg}
    lin = linearise(ref, spec, _air, lambda mach: 1.2)
    kw = dict(r0_m=r0, v0_mps=v0, m0_kg=m0, t_flight_s=tf, g_mps2=G, ref=ref, lin=lin)
    a = tight.solve(**kw)
    b = DescentSOCP(spec, n_nodes=25, solver_tolerance=1e-6).solve(**kw)
    assert a["status"] == b["status"] == "optimal"
    assert b["solver_iterations"] < a["solver_iterations"]
    socp = tight
    for key, scale in (("r", socp.L), ("v", socp.V), ("u", socp.A)):
        assert np.max(np.abs(a[key] - b[key])) / scale < 1e-4, key
    assert abs(a["m"][-1] - b["m"][-1]) / m0 < 1e-5      # the fuel objective
    for bad in (0.0, 0.01, -1e-6):
        with pytest.raises(ConfigError, match="solver_tolerance"):
            DescentSOCP(spec, n_nodes=25, solver_tolerance=bad)
